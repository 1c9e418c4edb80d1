# Integer flags are range-checked on their text: out-of-range values are usage
# errors (exit code 2, one line naming the value), never clamped or wrapped.
function(expect_usage_error value)
  execute_process(COMMAND ${STABLEBC} ${ARGN} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  string(STRIP "${err}" err)
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "stablebc ${ARGN}: expected exit code 2, got '${rc}' (${err})")
  endif()
  if(err MATCHES "\n")
    message(FATAL_ERROR "stablebc ${ARGN}: error is more than one line: ${err}")
  endif()
  string(FIND "${err}" "${value}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "stablebc ${ARGN}: the error does not name '${value}': ${err}")
  endif()
  message(STATUS "stablebc ${ARGN}: ${err}")
endfunction()

expect_usage_error(99999999999999999999 train --data x.csv --epochs 99999999999999999999)
expect_usage_error(-1 train --data x.csv --seed -1)
expect_usage_error(18446744073709551616 train --data x.csv --seed 18446744073709551616)
expect_usage_error(99999999999999999999 reproduce --reps 99999999999999999999)
expect_usage_error(2000000 reproduce --reps 2000000)
expect_usage_error(1e400 train --data x.csv --lr 1e400)
# Settings typed on the command line (--set, --param) are arguments too.
expect_usage_error("--param bogus=1: unknown key 'bogus'" sweep --task intersection --param bogus=1)
expect_usage_error("key 'lambda2_eig' must be a finite number" sweep --task intersection --param lambda2=nan)
expect_usage_error("--set: key 'lambda2_eig' must be a finite number" reproduce --task intersection --set lambda2=nan)
expect_usage_error("--set: unknown key 'bogus'" reproduce --task intersection --set bogus=1)
expect_usage_error("--set: unknown key 'bogus'" sweep --task intersection --param lambda2=1 --set bogus=1)
# inspect: one policy on a dataset, or a whole results folder, not both.
expect_usage_error("needs --policy and --data" inspect --policy p.pt)
expect_usage_error("--results takes no --policy" inspect --results . --policy p.pt)
# eval: one thing to roll out, and the scripted expert only where a task has one.
expect_usage_error("--expert is for the tasks with a scripted expert to roll out: arm and arm_acceleration" eval --task intersection --expert)
expect_usage_error("give one of --policy, --player and --expert" eval --task arm --expert --policy p.pt)
expect_usage_error("--runtime is for --policy" eval --task arm --expert --runtime onnx)

# predict never writes over its own input.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/own_input.csv "x0,x1,y0,y1\n1,2,3,4\n")
execute_process(COMMAND ${STABLEBC} predict --policy missing.pt --data own_input.csv --out ./own_input.csv
                WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "is the --data file")
  message(FATAL_ERROR "predict --out onto its --data: expected exit 2 naming it, got ${rc}: ${err}")
endif()
