find_package(GTest REQUIRED)

# Tests by area: tests/<area>/test_<unit>.cpp mirrors the source folder it
# tests (src/<area>, models, datasets); a new test file is picked up.
file(GLOB STABLEBC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
add_executable(stablebc_tests
  support/test_support.cpp
  support/small_grid.cpp
  support/task_policies.cpp
  ${STABLEBC_TEST_SOURCES}
  fuzz/fuzz_targets.cpp
)
target_link_libraries(stablebc_tests PRIVATE stablebc::experiments stablebc::sources stablebc::onnx OpenMP::OpenMP_CXX Eigen3::Eigen
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
# tests/support/ is included from the source root.
target_include_directories(stablebc_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stablebc_tests PRIVATE
  STABLEBC_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  STABLEBC_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz"
  STABLEBC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STABLEBC_PYTHON="/usr/bin/python3")
stablebc_project_target(stablebc_tests)

include(GoogleTest)
gtest_discover_tests(stablebc_tests DISCOVERY_TIMEOUT 60)

# The runtime allocates nothing in act(): its own process, every allocation counted.
add_executable(runtime_no_allocation runtime/no_allocation_main.cpp)
target_link_libraries(runtime_no_allocation PRIVATE stablebc::runtime)
stablebc_project_target(runtime_no_allocation)
add_test(NAME runtime_no_allocation COMMAND runtime_no_allocation)

# The command line: bad arguments give one line and exit code 2.
add_test(NAME cli_bad_argument
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_argument.cmake)

# The installed package and the examples built against it, each as its own
# CMake project (examples/). A consumer of stablebc::core links neither OpenCV
# nor MuJoCo nor Boost; the deployment example links the runtime alone (no LibTorch).
set(STABLEBC_TEST_PREFIX ${PROJECT_BINARY_DIR}/test-install)
set(STABLEBC_EXAMPLES_BINARY ${PROJECT_BINARY_DIR}/examples)
add_test(NAME package_install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${STABLEBC_TEST_PREFIX})
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP stablebc_package)

function(stablebc_example_build name forbid)
  add_test(NAME example_${name}_build
    COMMAND ${CMAKE_COMMAND} -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/${name}
            -DBINARY=${STABLEBC_EXAMPLES_BINARY}/${name} -DPREFIX=${STABLEBC_TEST_PREFIX}
            -DTARGET=${name} "-DFORBID=${forbid}" -P ${CMAKE_CURRENT_SOURCE_DIR}/package_example.cmake)
  set_tests_properties(example_${name}_build PROPERTIES
    FIXTURES_REQUIRED stablebc_package FIXTURES_SETUP example_${name})
endfunction()
stablebc_example_build(train_own_data "opencv;mujoco;boost")
stablebc_example_build(custom_dynamics "opencv;mujoco;boost")
stablebc_example_build(deploy_policy "torch;stablebc_core;opencv;mujoco;boost;hdf5;onnx")

add_test(NAME example_train_own_data
  COMMAND ${CMAKE_COMMAND} "-DEXPECT=stable_bc: final MSE" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.cmake --
          ${STABLEBC_EXAMPLES_BINARY}/train_own_data/train_own_data
          ${PROJECT_SOURCE_DIR}/examples/train_own_data/robot_log.csv
          ${STABLEBC_EXAMPLES_BINARY}/own_robot)
set_tests_properties(example_train_own_data PROPERTIES
  FIXTURES_REQUIRED example_train_own_data FIXTURES_SETUP own_robot_policy)
add_test(NAME example_deploy_export
  COMMAND $<TARGET_FILE:stablebc> export ${STABLEBC_EXAMPLES_BINARY}/own_robot/stable_bc/policy.pt
          --out ${STABLEBC_EXAMPLES_BINARY}/own_robot/stable_bc/policy.sbcw)
set_tests_properties(example_deploy_export PROPERTIES
  FIXTURES_REQUIRED own_robot_policy FIXTURES_SETUP own_robot_runtime_policy)
# 10 s of the 1 kHz loop with the policy at 10 Hz; it must bring the base to
# within 0.2 m of its goals (deadlines are measured, not tested: this machine
# is shared; scripts/bench_deadlines.sh measures them).
add_test(NAME example_deploy_policy
  COMMAND ${CMAKE_COMMAND} "-DEXPECT=missed deadlines.*mean distance to goal after 5 s 0[.][01]" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.cmake --
          ${STABLEBC_EXAMPLES_BINARY}/deploy_policy/deploy_policy
          ${STABLEBC_EXAMPLES_BINARY}/own_robot/stable_bc/policy.sbcw --ticks 10000
          --json ${STABLEBC_EXAMPLES_BINARY}/own_robot/deploy.json)
set_tests_properties(example_deploy_policy PROPERTIES
  FIXTURES_REQUIRED "example_deploy_policy;own_robot_runtime_policy")
add_test(NAME example_custom_dynamics
  COMMAND ${CMAKE_COMMAND} "-DEXPECT=stable_bc_model_based: upright" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.cmake --
          ${STABLEBC_EXAMPLES_BINARY}/custom_dynamics/custom_dynamics 100)
set_tests_properties(example_custom_dynamics PROPERTIES FIXTURES_REQUIRED example_custom_dynamics)

# The API reference builds from the public headers without a warning.
find_program(DOXYGEN_EXECUTABLE doxygen)
if(DOXYGEN_EXECUTABLE)
  add_test(NAME api_docs COMMAND ${CMAKE_COMMAND} -E env
           STABLEBC_DOCS_OUT=${PROJECT_BINARY_DIR}/docs ${DOXYGEN_EXECUTABLE} docs/Doxyfile
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

add_test(NAME cli_settings
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_settings
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_settings.cmake)
add_test(NAME cli_job_lists
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_job_lists
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_job_lists.cmake)
add_test(NAME cli_output_paths
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_output_paths
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_output_paths.cmake)
add_test(NAME cli_one_writer
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_one_writer
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_one_writer.cmake)
add_test(NAME cli_data_files
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_data_files
          -DPYTHON=/usr/bin/python3 -DSOURCE=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_data_files.cmake)
add_test(NAME cli_deploy_formats
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_deploy_formats
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_deploy_formats.cmake)
add_test(NAME cli_range_checks
  COMMAND ${CMAKE_COMMAND} -DSTABLEBC=$<TARGET_FILE:stablebc> -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_range_checks.cmake)
