# The glTF tests read every exported file with readers tarsus did not write: the Khronos
# glTF-Validator (npm gltf-validator, installed by scripts/install-deps.sh; run by node)
# and assimp (Debian libassimp-dev).
find_package(assimp REQUIRED)
find_package(TinyGLTF REQUIRED)  # the test rig is written with it
find_program(TARSUS_NODE node REQUIRED)
tarsus_test(tarsus-gltf-tests
  SOURCES recorder_test.cpp rig_test.cpp scene_export_test.cpp
  LIBS tarsus::gltf tarsus::scene tarsus::world_query assimp::assimp TinyGLTF::TinyGLTF)
target_compile_definitions(tarsus-gltf-tests PRIVATE TARSUS_NODE_EXECUTABLE="${TARSUS_NODE}")

# tarsus-sim --gltf and --rig, end to end, each file through the validator.
if(TARGET tarsus-sim)
  add_executable(tarsus-gltf-test-rig make_test_rig.cpp)
  target_link_libraries(tarsus-gltf-test-rig PRIVATE tarsus::core TinyGLTF::TinyGLTF)
  tarsus_warnings(tarsus-gltf-test-rig)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/sim-gltf")
  set(check -DSIM=$<TARGET_FILE:tarsus-sim> -DNODE=${TARSUS_NODE}
            -DVALIDATE=${CMAKE_CURRENT_SOURCE_DIR}/validate.mjs
            -DVALIDATOR=${PROJECT_SOURCE_DIR}/scripts/npm/node_modules/gltf-validator)
  add_test(NAME tarsus-sim:gltf-export
           COMMAND ${CMAKE_COMMAND} ${check} -DMODE=export -DOUT=${out}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/sim_gltf_check.cmake)
  add_test(NAME tarsus-sim:gltf-test-rig
           COMMAND tarsus-gltf-test-rig ${out}-rig.glb ${out}-rig.map.json)
  set_tests_properties(tarsus-sim:gltf-test-rig PROPERTIES FIXTURES_SETUP gltf_rig)
  add_test(NAME tarsus-sim:gltf-rig
           COMMAND ${CMAKE_COMMAND} ${check} -DMODE=rig -DOUT=${out}
                   -DRIG=${out}-rig.glb -DMAP=${out}-rig.map.json
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/sim_gltf_check.cmake)
  set_tests_properties(tarsus-sim:gltf-export tarsus-sim:gltf-rig PROPERTIES TIMEOUT 300)
  set_tests_properties(tarsus-sim:gltf-rig PROPERTIES FIXTURES_REQUIRED gltf_rig)
  # A rig that is not there, and a map naming a bone the rig does not have: exit 2, one line.
  add_test(NAME tarsus-sim:rig-missing-exits-2
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:tarsus-sim>
                   "-DARGS=--rig|no-such-rig.glb" -DEXPECTED=2 -DREGEX=no-such-rig.glb
                   -P ${PROJECT_SOURCE_DIR}/tests/cmake/expect_exit.cmake)
  add_test(NAME tarsus-sim:rig-bad-map-exits-2
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:tarsus-sim>
                   "-DARGS=--rig|${out}-rig.glb|--rig-map|${CMAKE_CURRENT_SOURCE_DIR}/data/bad.map.json"
                   -DEXPECTED=2 "-DREGEX=legs.0..bones.1.: no node 'femur_Q1'"
                   -P ${PROJECT_SOURCE_DIR}/tests/cmake/expect_exit.cmake)
  set_tests_properties(tarsus-sim:rig-bad-map-exits-2 PROPERTIES FIXTURES_REQUIRED gltf_rig)
endif()
