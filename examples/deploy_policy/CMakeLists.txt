# Deployment needs LibTorch only: no StableBC library, headers or package.
#   cmake -S . -B build && cmake --build build
cmake_minimum_required(VERSION 3.18)
project(deploy_policy LANGUAGES CXX)

find_package(Torch REQUIRED)

add_executable(deploy_policy main.cpp)
target_link_libraries(deploy_policy PRIVATE ${TORCH_LIBRARIES})
target_compile_features(deploy_policy PRIVATE cxx_std_17)
