# tarsus_demo_cli: the command line, parsed without I/O and without GL, GLFW or ImGui
# (also fuzzed: tests/fuzz).
add_library(tarsus_demo_cli STATIC demo_cli.cpp)
target_include_directories(tarsus_demo_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tarsus_demo_cli PUBLIC tarsus_cli_support)
tarsus_warnings(tarsus_demo_cli)
if(TARSUS_BUILD_APPS)
  find_package(TBB REQUIRED)
  tarsus_app(tarsus-demo SOURCES main.cpp demo_app.cpp demo_ui.cpp demo_scene.cpp)
  target_link_libraries(tarsus-demo PRIVATE tarsus_demo_cli tarsus::render tarsus::scene
                        tarsus::world tarsus::locomotion TBB::tbb)
endif()
