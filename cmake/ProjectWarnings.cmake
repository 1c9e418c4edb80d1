# Warnings for project targets only; the torch target carries its own flags,
# so nothing here touches CMAKE_CXX_FLAGS.
function(stablebc_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
endfunction()
