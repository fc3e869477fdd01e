# The C API from C: capi_calls.c is compiled as C99 with -Wpedantic (so the header is
# C, not C++ that happens to compile) and linked with libtarsus_c.so, as an engine's
# plugin would be; the Catch2 driver checks what it reports. Runs in the asan preset too.
add_library(tarsus_capi_calls STATIC capi_calls.c)
target_link_libraries(tarsus_capi_calls PUBLIC tarsus::c m)
set_target_properties(tarsus_capi_calls PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                   C_EXTENSIONS OFF)
target_compile_options(tarsus_capi_calls PRIVATE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${TARSUS_WARNINGS_AS_ERRORS}>:-Werror>)
tarsus_test(tarsus-capi-tests SOURCES capi_test.cpp LIBS tarsus_capi_calls)

# libtarsus_c.so exports the tarsus_* functions and nothing of tarsus's C++ or of the
# libraries inside it (only libstdc++'s shared template instances may show).
add_test(NAME tarsus-capi:exports-only-the-c-api
         COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:tarsus_c>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
