# tarsus_ik_bench_cli: the command line, parsed without I/O (also fuzzed: tests/fuzz).
add_library(tarsus_ik_bench_cli STATIC ik_bench_cli.cpp)
target_include_directories(tarsus_ik_bench_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tarsus_ik_bench_cli PUBLIC tarsus_cli_support)
tarsus_warnings(tarsus_ik_bench_cli)
if(TARSUS_BUILD_APPS)
  find_package(nlohmann_json 3 REQUIRED)
  tarsus_app(tarsus-ik-bench SOURCES main.cpp)
  target_link_libraries(tarsus-ik-bench PRIVATE tarsus_ik_bench_cli tarsus::ik
                        nlohmann_json::nlohmann_json)
endif()
