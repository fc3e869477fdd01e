# cmake -DPROGRAM=... -DARGS=a|b|c -DEXPECTED=N [-DREGEX=text] -P expect_exit.cmake
# Runs PROGRAM with ARGS ('|'-separated) and fails unless it exits with EXPECTED and,
# for a non-zero status, prints exactly one line on stderr (matching REGEX if given).
# Shared by every program's smoke tests.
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
  if(DEFINED REGEX AND NOT stripped MATCHES "${REGEX}")
    message(FATAL_ERROR "stderr does not match '${REGEX}': ${stripped}")
  endif()
  message(STATUS "stderr: ${stripped}")
endif()
