find_package(TBB REQUIRED)
tarsus_app(tarsus-demo SOURCES main.cpp demo_app.cpp demo_ui.cpp demo_scene.cpp)
target_link_libraries(tarsus-demo PRIVATE tarsus::render tarsus::io tarsus::world
                      tarsus::locomotion CLI11::CLI11 TBB::tbb)
