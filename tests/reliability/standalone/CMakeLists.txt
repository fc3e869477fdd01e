# A wrapper project for building tests/fuzz and tests/reliability before the top-level
# CMakeLists adds them itself: scripts/fuzz.sh and scripts/soak.sh configure this folder
# as the source when the top-level CMakeLists does not mention tests/fuzz. It adds the
# whole tree, then the two folders (targets are global, so they link tarsus::io as if
# they were inside it).
cmake_minimum_required(VERSION 3.25)
project(tarsus_reliability LANGUAGES C CXX)
get_filename_component(TARSUS_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
option(TARSUS_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
enable_testing()
add_subdirectory("${TARSUS_ROOT}" tarsus)
if(NOT TARGET fuzz-mesh)
  add_subdirectory("${TARSUS_ROOT}/tests/fuzz" tests/fuzz)
endif()
if(NOT TARGET tarsus-reliability-tests AND TARSUS_BUILD_TESTS)
  add_subdirectory("${TARSUS_ROOT}/tests/reliability" tests/reliability)
endif()
