# Runs CMD (a ;-list) and checks that it refuses its input the way every tarsus program
# must: exit status 2 within TIMEOUT seconds, exactly one line on stderr, matching REGEX.
#   cmake "-DCMD=prog;--flag;value" -DREGEX=--flag [-DTIMEOUT=60] -P expect_refusal.cmake
if(NOT DEFINED TIMEOUT)
  set(TIMEOUT 60)
endif()
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT ${TIMEOUT})
string(REPLACE ";" " " shown "${CMD}")
if(NOT rc STREQUAL "2")
  message(FATAL_ERROR "${shown}\nexpected exit status 2, got '${rc}'\nstdout: ${out}\nstderr: ${err}")
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "${shown}\nexpected exactly one line on stderr, got ${n}:\n${err}")
endif()
if(NOT err MATCHES "${REGEX}")
  message(FATAL_ERROR "${shown}\nstderr does not match '${REGEX}':\n${err}")
endif()
message(STATUS "refused as expected: ${err}")
