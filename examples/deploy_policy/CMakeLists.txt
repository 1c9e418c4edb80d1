# Deployment needs the LibTorch-free runtime and Eigen only: no LibTorch, no
# other StableBC library.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<StableBC's install prefix> && cmake --build build
cmake_minimum_required(VERSION 3.18)
project(deploy_policy LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(StableBC 0.6 REQUIRED COMPONENTS runtime)

add_executable(deploy_policy main.cpp)
target_link_libraries(deploy_policy PRIVATE stablebc::runtime)
target_compile_features(deploy_policy PRIVATE cxx_std_17)
