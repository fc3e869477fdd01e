# The glTF tests read every exported file with readers tarsus did not write: the Khronos
# glTF-Validator (npm gltf-validator, installed by scripts/install-deps.sh; run by node)
# and assimp (Debian libassimp-dev).
find_package(assimp REQUIRED)
find_package(TinyGLTF REQUIRED)  # the test rig is written with it
find_program(TARSUS_NODE node REQUIRED)
tarsus_test(tarsus-gltf-tests
  SOURCES recorder_test.cpp rig_test.cpp
  LIBS tarsus::gltf tarsus::scene tarsus::world_query assimp::assimp TinyGLTF::TinyGLTF)
target_compile_definitions(tarsus-gltf-tests PRIVATE TARSUS_NODE_EXECUTABLE="${TARSUS_NODE}")
