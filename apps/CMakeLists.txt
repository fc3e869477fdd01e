# Thin programs over the libraries; each is built once its libraries exist.
find_package(CLI11 REQUIRED)
foreach(app terrain ik_bench world_bench sim bench demo)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${app}/CMakeLists.txt")
    add_subdirectory(${app})
  endif()
endforeach()
