# The deployable forms through the command line: train --export writes ONNX
# and runtime weights beside policy.pt; export picks the form from --out's
# extension or --format; eval --runtime gives the same scores through
# TorchScript, the runtime and ONNX Runtime; bad input is one line.
include(${CMAKE_CURRENT_LIST_DIR}/cli_work_folder.cmake)
function(expect text pattern)
  if(NOT text MATCHES "${pattern}")
    message(FATAL_ERROR "expected '${pattern}' in:\n${text}")
  endif()
endfunction()

run(0 collect --task intersection --demos 3 --out demos.csv)
run(0 train --task intersection --data demos.csv --alg stable_bc --epochs 20 --log-every 0 --export onnx,runtime
    --out run)
expect("${out}" "wrote run/policy.onnx \\(ONNX opset 13, input state \\[batch, 4\\], output action \\[batch, 2\\]")
expect("${out}" "wrote run/policy.sbcw \\(weights of stablebc::runtime")
foreach(f policy.pt policy.onnx policy.sbcw)
  if(NOT EXISTS ${WORK}/run/${f})
    message(FATAL_ERROR "train --export did not write run/${f}")
  endif()
endforeach()

run(0 export run/policy.pt --out by_extension.onnx)
expect("${out}" "ONNX opset 13")
run(0 export --format runtime run/policy.pt --out weights.bin)
run(2 export run/policy.pt --out policy.bin)
expect("${err}" "give --format onnx or runtime")
run(1 export run/config.json --out x.onnx)
expect("${err}" "config.json")
run(2 train --task intersection --data demos.csv --epochs 1 --export tflite --out bad)

# The same 10 rollouts through each runtime: the printed scores agree.
set(lines "")
foreach(rt torchscript runtime onnx)
  run(0 eval --task intersection --policy run/policy.pt --rollouts 10 --runtime ${rt})
  expect("${out}" "10 rollouts through ${rt}: ")
  string(REGEX MATCH ": [a-z ]+ [-0-9.]+ \\+- [0-9.]+" score "${out}")
  list(APPEND lines "${score}")
  run(0 eval --task intersection --policy run/policy.pt --rollouts 2 --runtime ${rt} --json)
  expect("${out}" "\"runtime\": \"${rt}\"")
endforeach()
list(REMOVE_DUPLICATES lines)
list(LENGTH lines distinct)
if(NOT distinct EQUAL 1)
  message(FATAL_ERROR "eval --runtime gave different scores: ${lines}")
endif()
run(2 eval --task air_hockey --player 1 --runtime onnx)
expect("${err}" "--runtime is for --policy")
message(STATUS "train --export, export, eval --runtime: ${lines}")
