# tarsus-sim: headless runs of a scene with a quality report.
# tarsus_sim_cli: the command line, parsed without I/O (also fuzzed: tests/fuzz).
# tarsus_sim_report: the report and the foot trace (tested by tarsus-sim-report-tests).
add_library(tarsus_sim_cli STATIC sim_cli.cpp)
target_include_directories(tarsus_sim_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tarsus_sim_cli PUBLIC tarsus_cli_support)
tarsus_warnings(tarsus_sim_cli)
if(TARSUS_BUILD_APPS)
  find_package(TBB REQUIRED)
  add_library(tarsus_sim_report STATIC report.cpp)
  target_include_directories(tarsus_sim_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(tarsus_sim_report PUBLIC tarsus::scene tarsus::locomotion tarsus::world)
  tarsus_warnings(tarsus_sim_report)
  tarsus_app(tarsus-sim SOURCES main.cpp)
  target_link_libraries(tarsus-sim PRIVATE tarsus_sim_cli tarsus_sim_report tarsus::scene tarsus::gltf
                        tarsus::locomotion tarsus::world TBB::tbb)
endif()
