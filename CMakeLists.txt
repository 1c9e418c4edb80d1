cmake_minimum_required(VERSION 3.18)
project(stablebc VERSION 0.6.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ProjectWarnings)
include(StableBCLibrary)

find_package(Torch REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)

# ---- the libraries, one per layer (cmake/StableBCLibrary.cmake) --------------
# stablebc::runtime: an exported policy in a control loop without LibTorch
# (src/runtime/policy_runtime.h): Eigen and the standard library only, no
# allocation after construction.
stablebc_add_library(runtime
  HEADER_DIRS src/runtime
  SOURCES src/runtime/policy_runtime.cpp)
target_link_libraries(stablebc_runtime PUBLIC Eigen3::Eigen)

# stablebc::core: datasets, dynamics, the Stable-BC loss, models, training and
# export. Needs only LibTorch, fmt, zlib (the archive checks) and, through the
# runtime it exports to, Eigen's headers at a consumer's link; nlohmann-json
# is used inside, header-only.
stablebc_add_library(core
  HEADER_DIRS src/common datasets src/dynamics src/loss models src/training
  SOURCES
    src/common/allocator.cpp
    src/common/atomic_file.cpp
    src/common/error.cpp
    src/common/json_keys.cpp
    src/common/checksum.cpp
    src/common/zip_archive.cpp
    src/common/folder_lock.cpp
    src/common/shell_quote.cpp
    datasets/dataset.cpp
    datasets/csv_format.cpp
    datasets/csv_fields.cpp
    datasets/rows_json.cpp
    datasets/batching.cpp
    src/dynamics/single_integrator.cpp
    src/dynamics/double_integrator.cpp
    src/dynamics/quadrotor.cpp
    src/dynamics/registry.cpp
    src/loss/closed_loop_jacobian.cpp
    src/loss/eigen_term.cpp
    src/loss/hurwitz.cpp
    src/loss/stable_bc_loss.cpp
    models/initialization.cpp
    models/policy.cpp
    models/finite_weights.cpp
    models/torchscript_export.cpp
    models/runtime_export.cpp
    models/autoencoder.cpp
    src/training/fused_adam.cpp
    src/training/trainer.cpp
    src/training/checkpoint.cpp
    src/training/demo_data.cpp
    src/training/stability_report.cpp
    src/training/train_settings.cpp
    src/training/train_run.cpp
    src/training/autoencoder_training.cpp
    src/training/autoencoder_report_file.cpp)
# std::sqrt without errno lets the fused Adam loop vectorise (it never sees a
# negative argument: the second moment is a sum of squares).
set_source_files_properties(src/training/fused_adam.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_link_libraries(stablebc_core
  PUBLIC ${TORCH_LIBRARIES} stablebc_runtime
  PRIVATE fmt::fmt ZLIB::ZLIB $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
          $<BUILD_INTERFACE:Eigen3::Eigen>)

# stablebc::sources: the one loader of demonstration files in every layout
# (datasets/sources/data_source.h): CSV, the reference's JSON and the HDF5
# layouts of robomimic, D4RL and Minari, and the robomimic writer. Its own
# library so that a consumer of the core (and the LibTorch-only deploy
# example) needs no HDF5; Debian's serial libhdf5 through its C API.
# (Found by name: CMake's FindHDF5 needs the C language enabled to probe.)
find_path(HDF5_C_INCLUDE_DIR hdf5.h PATH_SUFFIXES hdf5/serial REQUIRED)
find_library(HDF5_C_LIBRARY NAMES hdf5_serial hdf5 REQUIRED)
stablebc_add_library(sources
  HEADER_DIRS datasets/sources
  SOURCES
    datasets/sources/hdf5_file.cpp
    datasets/sources/hdf5_layouts.cpp
    datasets/sources/data_source.cpp)
target_link_libraries(stablebc_sources
  PUBLIC stablebc_core
  PRIVATE fmt::fmt ${HDF5_C_LIBRARY} $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_include_directories(stablebc_sources SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIR})

# A fuzzing build (clang, scripts/fuzz.sh) needs only the core, the loaders and the fuzzers.
option(STABLEBC_FUZZ "Build the libFuzzer harnesses of the loaders instead of the project" OFF)
if(STABLEBC_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

# The layers above the core and the binaries need these too.
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(mujoco REQUIRED)
# EGL: an OpenGL context with no display for MuJoCo's own renderer (eval --video of the arm),
# from Mesa's surfaceless platform and its software driver (llvmpipe).
find_package(OpenGL REQUIRED COMPONENTS EGL)

# stablebc::onnx: an exported policy as ONNX (Debian's libonnx: its protobuf
# classes and onnx::checker; the same libonnx LibTorch links), and ONNX
# Runtime (the npm package onnxruntime-node, run by node: scripts/onnx) as a
# policy backend for `eval --runtime onnx` and the parity tests.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
stablebc_add_library(onnx
  HEADER_DIRS models/onnx
  SOURCES models/onnx/onnx_export.cpp models/onnx/onnx_runtime.cpp)
target_link_libraries(stablebc_onnx
  PUBLIC stablebc_core
  PRIVATE fmt::fmt onnx $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_definitions(stablebc_onnx PRIVATE STABLEBC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                                 STABLEBC_VERSION="${PROJECT_VERSION}")

# stablebc::tasks: the paper's four experiments (environments, experts, the
# puck tracker, CCIL augmentation, tasks) and the statistics and figures their
# evaluations report. Adds OpenCV, MuJoCo, EGL and OpenMP.
# One file per algorithm (src/algorithms/registry.cpp lists them): a new
# algorithm is a new file there and one line in the registry.
file(GLOB STABLEBC_ALGORITHM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/algorithms/*.cpp)
stablebc_add_library(tasks
  HEADER_DIRS src/envs src/experts src/vision src/augment src/algorithms src/tasks src/stats src/plot
  SOURCES
    src/envs/boltzmann_choice.cpp
    src/envs/intersection.cpp
    src/envs/quadrotor_room.cpp
    src/envs/point_mass.cpp
    src/envs/air_hockey_table.cpp
    src/envs/air_hockey_camera.cpp
    src/envs/air_hockey_game.cpp
    src/envs/mujoco_text.cpp
    src/envs/mujoco_render.cpp
    src/envs/arm.cpp
    src/vision/puck_tracker.cpp
    src/experts/intersection_expert.cpp
    src/experts/mppi.cpp
    src/experts/air_hockey_player.cpp
    src/experts/arm_expert.cpp
    src/augment/ccil.cpp
    src/augment/ccil_learned.cpp
    ${STABLEBC_ALGORITHM_SOURCES}
    src/tasks/task.cpp
    src/tasks/intersection_task.cpp
    src/tasks/quadrotor_flights.cpp
    src/tasks/quadrotor_task.cpp
    src/tasks/quadrotor_dart.cpp
    src/tasks/dart_rounds.cpp
    src/tasks/visual_task.cpp
    src/tasks/air_hockey_task.cpp
    src/tasks/arm_task.cpp
    src/tasks/arm_film.cpp
    src/stats/summary.cpp
    src/stats/rm_anova.cpp
    src/plot/gnuplot.cpp
    src/plot/image_file.cpp
    src/plot/video_file.cpp)
target_include_directories(stablebc_tasks SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(stablebc_tasks
  PUBLIC stablebc_core ${OpenCV_LIBS}
  PRIVATE fmt::fmt mujoco::mujoco OpenGL::EGL OpenMP::OpenMP_CXX $<BUILD_INTERFACE:Boost::headers>
          $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:Eigen3::Eigen>)

# The experiments layer, in three parts (one namespace, stablebc::experiments):
# stablebc::runner: the resumable experiment runner (grid, one run, worker
# pool, settings, results folders, job lists, profiles).
stablebc_add_library(runner
  HEADER_DIRS src/runner
  SOURCES
    src/runner/run_record.cpp
    src/runner/grid_settings.cpp
    src/runner/experiment_folder.cpp
    src/runner/data_plan.cpp
    src/runner/run_grid.cpp
    src/runner/grid_run.cpp
    src/runner/run_pool.cpp
    src/runner/reproduce.cpp
    src/runner/job_lists.cpp
    src/runner/profile.cpp
    src/runner/run_eta.cpp
    src/runner/run_costs.cpp
    src/runner/code_version.cpp
    src/runner/blas_kernels.cpp
    src/runner/task_data_file.cpp)
target_link_libraries(stablebc_runner
  PUBLIC stablebc_tasks
  PRIVATE stablebc_sources fmt::fmt Threads::Threads ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# The commit the library is built from, refreshed at every build: run records name it.
add_custom_target(stablebc_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${PROJECT_BINARY_DIR}/generated/stablebc_commit.h
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteCommit.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/stablebc_commit.h
  COMMENT "Noting the source commit")
add_dependencies(stablebc_runner stablebc_commit)
target_include_directories(stablebc_runner PRIVATE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
set_source_files_properties(src/runner/code_version.cpp PROPERTIES
                            COMPILE_DEFINITIONS STABLEBC_VERSION="${PROJECT_VERSION}")

# stablebc::reports: what a results folder says (summaries, claims, the paper
# report and its HTML page), read from run records.
stablebc_add_library(reports
  HEADER_DIRS src/reports
  SOURCES
    src/reports/markdown.cpp
    src/reports/cells.cpp
    src/reports/summary_report.cpp
    src/reports/claims.cpp
    src/reports/html_page.cpp
    src/reports/paper_report.cpp
    src/reports/results_folder.cpp
    src/reports/stability_table.cpp
    src/reports/encoder_table.cpp)
# cmark-gfm, GitHub's CommonMark with the table extension, renders the
# reports' markdown as their HTML page (no CMake config: found by name).
find_path(CMARK_GFM_INCLUDE_DIR cmark-gfm-core-extensions.h REQUIRED)
find_library(CMARK_GFM_LIBRARY cmark-gfm REQUIRED)
find_library(CMARK_GFM_EXTENSIONS_LIBRARY cmark-gfm-extensions REQUIRED)
target_include_directories(stablebc_reports PRIVATE ${CMARK_GFM_INCLUDE_DIR})
target_link_libraries(stablebc_reports
  PUBLIC stablebc_runner
  PRIVATE fmt::fmt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> ${CMARK_GFM_EXTENSIONS_LIBRARY}
          ${CMARK_GFM_LIBRARY})

# stablebc::studies: experiments over the runner's grids (a profile run
# whole, sweeps of a setting, the stability survey of a folder's policies).
stablebc_add_library(studies
  HEADER_DIRS src/studies
  SOURCES
    src/studies/reproduce_all.cpp
    src/studies/sweep.cpp
    src/studies/stability_survey.cpp)
target_link_libraries(stablebc_studies
  PUBLIC stablebc_reports
  PRIVATE fmt::fmt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# stablebc::experiments: the three parts together.
add_library(stablebc_experiments INTERFACE)
add_library(stablebc::experiments ALIAS stablebc_experiments)
set_target_properties(stablebc_experiments PROPERTIES EXPORT_NAME experiments)
target_link_libraries(stablebc_experiments INTERFACE stablebc_studies)
install(TARGETS stablebc_experiments EXPORT StableBC_experiments)
install(EXPORT StableBC_experiments NAMESPACE stablebc:: FILE StableBC_experimentsTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/StableBC)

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
  eval/export_command.cpp
  eval/eval_command.cpp
  eval/reproduce_command.cpp
  eval/sweep_command.cpp
  eval/report_command.cpp
)
target_link_libraries(stablebc PRIVATE stablebc::experiments stablebc::sources stablebc::onnx fmt::fmt nlohmann_json::nlohmann_json CLI11::CLI11)
# The command line's private headers (src/cli) are included from the source root.
target_include_directories(stablebc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Where the shipped reference data (the paper's published curves) lives in
# this tree; an installed binary finds its own copy (cli/cli_support.h).
file(RELATIVE_PATH STABLEBC_REFERENCE_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/stablebc/reference)
target_compile_definitions(stablebc PRIVATE STABLEBC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                           STABLEBC_VERSION="${PROJECT_VERSION}"
                                           STABLEBC_REFERENCE_FROM_BINDIR="${STABLEBC_REFERENCE_FROM_BINDIR}")
stablebc_project_target(stablebc)

install(TARGETS stablebc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The paper's published curves, found by an installed binary next to itself.
install(DIRECTORY datasets/reference/ DESTINATION ${CMAKE_INSTALL_DATADIR}/stablebc/reference)

# ---- the installable CMake package: find_package(StableBC 0.6 COMPONENTS core) --
include(CMakePackageConfigHelpers)
set(STABLEBC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/StableBC)
configure_package_config_file(cmake/StableBCConfig.cmake.in
  ${PROJECT_BINARY_DIR}/StableBCConfig.cmake INSTALL_DESTINATION ${STABLEBC_CMAKE_DIR})
# 0.x: a new minor version may change the API, so only 0.5.* satisfies 0.5.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/StableBCConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/StableBCConfig.cmake
              ${PROJECT_BINARY_DIR}/StableBCConfigVersion.cmake
        DESTINATION ${STABLEBC_CMAKE_DIR})

# ---- speed (Google Benchmark), not a test -----------------------------------
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(stablebc_bench eval/benchmarks/train_step_bench.cpp eval/benchmarks/quadrotor_bench.cpp
                 eval/benchmarks/air_hockey_bench.cpp eval/benchmarks/policy_latency_bench.cpp
                 eval/benchmarks/autoencoder_bench.cpp eval/benchmarks/data_file_bench.cpp
                 eval/benchmarks/scale_bench.cpp)
  target_link_libraries(stablebc_bench PRIVATE stablebc::experiments stablebc::sources stablebc::onnx OpenMP::OpenMP_CXX
                        benchmark::benchmark)
  stablebc_project_target(stablebc_bench)
endif()

# ---- tests -------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
