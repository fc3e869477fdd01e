# tarsus::c — the C API (include/tarsus/c/tarsus.h) over world, locomotion and scene:
# opaque handles, plain structs, status codes with a message, no exceptions across the
# boundary. A shared library (libtarsus_c.so) for engines' plugin systems: it exports
# the tarsus_* functions only (hidden visibility, and the static tarsus libraries'
# symbols kept inside with --exclude-libs), so a host's own copy of GLM, TBB or
# nlohmann-json never clashes with ours.
#
# tarsus_c_objects: the same code as an object library, linked into the Python module
# (python/) so that it needs no libtarsus_c.so at run time.
add_library(tarsus_c_objects OBJECT
  src/capi_common.cpp
  src/capi_world.cpp
  src/capi_creature.cpp
  src/capi_crowd.cpp
)
target_include_directories(tarsus_c_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
target_link_libraries(tarsus_c_objects PUBLIC tarsus::scene tarsus::locomotion tarsus::world)
set_target_properties(tarsus_c_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
                                                  CXX_VISIBILITY_PRESET hidden
                                                  VISIBILITY_INLINES_HIDDEN ON)
tarsus_warnings(tarsus_c_objects)

add_library(tarsus_c SHARED $<TARGET_OBJECTS:tarsus_c_objects>)
add_library(tarsus::c ALIAS tarsus_c)
target_include_directories(tarsus_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tarsus_c PRIVATE tarsus::scene tarsus::locomotion tarsus::world)
target_link_options(tarsus_c PRIVATE "LINKER:--exclude-libs,ALL" "LINKER:--no-undefined")
# 0.x: the ABI may change with the minor version, so the soname carries both.
set_target_properties(tarsus_c PROPERTIES
  EXPORT_NAME c
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
tarsus_install(tarsus_c)
install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/include/"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" COMPONENT development)
