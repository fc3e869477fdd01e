find_package(TBB REQUIRED)
tarsus_test(tarsus-world-tests
  SOURCES analytic_ground_test.cpp mesh_io_test.cpp mesh_ply_test.cpp mesh_ply_binary_test.cpp terrain_test.cpp
          world_test.cpp clearance_test.cpp
  LIBS tarsus::world TBB::tbb)

# Smoke tests of tarsus-terrain (plain ctest tests: exit codes and files).
if(TARGET tarsus-terrain)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/terrain-cli")
  file(MAKE_DIRECTORY "${out}")
  add_test(NAME tarsus-terrain:generate-obj
    COMMAND tarsus-terrain generate playground --seed 3 --size 24 --cells 48 --out "${out}/playground.obj")
  add_test(NAME tarsus-terrain:generate-ply
    COMMAND tarsus-terrain generate hills --seed 5 --size 16 --cells 32 --out "${out}/hills.ply")
  set_tests_properties(tarsus-terrain:generate-obj tarsus-terrain:generate-ply
    PROPERTIES FIXTURES_SETUP terrain_cli_files)
  add_test(NAME tarsus-terrain:info-obj COMMAND tarsus-terrain info "${out}/playground.obj")
  add_test(NAME tarsus-terrain:info-ply-z-up
    COMMAND tarsus-terrain info "${out}/hills.ply" --up z --scale 2)
  set_tests_properties(tarsus-terrain:info-obj tarsus-terrain:info-ply-z-up
    PROPERTIES FIXTURES_REQUIRED terrain_cli_files PASS_REGULAR_EXPRESSION "triangles: [1-9]")
  add_test(NAME tarsus-terrain:info-sample
    COMMAND tarsus-terrain info "${CMAKE_CURRENT_SOURCE_DIR}/../../../assets/terrains/step.obj")
  set_tests_properties(tarsus-terrain:info-sample PROPERTIES PASS_REGULAR_EXPRESSION "triangles: [1-9]")
  # Bad inputs: exit status 2 and exactly one line on stderr.
  file(WRITE "${out}/empty.obj" "")
  foreach(case
      "bad-file|info;${out}/empty.obj"
      "missing-file|info;${out}/does-not-exist.ply"
      "unknown-extension|info;${out}/playground.xyz"
      "bad-kind|generate;volcano;--out;${out}/v.obj"
      "bad-up|info;${out}/playground.obj;--up;x"
      "bad-size|generate;flat;--size;-3;--out;${out}/f.obj")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(REMOVE_AT parts 0)
    string(REPLACE ";" "|" args "${parts}")
    add_test(NAME tarsus-terrain:${name}-exits-2
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:tarsus-terrain> "-DARGS=${args}" -DEXPECTED=2
              -P "${PROJECT_SOURCE_DIR}/tests/cmake/expect_exit.cmake")
  endforeach()
  set_tests_properties(tarsus-terrain:bad-up-exits-2 PROPERTIES FIXTURES_REQUIRED terrain_cli_files)
endif()
