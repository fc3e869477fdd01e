# tarsus::scene — creature, gait and scene files (JSON), asset lookup, and assembling a
# world and a crowd from a scene. It sits above locomotion and world, so it is a
# top-level library rather than part of engine/.
find_package(nlohmann_json 3 REQUIRED)

tarsus_library(scene SOURCES
  src/json_reader.cpp
  src/creature_file.cpp
  src/gait_file.cpp
  src/assets.cpp
  src/scene.cpp
  src/spawn_groups.cpp
)
target_link_libraries(tarsus_scene
  PUBLIC tarsus::core tarsus::locomotion tarsus::world nlohmann_json::nlohmann_json)
