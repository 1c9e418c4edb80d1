# libFuzzer binaries (clang only): configure with
#   CXX=clang++ cmake -S . -B build-fuzz -DSTABLEBC_FUZZ=ON
# scripts/fuzz.sh does that and runs each target.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "STABLEBC_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()
# The library under test is instrumented for coverage and ASan/UBSan; the
# fuzzer binaries add libFuzzer's main.
target_compile_options(stablebc_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=all -g)
target_link_options(stablebc_core INTERFACE -fsanitize=address,undefined)
# The loaders of HDF5 files too (libhdf5 itself is Debian's, not instrumented:
# ASan sees its crashes, not its quieter memory errors).
target_compile_options(stablebc_sources PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=all -g)
add_library(stablebc_fuzz_targets OBJECT fuzz_targets.cpp)
target_include_directories(stablebc_fuzz_targets PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(stablebc_fuzz_targets PRIVATE -fsanitize=fuzzer-no-link,address,undefined -g)
target_link_libraries(stablebc_fuzz_targets PRIVATE stablebc::sources)
foreach(target csv_loader rows_json_importer policy_loader checkpoint_loader hdf5_loader)
  add_executable(fuzz_${target} fuzz_main.cpp $<TARGET_OBJECTS:stablebc_fuzz_targets>)
  target_compile_definitions(fuzz_${target} PRIVATE STABLEBC_FUZZ_TARGET=${target})
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -g)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${target} PRIVATE stablebc::sources)
endforeach()
