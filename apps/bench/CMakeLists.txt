find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
tarsus_app(tarsus-bench SOURCES main.cpp crowd_bench.cpp)
target_link_libraries(tarsus-bench PRIVATE tarsus::io tarsus::world tarsus::locomotion
                      CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json)
