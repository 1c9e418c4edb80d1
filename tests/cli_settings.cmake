# How the train command layers its settings: the task's defaults, then
# --config FILE, then the flags given; and a run's config.json fed back to
# `train --config` writes the same config.json and the same loss curve.
#   cmake -DSTABLEBC=<binary> -DWORK=<dir> -P cli_settings.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run)
  execute_process(COMMAND ${STABLEBC} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "exit code ${rc}: stablebc ${ARGN}\n${out}${err}")
  endif()
endfunction()

function(expect_json file key expected)
  file(READ ${file} text)
  string(JSON value GET "${text}" ${key})
  if(NOT "${value}" STREQUAL "${expected}")
    message(FATAL_ERROR "${file}: ${key} is '${value}', expected '${expected}'")
  endif()
endfunction()

# The loss curve without its wall-time column (the last).
function(curve_without_time file out_var)
  file(STRINGS ${file} lines)
  set(kept "")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE ",[^,]*$" "" line "${line}")
    list(APPEND kept "${line}")
  endforeach()
  set(${out_var} "${kept}" PARENT_SCOPE)
endfunction()

run(collect --task intersection --demos 2 --seed 3 --out ${WORK}/demos.csv)

# Task defaults with two flags on top: the flags win, the rest is the task's.
run(train --task intersection --alg ccil_stable_bc --data ${WORK}/demos.csv --lr 0.001 --epochs 3
    --seed 5 --log-every 0 --out ${WORK}/a)
expect_json(${WORK}/a/config.json lr 0.001)
expect_json(${WORK}/a/config.json epochs 3)
expect_json(${WORK}/a/config.json lambda2_eig 10.0)
expect_json(${WORK}/a/config.json normalization none)
expect_json(${WORK}/a/config.json algorithm ccil_stable_bc)
expect_json(${WORK}/a/config.json seed 5)

# The file over the defaults, a flag over the file.
run(train --config ${WORK}/a/config.json --data ${WORK}/demos.csv --epochs 2 --log-every 0 --out ${WORK}/b)
expect_json(${WORK}/b/config.json epochs 2)
expect_json(${WORK}/b/config.json lr 0.001)
expect_json(${WORK}/b/config.json algorithm ccil_stable_bc)

# Fed back alone, the run again: the same settings and the same losses.
run(train --config ${WORK}/a/config.json --data ${WORK}/demos.csv --log-every 0 --out ${WORK}/c)
file(READ ${WORK}/a/config.json config_a)
file(READ ${WORK}/c/config.json config_c)
if(NOT config_a STREQUAL config_c)
  message(FATAL_ERROR "config.json differs after train --config:\n${config_a}\n${config_c}")
endif()
curve_without_time(${WORK}/a/loss_curve.csv curve_a)
curve_without_time(${WORK}/c/loss_curve.csv curve_c)
if(NOT curve_a STREQUAL curve_c)
  message(FATAL_ERROR "the loss curves differ after train --config:\n${curve_a}\n${curve_c}")
endif()

# An unknown key is named.
file(WRITE ${WORK}/bad.json "{\"lr\": 0.001, \"lamda2_eig\": 3}")
execute_process(COMMAND ${STABLEBC} train --config ${WORK}/bad.json --data ${WORK}/demos.csv --out ${WORK}/d
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "bad.json: unknown key 'lamda2_eig'")
  message(FATAL_ERROR "expected a refusal naming the key, got exit ${rc}: ${err}")
endif()
