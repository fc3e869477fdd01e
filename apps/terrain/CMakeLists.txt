# tarsus_terrain_cli: the command line, parsed without I/O (also fuzzed: tests/fuzz).
add_library(tarsus_terrain_cli STATIC terrain_cli.cpp)
target_include_directories(tarsus_terrain_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tarsus_terrain_cli PUBLIC tarsus_cli_support tarsus::world)
tarsus_warnings(tarsus_terrain_cli)
if(TARSUS_BUILD_APPS)
  tarsus_app(tarsus-terrain SOURCES main.cpp)
  target_link_libraries(tarsus-terrain PRIVATE tarsus_terrain_cli tarsus::world)
endif()
