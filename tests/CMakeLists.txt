find_package(Catch2 2 REQUIRED)
include(Catch)

# One test executable per library; folders mirror the source tree.
foreach(dir engine/core ik engine/world locomotion engine/io engine/render apps)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
