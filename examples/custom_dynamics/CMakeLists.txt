# Model-based Stable-BC with a user's own dynamics, against the installed
# package (stablebc::core only).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<StableBC install prefix> && cmake --build build
cmake_minimum_required(VERSION 3.18)
project(custom_dynamics LANGUAGES CXX)

find_package(StableBC 0.6 REQUIRED COMPONENTS core)

add_executable(custom_dynamics main.cpp)
target_link_libraries(custom_dynamics PRIVATE stablebc::core)
