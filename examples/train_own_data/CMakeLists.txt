# A consumer of the installed package: links stablebc::core only (LibTorch and
# fmt underneath; no OpenCV, MuJoCo or Boost needed).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<StableBC install prefix> && cmake --build build
cmake_minimum_required(VERSION 3.18)
project(train_own_data LANGUAGES CXX)

find_package(StableBC 0.6 REQUIRED COMPONENTS core)

add_executable(train_own_data main.cpp)
target_link_libraries(train_own_data PRIVATE stablebc::core)
target_compile_definitions(train_own_data PRIVATE EXAMPLE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
