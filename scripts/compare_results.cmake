# Compares two results folders of the same grid: every run record equal in
# every field but the timings (and the content hash over them), and
# summary.csv byte for byte. Fails naming the first difference.
#   cmake -DA=<folder> -DB=<folder> -P scripts/compare_results.cmake
# or include() it and call compare_results(<a> <b>).

function(record_without_timing file out_var)
  file(READ ${file} text)
  string(JSON text REMOVE "${text}" timing_seconds)
  string(JSON text REMOVE "${text}" content_hash)
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

function(compare_results a b)
  file(GLOB_RECURSE ra RELATIVE ${a}/runs ${a}/runs/*.json)
  file(GLOB_RECURSE rb RELATIVE ${b}/runs ${b}/runs/*.json)
  list(SORT ra)
  list(SORT rb)
  if(NOT ra STREQUAL rb)
    message(FATAL_ERROR "the folders hold different runs:\n${a}: ${ra}\n${b}: ${rb}")
  endif()
  if(ra STREQUAL "")
    message(FATAL_ERROR "${a} holds no run records")
  endif()
  foreach(r IN LISTS ra)
    record_without_timing(${a}/runs/${r} x)
    record_without_timing(${b}/runs/${r} y)
    if(NOT x STREQUAL y)
      message(FATAL_ERROR "record ${r} differs:\n${a}: ${x}\n---\n${b}: ${y}")
    endif()
  endforeach()
  file(READ ${a}/summary.csv sa)
  file(READ ${b}/summary.csv sb)
  if(NOT sa STREQUAL sb)
    message(FATAL_ERROR "summary.csv differs:\n${a}:\n${sa}\n---\n${b}:\n${sb}")
  endif()
  list(LENGTH ra n)
  message(STATUS "same: ${n} run records (all but timings) and summary.csv of ${a} and ${b}")
endfunction()

if(DEFINED A AND DEFINED B)
  compare_results(${A} ${B})
endif()
