# tarsus::gltf — glTF 2.0 export of walks (skinned creatures, terrain, obstacles, one
# animation) and import of a user's rigged model, retargeted onto tarsus's legs.
# tinygltf (Debian libtinygltf-dev) installs a CMake package TinyGLTF with the imported
# target TinyGLTF::TinyGLTF (header tiny_gltf.h, the implementation in libtinygltf.so).
find_package(TinyGLTF REQUIRED)

tarsus_library(gltf SOURCES
  src/glb_builder.cpp
  src/keyframes.cpp
  src/solids.cpp
  src/native.cpp
  src/recorder.cpp
  src/rig_load.cpp
  src/rig_map.cpp
  src/rig_bind.cpp
  src/rig_template.cpp
  src/scene_export.cpp
)
target_link_libraries(tarsus_gltf
  PUBLIC tarsus::core tarsus::locomotion tarsus::world tarsus::scene
  PRIVATE TinyGLTF::TinyGLTF)
