# Flags for project targets only; the torch target carries its own flags, so
# nothing here touches CMAKE_CXX_FLAGS.
#
#   -DSTABLEBC_SANITIZE=address,undefined   builds every project target with
#       those sanitizers (scripts/sanitize.sh); LibTorch itself stays
#       uninstrumented. Link options are PUBLIC so that executables and
#       consumers of the libraries link the sanitizer runtimes too.
set(STABLEBC_SANITIZE "" CACHE STRING "Sanitizers for project targets, e.g. address,undefined")

function(stablebc_project_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
  if(STABLEBC_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${STABLEBC_SANITIZE} -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE")
      target_link_options(${target} PRIVATE -fsanitize=${STABLEBC_SANITIZE})
    else()
      target_link_options(${target} INTERFACE -fsanitize=${STABLEBC_SANITIZE})
    endif()
  endif()
endfunction()
