# Builds one of examples/ as a separate CMake project against the installed
# package, and fails if its link line names a library it must not need.
#   cmake -DEXAMPLE=<source dir> -DBINARY=<build dir> -DPREFIX=<install prefix>
#         -DTARGET=<executable> -DFORBID="opencv;mujoco" -P package_example.cmake
foreach(var EXAMPLE BINARY PREFIX TARGET)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "package_example.cmake: -D${var}=... is required")
  endif()
endforeach()

file(REMOVE_RECURSE ${BINARY})
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${EXAMPLE} -B ${BINARY} -G Ninja -DCMAKE_BUILD_TYPE=Release
          -DCMAKE_PREFIX_PATH=${PREFIX}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring ${EXAMPLE} failed:\n${out}\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY} -v
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building ${EXAMPLE} failed:\n${out}\n${err}")
endif()

# The link step is the command that writes the executable and compiles nothing.
string(REPLACE "\n" ";" lines "${out}")
set(link_line "")
foreach(line IN LISTS lines)
  if(line MATCHES " -o ${TARGET}( |$)" AND NOT line MATCHES " -c ")
    set(link_line "${line}")
  endif()
endforeach()
if(link_line STREQUAL "")
  message(FATAL_ERROR "no link line for ${TARGET} in the build output:\n${out}")
endif()
message(STATUS "link line of ${TARGET}:\n${link_line}")
string(TOLOWER "${link_line}" lower)
foreach(word IN LISTS FORBID)
  if(lower MATCHES "${word}")
    message(FATAL_ERROR "${TARGET} links '${word}', which it must not need")
  endif()
endforeach()
