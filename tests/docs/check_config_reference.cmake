# Regenerates the config reference into OUT and fails when it differs from COMMITTED.
# Arguments: BASH, SCRIPT (scripts/gen_config_reference.sh), RECEDE, OUT, COMMITTED.
execute_process(COMMAND ${BASH} ${SCRIPT} ${RECEDE} ${OUT}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "gen_config_reference.sh failed (${rc}):\n${out}${err}")
endif()
if(NOT EXISTS "${COMMITTED}")
  message(FATAL_ERROR " docs/config_reference.md is missing: run scripts/gen_config_reference.sh")
endif()
file(READ "${OUT}" generated)
file(READ "${COMMITTED}" committed)
if(NOT generated STREQUAL committed)
  # The start of a diff shows what changed (diff is optional).
  find_program(DIFF diff)
  if(DIFF)
    execute_process(COMMAND ${DIFF} -u ${COMMITTED} ${OUT} OUTPUT_VARIABLE detail)
    string(SUBSTRING "${detail}" 0 4000 detail)
    message(NOTICE "${detail}")
  endif()
  # The leading space keeps CMake from wrapping the line.
  message(FATAL_ERROR
    " docs/config_reference.md is out of date: run scripts/gen_config_reference.sh")
endif()
message(STATUS "docs/config_reference.md is up to date (${OUT})")
