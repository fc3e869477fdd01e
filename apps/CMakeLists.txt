# Thin programs over the libraries; each is built once its libraries exist.
# Each program's command line is parsed by a small library tarsus_<app>_cli (no I/O,
# see common/include/tarsus/apps/cli_support.h), linked by the program, by
# tarsus-apps-cli-tests and by the fuzz target fuzz-cli. With TARSUS_BUILD_APPS=OFF
# (the fuzz build), tests/apps and tests/fuzz add this folder for those libraries
# only: the folders in TARSUS_CLI_APPS guard their executables with TARSUS_BUILD_APPS.
# (world_bench has no parser of its own: Google Benchmark's BENCHMARK_MAIN reads its flags.)
find_package(CLI11 REQUIRED)
add_subdirectory(common)
set(TARSUS_CLI_APPS terrain ik_bench bench demo sim)
foreach(app terrain ik_bench world_bench sim bench demo)
  if(NOT TARSUS_BUILD_APPS AND NOT app IN_LIST TARSUS_CLI_APPS)
    continue()
  endif()
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${app}/CMakeLists.txt")
    add_subdirectory(${app})
  endif()
endforeach()
