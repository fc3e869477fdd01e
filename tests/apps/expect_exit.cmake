# Runs CMD (a ;-list) and checks its exit code is CODE and that stderr matches REGEX.
#   cmake -DCMD="prog;arg1;arg2" -DCODE=2 -DREGEX="text" -P expect_exit.cmake
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc STREQUAL "${CODE}")
  message(FATAL_ERROR "expected exit ${CODE}, got ${rc}\nstdout: ${out}\nstderr: ${err}")
endif()
if(DEFINED REGEX AND NOT err MATCHES "${REGEX}")
  message(FATAL_ERROR "stderr does not match '${REGEX}':\n${err}")
endif()
string(REGEX MATCHALL "\n" lines "${err}")
list(LENGTH lines nlines)
message(STATUS "exit ${rc} as expected; stderr (${nlines} lines): ${err}")
