find_package(Catch2 2 REQUIRED)
include(Catch)

# One test executable per library; folders mirror the source tree.
foreach(dir engine/core ik engine/world locomotion scene gltf capi python install engine/render
            apps reliability)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()

# libFuzzer targets: only with clang and -DTARSUS_FUZZ=ON (scripts/fuzz.sh sets both).
if(TARSUS_FUZZ AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt")
  add_subdirectory(fuzz)
endif()
