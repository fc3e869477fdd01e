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
# Where an install keeps the assets, for findAssetsDir: the absolute folder for this
# configuration's prefix, and the way there from the installed library folder.
file(RELATIVE_PATH TARSUS_LIBDIR_TO_ASSETS "${CMAKE_INSTALL_FULL_LIBDIR}"
     "${CMAKE_INSTALL_PREFIX}/${TARSUS_INSTALL_ASSETS_DIR}")
set_source_files_properties(src/assets.cpp PROPERTIES COMPILE_DEFINITIONS
  "TARSUS_INSTALLED_ASSETS_DIR=\"${CMAKE_INSTALL_PREFIX}/${TARSUS_INSTALL_ASSETS_DIR}\";TARSUS_LIBDIR_TO_ASSETS=\"${TARSUS_LIBDIR_TO_ASSETS}\"")
target_link_libraries(tarsus_scene PRIVATE ${CMAKE_DL_LIBS})
