tarsus_test(tarsus-render-tests
  SOURCES camera_test.cpp gl_test.cpp
  LIBS tarsus::render
  TEST_SPEC "~[gl]")
# The window tests need a display: run them under a virtual X server.
find_program(XVFB_RUN xvfb-run REQUIRED)
add_test(NAME tarsus-render-tests:gl
         COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x720x24" $<TARGET_FILE:tarsus-render-tests> "[gl]")
# xvfb-run -a picks the first display without a lock file: two started at once can pick
# the same one, so the tests that start a virtual X server never run together.
set_tests_properties(tarsus-render-tests:gl PROPERTIES TIMEOUT 300 RESOURCE_LOCK xvfb)
# Under AddressSanitizer, Mesa's software driver is unloaded before LeakSanitizer runs,
# so its small allocations (2 × 56 bytes per window) show as "<unknown module>" and no
# suppression can name them: leak detection is off for the window tests only (ASan's
# memory checks and UBSan stay on; every other test keeps leak detection).
if(CMAKE_CXX_FLAGS MATCHES "sanitize=address")
  set_tests_properties(tarsus-render-tests:gl PROPERTIES
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
