# tarsus_bench_cli: the command line, parsed without I/O (also fuzzed: tests/fuzz).
add_library(tarsus_bench_cli STATIC bench_cli.cpp)
target_include_directories(tarsus_bench_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tarsus_bench_cli PUBLIC tarsus_cli_support tarsus::locomotion)
tarsus_warnings(tarsus_bench_cli)
if(TARSUS_BUILD_APPS)
  find_package(TBB REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  tarsus_app(tarsus-bench SOURCES main.cpp crowd_bench.cpp)
  target_link_libraries(tarsus-bench PRIVATE tarsus_bench_cli tarsus::scene tarsus::world
                        tarsus::locomotion TBB::tbb nlohmann_json::nlohmann_json)
endif()
