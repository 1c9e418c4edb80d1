# One writer per training folder: while a train runs into a folder, a second
# train into it is refused (exit 1), naming the holder's pid and command.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${STABLEBC} collect --task intersection --demos 2 --out ${WORK}/d.csv
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "collect failed: ${err}")
endif()
# The first run cannot finish before the second has tried: it is stopped once
# the second has its answer. The second starts once the first holds the lock.
execute_process(COMMAND sh -c [[
  "$0" train --data d.csv --epochs 100000000 --log-every 0 --out run > first.out 2>&1 & first=$!
  n=0  # (a train that takes no lock never writes one: give up waiting after a minute)
  while ! grep -q pid run/.stablebc.lock 2>/dev/null && [ $n -lt 600 ]; do sleep 0.1; n=$((n + 1)); done
  "$0" train --data d.csv --epochs 1 --log-every 0 --out run > second.out 2> second.err
  echo $? > second.rc
  kill $first; wait $first; exit 0]] ${STABLEBC}
  WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc)
file(READ ${WORK}/second.rc second_rc)
file(READ ${WORK}/second.err second_err)
string(STRIP "${second_rc}" second_rc)
string(STRIP "${second_err}" second_err)
if(NOT second_rc EQUAL 1)
  message(FATAL_ERROR "the second train into a busy folder: expected exit 1, got ${second_rc}: ${second_err}")
endif()
if(NOT second_err MATCHES "^stablebc: error: run is in use by pid [0-9]+ \\(stablebc train --out run\\)")
  message(FATAL_ERROR "the refusal does not name the holder: ${second_err}")
endif()
if(second_err MATCHES "\n")
  message(FATAL_ERROR "the refusal is more than one line: ${second_err}")
endif()
message(STATUS "second train: ${second_err}")
