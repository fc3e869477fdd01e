find_package(nlohmann_json 3 REQUIRED)

tarsus_test(tarsus-io-tests
  SOURCES creature_file_test.cpp gait_file_test.cpp assets_test.cpp scene_test.cpp report_test.cpp
  LIBS tarsus::io nlohmann_json::nlohmann_json)

# Smoke tests of tarsus-sim (plain add_test: they run the program).
if(TARGET tarsus-sim)
  foreach(mode report bad threads)
    add_test(NAME tarsus-sim:${mode}
      COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:tarsus-sim> -DMODE=${mode}
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sim-${mode}
              -DBAD=${CMAKE_CURRENT_SOURCE_DIR}/data/bad_creature.json
              -P ${CMAKE_CURRENT_SOURCE_DIR}/sim_check.cmake)
    set_tests_properties(tarsus-sim:${mode} PROPERTIES TIMEOUT 300)
  endforeach()
endif()
