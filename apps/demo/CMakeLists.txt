# tarsus_demo_cli: the command line, parsed without I/O and without GL, GLFW or ImGui
# (also fuzzed: tests/fuzz), and the panel layout arithmetic (unit-tested without a window).
add_library(tarsus_demo_cli STATIC demo_cli.cpp demo_layout.cpp)
target_include_directories(tarsus_demo_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tarsus_demo_cli PUBLIC tarsus_cli_support)
tarsus_warnings(tarsus_demo_cli)
if(TARSUS_BUILD_APPS)
  find_package(TBB REQUIRED)
  tarsus_app(tarsus-demo SOURCES main.cpp demo_app.cpp demo_scene.cpp demo_input.cpp demo_draw.cpp
                                 demo_ui.cpp demo_gait_panel.cpp demo_inspector.cpp demo_panels.cpp)
  target_link_libraries(tarsus-demo PRIVATE tarsus_demo_cli tarsus::render tarsus::scene tarsus::gltf
                        tarsus::world tarsus::locomotion TBB::tbb)
endif()
