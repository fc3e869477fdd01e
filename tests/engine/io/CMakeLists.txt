find_package(nlohmann_json 3 REQUIRED)

tarsus_test(tarsus-io-tests
  SOURCES creature_file_test.cpp gait_file_test.cpp assets_test.cpp
  LIBS tarsus::io nlohmann_json::nlohmann_json)
