# Writes OUT, a header defining STABLEBC_COMMIT: the commit the sources are at
# ("<hash>", "<hash>+changes" with uncommitted edits; without a git checkout,
# the hash in SOURCE_DIR/.source_commit if an export of the tree left one
# there (scripts/check_docker.sh does), else "unknown").
# Run at every build; the file is only replaced when its text changes, so the
# one source that includes it recompiles only after a commit.
set(commit "unknown")
if(EXISTS "${SOURCE_DIR}/.source_commit" AND NOT EXISTS "${SOURCE_DIR}/.git")
  file(STRINGS "${SOURCE_DIR}/.source_commit" commit LIMIT_COUNT 1 REGEX "^[0-9a-f]+$")
  if(commit STREQUAL "")
    set(commit "unknown")
  endif()
endif()
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
                  OUTPUT_VARIABLE hash RESULT_VARIABLE failed OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT failed)
    set(commit "${hash}")
    execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" diff --quiet HEAD --
                    RESULT_VARIABLE changed ERROR_QUIET)
    if(changed)
      string(APPEND commit "+changes")
    endif()
  endif()
endif()
file(WRITE "${OUT}.tmp" "#define STABLEBC_COMMIT \"${commit}\"\n")
execute_process(COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${OUT}.tmp" "${OUT}")
file(REMOVE "${OUT}.tmp")
