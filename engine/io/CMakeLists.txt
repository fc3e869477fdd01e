# tarsus::io — creature, gait and scene files (JSON), asset lookup, and tarsus-sim's
# report and foot trace.
find_package(nlohmann_json 3 REQUIRED)

tarsus_library(io SOURCES
  src/json_reader.cpp
  src/creature_file.cpp
  src/gait_file.cpp
  src/assets.cpp
  src/scene.cpp
  src/report.cpp
)
target_link_libraries(tarsus_io
  PUBLIC tarsus::core tarsus::locomotion tarsus::world
  PRIVATE nlohmann_json::nlohmann_json)
