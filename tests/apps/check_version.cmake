# cmake -DPROGRAM=path -DNAME=tarsus-sim -DVERSION=0.1.0 -P check_version.cmake: the
# program's --version exits 0 and prints exactly "NAME VERSION" and a newline.
execute_process(COMMAND "${PROGRAM}" --version RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out STREQUAL "${NAME} ${VERSION}\n" OR NOT err STREQUAL "")
  message(FATAL_ERROR "${NAME} --version: exit ${rc}, stdout \"${out}\", stderr \"${err}\"; "
                      "expected exit 0 and \"${NAME} ${VERSION}\"")
endif()
