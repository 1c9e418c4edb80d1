# `stablebc train --alg nonsense` must fail with exit code 2 and one line naming the value.
execute_process(COMMAND ${STABLEBC} train --data x.csv --alg nonsense
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "expected exit code 2, got '${rc}' (${err})")
endif()
if(NOT err MATCHES "nonsense")
  message(FATAL_ERROR "error does not name the bad value: ${err}")
endif()
string(STRIP "${err}" err)
if(err MATCHES "\n")
  message(FATAL_ERROR "error is more than one line: ${err}")
endif()
