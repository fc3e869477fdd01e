tarsus_test(tarsus-render-tests
  SOURCES camera_test.cpp gl_test.cpp
  LIBS tarsus::render
  TEST_SPEC "~[gl]")
# The window tests need a display: run them under a virtual X server.
find_program(XVFB_RUN xvfb-run REQUIRED)
add_test(NAME tarsus-render-tests:gl
         COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x720x24" $<TARGET_FILE:tarsus-render-tests> "[gl]")
set_tests_properties(tarsus-render-tests:gl PROPERTIES TIMEOUT 300)
