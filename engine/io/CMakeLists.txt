# tarsus::io — creature, gait and scene files (JSON), and tarsus-sim's report.
find_package(nlohmann_json 3 REQUIRED)

tarsus_library(io SOURCES
  src/json_reader.cpp
  src/creature_file.cpp
  src/gait_file.cpp
)
target_link_libraries(tarsus_io PUBLIC tarsus::core tarsus::locomotion
  PRIVATE nlohmann_json::nlohmann_json)
