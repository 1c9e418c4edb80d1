find_package(GTest REQUIRED)

add_executable(stablebc_tests
  support/test_support.cpp
  test_dataset_csv.cpp
  test_dataset_json.cpp
  test_batching.cpp
  test_closed_loop_jacobian.cpp
  test_eigen_term.cpp
  test_stable_bc_loss.cpp
  test_golden_loss.cpp
  test_trainer.cpp
  test_torchscript_export.cpp
  test_intersection.cpp
  test_ccil.cpp
  test_stats.cpp
  test_reproduce.cpp
  test_quadrotor.cpp
  test_visual.cpp
  test_air_hockey_sim.cpp
  test_air_hockey_task.cpp
  test_rm_anova.cpp
)
target_link_libraries(stablebc_tests PRIVATE stablebc_core GTest::gtest GTest::gtest_main)
target_compile_definitions(stablebc_tests PRIVATE
  STABLEBC_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  STABLEBC_PYTHON="/usr/bin/python3")
stablebc_set_warnings(stablebc_tests)

include(GoogleTest)
gtest_discover_tests(stablebc_tests DISCOVERY_TIMEOUT 60)

# The command line: bad arguments give one line and exit code 2.
add_test(NAME cli_bad_argument
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_argument.cmake)
