# Built by tests/install against a scratch install: the examples as a user builds them,
# and every installed header compiled against the install alone (C++; the C API's
# header as C too), so that none includes a file that stays in the source tree.
cmake_minimum_required(VERSION 3.25)
project(tarsus-install-check LANGUAGES C CXX)

add_subdirectory("${TARSUS_EXAMPLES_DIR}" examples)
find_package(tarsus 0.1 REQUIRED)  # imported targets are seen only where they were found

file(GLOB_RECURSE headers RELATIVE "${TARSUS_PREFIX}/include" "${TARSUS_PREFIX}/include/tarsus/*.h")
set(all "")
foreach(h IN LISTS headers)
  string(APPEND all "#include \"${h}\"\n")
endforeach()
file(WRITE "${CMAKE_BINARY_DIR}/all_headers.cpp" "${all}int main() { return 0; }\n")
file(WRITE "${CMAKE_BINARY_DIR}/c_header.c"
     "#include \"tarsus/c/tarsus.h\"\nint main(void) { return tarsus_version()[0] == 0; }\n")
add_executable(tarsus-all-headers "${CMAKE_BINARY_DIR}/all_headers.cpp")
target_link_libraries(tarsus-all-headers PRIVATE tarsus::scene tarsus::c)
add_executable(tarsus-c-header "${CMAKE_BINARY_DIR}/c_header.c")
target_link_libraries(tarsus-c-header PRIVATE tarsus::c)
set_target_properties(tarsus-c-header PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                  C_EXTENSIONS OFF)
target_compile_options(tarsus-c-header PRIVATE -Wall -Wextra -Wpedantic -Werror)
