# Shared by the command-line test scripts (cmake -P): a fresh WORK folder and
#   run(<expected exit code> <stablebc arguments>...)
# which runs STABLEBC there, fails the test on another exit code, and leaves
# the output in `out` and `err`.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
function(run expect_rc)
  execute_process(COMMAND ${STABLEBC} ${ARGN} WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL expect_rc)
    message(FATAL_ERROR "stablebc ${ARGN}: expected exit ${expect_rc}, got ${rc}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()
