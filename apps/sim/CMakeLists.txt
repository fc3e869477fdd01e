# tarsus-sim: headless runs of a scene with a quality report (issue 5).
find_package(TBB REQUIRED)
tarsus_app(tarsus-sim SOURCES main.cpp)
target_link_libraries(tarsus-sim PRIVATE tarsus::io tarsus::locomotion tarsus::world
  CLI11::CLI11 TBB::tbb)
