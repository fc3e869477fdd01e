cmake_minimum_required(VERSION 3.25)
project(tarsus VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Real-time procedural locomotion for many-legged creatures")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TARSUS_BUILD_APPS "Build the programs in apps/" ON)
option(TARSUS_BUILD_TESTS "Build the Catch2 tests in tests/" ON)
option(TARSUS_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(TARSUS_WARNINGS_AS_ERRORS "Treat warnings in tarsus's own code as errors" ON)
option(TARSUS_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
option(TARSUS_BUILD_PYTHON
       "Build the Python module (python/; pybind11 for Debian's /usr/bin/python3)" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(TarsusTarget)
# Where `cmake --install` puts assets/ (relative to the prefix). The scene library also
# looks there for them (tarsus/scene/assets.h).
set(TARSUS_INSTALL_ASSETS_DIR "${CMAKE_INSTALL_DATADIR}/tarsus/assets")

find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)

# Libraries, in dependency order. Each folder has its own CMakeLists.txt.
set(TARSUS_LIBRARY_DIRS engine/core ik engine/world locomotion scene gltf capi engine/render)
foreach(dir IN LISTS TARSUS_LIBRARY_DIRS)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
include(TarsusPackage)

if(TARSUS_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(TARSUS_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(TARSUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
