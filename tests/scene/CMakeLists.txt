tarsus_test(tarsus-scene-tests
  SOURCES creature_file_test.cpp gait_file_test.cpp assets_test.cpp scene_test.cpp
  LIBS tarsus::scene)
