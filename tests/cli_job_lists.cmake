# Job lists: `reproduce --emit-jobs` writes one self-contained command per run
# (and per data item); running them, in any process, then gathering, gives the
# records of a local reproduction (all but their timings) and the same summary,
# byte for byte. A record's own command reruns it in an empty folder.
#   cmake -DSTABLEBC=<binary> -DWORK=<dir> -P cli_job_lists.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "exit code ${rc}: ${ARGN}\n${out}${err}")
  endif()
  set(output "${out}${err}" PARENT_SCOPE)
endfunction()

function(expect_failure fragment)
  execute_process(COMMAND ${STABLEBC} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "${fragment}")
    message(FATAL_ERROR "expected failure with '${fragment}': stablebc ${ARGN}\nexit ${rc}\n${out}${err}")
  endif()
endfunction()

include(${CMAKE_CURRENT_LIST_DIR}/../scripts/compare_results.cmake)  # compare_results, record_without_timing

set(grid reproduce --task intersection --demos 2,3 --reps 2 --algs bc,stable_bc --epochs 3 --rollouts 2)
run(${STABLEBC} ${grid} --jobs 2 --out ${WORK}/local)
run(${STABLEBC} ${grid} --out ${WORK}/jobs --emit-jobs ${WORK}/lists)
file(STRINGS ${WORK}/lists/jobs.txt jobs)
file(STRINGS ${WORK}/lists/data.txt data)
list(LENGTH jobs n_jobs)
list(LENGTH data n_data)
if(NOT n_jobs EQUAL 8 OR NOT n_data EQUAL 4)
  message(FATAL_ERROR "expected 8 runs and 4 data items, got ${n_jobs} and ${n_data}")
endif()
file(READ ${WORK}/lists/slurm.sbatch sbatch)
if(NOT sbatch MATCHES "#SBATCH --array=1-8" OR NOT sbatch MATCHES "cpus-per-task=1")
  message(FATAL_ERROR "slurm.sbatch lacks its array:\n${sbatch}")
endif()
file(READ ${WORK}/lists/submit.sh submit)
if(NOT submit MATCHES "dependency=afterok")
  message(FATAL_ERROR "submit.sh does not order the data before the runs:\n${submit}")
endif()
if(EXISTS ${WORK}/jobs/runs)
  message(FATAL_ERROR "--emit-jobs ran something")
endif()

# A cluster's MaxArraySize: with 4, arrays of at most 3 tasks (Slurm refuses an
# index >= MaxArraySize), each with its offset into the list, the runs after
# every data array. Each line of a list is one array task's, exactly once.
run(${STABLEBC} ${grid} --out ${WORK}/jobs --emit-jobs ${WORK}/small_arrays --max-array-size 4)
file(READ ${WORK}/small_arrays/submit.sh submit)
string(REGEX MATCHALL "--array=1-[0-9]+ --export=ALL,STABLEBC_JOB_OFFSET=[0-9]+ [^\n]*/[a-z]+\\.sbatch" arrays
       "${submit}")
string(REGEX REPLACE "--export=ALL,STABLEBC_JOB_OFFSET=|'?${WORK}/small_arrays'?/" "" arrays "${arrays}")
if(NOT arrays STREQUAL "--array=1-3 0 data.sbatch;--array=1-1 3 data.sbatch;--array=1-3 0 slurm.sbatch;--array=1-3 3 slurm.sbatch;--array=1-2 6 slurm.sbatch")
  message(FATAL_ERROR "expected data arrays of 3+1 and run arrays of 3+3+2, got ${arrays}:\n${submit}")
endif()
if(NOT submit MATCHES "--dependency=afterok\\$\\{data\\}")
  message(FATAL_ERROR "the runs do not wait for every data array:\n${submit}")
endif()
set(covered "")
foreach(chunk "1;3;0" "2;3;3" "3;2;6")
  list(GET chunk 1 size)
  list(GET chunk 2 offset)
  foreach(i RANGE 1 ${size})
    execute_process(COMMAND ${CMAKE_COMMAND} -E env SLURM_ARRAY_TASK_ID=${i} STABLEBC_JOB_OFFSET=${offset}
                            sh -c "eval \"$(grep '^line=' slurm.sbatch)\"; printf '%s' \"$line\""
                    WORKING_DIRECTORY ${WORK}/small_arrays OUTPUT_VARIABLE line)
    list(APPEND covered "${line}")
  endforeach()
endforeach()
file(STRINGS ${WORK}/small_arrays/jobs.txt small_jobs)
if(NOT covered STREQUAL small_jobs)
  message(FATAL_ERROR "the arrays' tasks do not run each line once:\n${covered}\n---\n${small_jobs}")
endif()
expect_failure("--max-array-size" ${grid} --out ${WORK}/jobs --emit-jobs ${WORK}/x --max-array-size 1)

# The lists run as GNU parallel would run them: each line its own process.
foreach(line IN LISTS data jobs)
  run(sh -c "${line}")
endforeach()
run(${STABLEBC} reproduce --config ${WORK}/jobs/experiment.json --out ${WORK}/jobs)
if(NOT output MATCHES "8 already finished, 0 to do")
  message(FATAL_ERROR "the gathering run did not find the jobs' records:\n${output}")
endif()
compare_results(${WORK}/local ${WORK}/jobs)

# A record's command reruns that run alone, in an empty folder, to the same record.
file(READ ${WORK}/local/runs/stable_bc/demos3_rep1.json text)
string(JSON command GET "${text}" command)
string(REGEX REPLACE "^stablebc " "" args "${command}")
separate_arguments(args UNIX_COMMAND "${args}")
file(MAKE_DIRECTORY ${WORK}/rerun)
execute_process(COMMAND ${STABLEBC} ${args} WORKING_DIRECTORY ${WORK}/rerun RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the record's command failed: ${command}\n${out}${err}")
endif()
record_without_timing(${WORK}/local/runs/stable_bc/demos3_rep1.json a)
record_without_timing(${WORK}/rerun/runs/stable_bc/demos3_rep1.json b)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "the rerun differs:\n${a}\n---\n${b}")
endif()
file(GLOB rerun_records ${WORK}/rerun/runs/*/*.json)
list(LENGTH rerun_records n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "the record's command ran ${n} runs, not 1")
endif()

expect_failure("is not a run of this grid" ${grid} --out ${WORK}/jobs --only stable_bc/demos7_rep0)
expect_failure("ALGORITHM/demosD_repR" ${grid} --out ${WORK}/jobs --only stable_bc)
expect_failure("needs --only" ${grid} --out ${WORK}/jobs --data-only)

# The report over the gathered folder: both files, twice the same, the figure embedded.
foreach(pass 1 2)
  execute_process(COMMAND ${STABLEBC} report --from ${WORK}/local RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "claims: ")
    message(FATAL_ERROR "report --from failed: ${out}${err}")
  endif()
  file(READ ${WORK}/local/report.md md${pass})
  file(READ ${WORK}/local/report.html html${pass})
endforeach()
if(NOT md1 STREQUAL md2 OR NOT html1 STREQUAL html2)
  message(FATAL_ERROR "two reports of the same records differ")
endif()
if(NOT md1 MATCHES "\\| intersection \\| Stable-BC has a lower total cost than BC" OR
   NOT html1 MATCHES "data:image/png;base64,iVBORw0KGgo")
  message(FATAL_ERROR "the report lacks the claims table or the embedded figure")
endif()
expect_failure("no such folder" report --from ${WORK}/nowhere)
expect_failure("no results here" report --from ${WORK}/rerun/runs)
