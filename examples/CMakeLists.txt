# Programs built against an installed tarsus, as a user's project would:
#   cmake --install build/release --prefix $HOME/tarsus
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=$HOME/tarsus
#   cmake --build build-examples && build-examples/tarsus-example-host
# ctest does the same into a scratch prefix (tests/install).
cmake_minimum_required(VERSION 3.25)
project(tarsus-examples LANGUAGES C CXX)

# The C++ libraries through their CMake package.
find_package(tarsus 0.1 REQUIRED)
add_executable(tarsus-example-host host.cpp)
target_link_libraries(tarsus-example-host PRIVATE tarsus::scene tarsus::locomotion tarsus::world)
target_compile_definitions(tarsus-example-host PRIVATE TARSUS_ASSETS_DIR="${TARSUS_ASSETS_DIR}")

# The C API through pkg-config, as an engine's build would find it (pkg-config searches
# the pkgconfig folders of CMAKE_PREFIX_PATH too).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TARSUS_C REQUIRED IMPORTED_TARGET tarsus-c>=0.1)
add_executable(tarsus-example-c host_c.c)
target_link_libraries(tarsus-example-c PRIVATE PkgConfig::TARSUS_C)
set_target_properties(tarsus-example-c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
