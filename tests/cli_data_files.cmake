# HDF5 demonstration files through the command line: train, import, predict
# and inspect read them with --x/--y/--u and --filter; the run's config.json
# records the file's metadata; collect --format robomimic writes one that
# trains as it is; a bad file is one line naming the file and the dataset.
include(${CMAKE_CURRENT_LIST_DIR}/cli_work_folder.cmake)
execute_process(COMMAND ${PYTHON} ${SOURCE}/tests/sources/make_hdf5_fixtures.py ${WORK} RESULT_VARIABLE rc
                OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "make_hdf5_fixtures.py failed (python3-h5py installed?): ${err}")
endif()

set(keys --x obs/robot0_joint_pos --y obs/object)
run(0 train --data robomimic.hdf5 ${keys} --filter train --demos 4 --alg stable_bc --epochs 3 --log-every 0
    --out run)
if(NOT out MATCHES "loaded robomimic.hdf5 \\(robomimic\\): [0-9]+ rows, 4 episodes, nx=7 ny=3 nu=7")
  message(FATAL_ERROR "train did not report the file it read: ${out}")
endif()
file(READ ${WORK}/run/config.json config)
foreach(part [["env_name": "Lift"]] [["filter": "train"]] [["obs/robot0_joint_pos"]] [["demo_names"]])
  string(FIND "${config}" "${part}" at)
  if(at LESS 0)
    message(FATAL_ERROR "config.json lacks ${part}:\n${config}")
  endif()
endforeach()
# The run's config.json retrains it (its data block is a record, not a setting).
run(0 train --config run/config.json --data robomimic.hdf5 ${keys} --filter train --demos 4 --out again)
file(READ ${WORK}/run/policy.pt first)
file(READ ${WORK}/again/policy.pt second)
if(NOT first STREQUAL second)
  message(FATAL_ERROR "train --config run/config.json did not give the same policy")
endif()

run(0 predict --policy run/policy.pt --data robomimic.hdf5 ${keys} --out preds.csv)
run(0 inspect --policy run/policy.pt --data robomimic.hdf5 ${keys})
run(0 import --format d4rl d4rl.hdf5 --x "observations[0:5]" --y "observations[5:]" d4rl_out.csv)
if(NOT out MATCHES "imported 200 rows \\(5 episodes\\) from d4rl.hdf5 \\(d4rl\\)")
  message(FATAL_ERROR "import: ${out}")
endif()
run(0 import minari.hdf5 minari_out.csv)

# collect -> robomimic -> train, the keys taken from the file.
run(0 collect --task intersection --demos 2 --format robomimic --out demos.hdf5)
run(0 train --task intersection --data demos.hdf5 --epochs 2 --log-every 0 --out from_collect)

# Bad files and keys: one line, exit 1 (a bad argument: 2).
run(1 train --data bad_nan.hdf5 ${keys} --epochs 1 --out bad)
if(NOT err MATCHES "^stablebc: error: bad_nan.hdf5: data/demo_3/obs/robot0_joint_pos \\(x\\) row 4, column 2 is nan"
   OR err MATCHES "\n.")
  message(FATAL_ERROR "NaN in a file: ${err}")
endif()
run(1 train --data robomimic.hdf5 --x obs/nope --epochs 1 --out bad)
if(NOT err MATCHES "no dataset data/demo_0/obs/nope \\(data/demo_0/obs has agentview_image")
  message(FATAL_ERROR "a missing key: ${err}")
endif()
run(2 train --data robomimic.hdf5 --epochs 1 --out bad)
if(NOT err MATCHES "needs --x")
  message(FATAL_ERROR "no --x: ${err}")
endif()
run(2 train --data robomimic.hdf5 --x "obs/robot0_joint_pos[2" --epochs 1 --out bad)
run(2 train --data robomimic.hdf5 --format hdf6 --epochs 1 --out bad)


# A file on which libhdf5 1.10 itself loops (found by fuzzing; h5py hangs on
# it too): the watchdog ends the read with one line naming the file.
execute_process(COMMAND ${CMAKE_COMMAND} -E env STABLEBC_HDF5_SECONDS=3
                        ${STABLEBC} import ${SOURCE}/tests/sources/fixtures/libhdf5_loops.hdf5 loops.csv
                WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc EQUAL 1 OR NOT err MATCHES "^stablebc: error: .*libhdf5_loops.hdf5: HDF5 has not finished reading it in 3 s")
  message(FATAL_ERROR "a file libhdf5 loops on: expected exit 1 and the watchdog's line, got ${rc}: ${err}")
endif()
message(STATUS "HDF5 files through train, predict, inspect, import and collect")
