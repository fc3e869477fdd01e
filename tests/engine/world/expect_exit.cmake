# cmake -DPROGRAM=... -DARGS=a|b|c -DEXPECTED=N -P expect_exit.cmake
# Runs PROGRAM with ARGS ('|'-separated) and fails unless it exits with EXPECTED and,
# for a non-zero status, prints exactly one line on stderr.
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND "${PROGRAM}" ${args} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(NOT rc EQUAL EXPECTED)
  message(FATAL_ERROR "expected exit status ${EXPECTED}, got ${rc}\nstdout: ${out}\nstderr: ${err}")
endif()
if(NOT EXPECTED EQUAL 0)
  string(STRIP "${err}" stripped)
  string(FIND "${stripped}" "\n" newline)
  if(stripped STREQUAL "" OR NOT newline EQUAL -1)
    message(FATAL_ERROR "expected a one-line error on stderr, got:\n${err}")
  endif()
  message(STATUS "stderr: ${stripped}")
endif()
