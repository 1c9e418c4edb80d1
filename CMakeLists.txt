cmake_minimum_required(VERSION 3.18)
project(stablebc VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ProjectWarnings)

find_package(Torch REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(mujoco REQUIRED)

# ---- core library: datasets, dynamics, loss, models, training --------------
add_library(stablebc_core STATIC
  src/common/allocator.cpp
  src/common/atomic_file.cpp
  src/common/error.cpp
  datasets/dataset.cpp
  datasets/csv_format.cpp
  datasets/rows_json.cpp
  datasets/batching.cpp
  src/dynamics/single_integrator.cpp
  src/dynamics/quadrotor.cpp
  src/dynamics/registry.cpp
  src/loss/closed_loop_jacobian.cpp
  src/loss/eigen_term.cpp
  src/loss/stable_bc_loss.cpp
  models/policy.cpp
  models/torchscript_export.cpp
  models/autoencoder.cpp
  src/training/trainer.cpp
  src/training/checkpoint.cpp
  src/training/demo_data.cpp
  src/training/stability_report.cpp
  src/training/train_run.cpp
  src/training/autoencoder_training.cpp
  src/envs/intersection.cpp
  src/envs/quadrotor_room.cpp
  src/envs/point_mass.cpp
  src/envs/air_hockey_table.cpp
  src/envs/air_hockey_camera.cpp
  src/envs/air_hockey_game.cpp
  src/vision/puck_tracker.cpp
  src/experts/boltzmann_expert.cpp
  src/experts/mppi.cpp
  src/experts/air_hockey_player.cpp
  src/augment/ccil.cpp
  src/augment/ccil_learned.cpp
  src/tasks/task.cpp
  src/tasks/intersection_task.cpp
  src/tasks/quadrotor_flights.cpp
  src/tasks/quadrotor_task.cpp
  src/tasks/quadrotor_dart.cpp
  src/tasks/visual_task.cpp
  src/tasks/air_hockey_task.cpp
  src/stats/summary.cpp
  src/stats/rm_anova.cpp
  src/plot/gnuplot.cpp
  src/experiments/run_record.cpp
  src/experiments/reproduce.cpp
  src/experiments/summary_report.cpp
)
target_include_directories(stablebc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(stablebc_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_features(stablebc_core PUBLIC cxx_std_17)
target_link_libraries(stablebc_core PUBLIC ${TORCH_LIBRARIES} fmt::fmt
                      nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX Boost::headers
                      Threads::Threads Eigen3::Eigen ${OpenCV_LIBS} mujoco::mujoco)
stablebc_set_warnings(stablebc_core)

# ---- the stablebc command line ----------------------------------------------
add_executable(stablebc
  src/cli/main.cpp
  src/cli/cli_support.cpp
  train/train_command.cpp
  train/import_command.cpp
  train/demo_command.cpp
  train/collect_command.cpp
  eval/predict_command.cpp
  eval/inspect_command.cpp
  eval/eval_command.cpp
  eval/reproduce_command.cpp
)
target_link_libraries(stablebc PRIVATE stablebc_core CLI11::CLI11)
# Where the shipped reference data (the paper's published curves) lives.
target_compile_definitions(stablebc PRIVATE STABLEBC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
stablebc_set_warnings(stablebc)

# ---- speed (Google Benchmark), not a test -----------------------------------
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(stablebc_bench eval/benchmarks/train_step_bench.cpp eval/benchmarks/quadrotor_bench.cpp
                 eval/benchmarks/air_hockey_bench.cpp)
  target_link_libraries(stablebc_bench PRIVATE stablebc_core benchmark::benchmark)
  stablebc_set_warnings(stablebc_bench)
endif()

# ---- tests -------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
