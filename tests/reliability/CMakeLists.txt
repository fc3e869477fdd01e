# tarsus-reliability-tests (issue 8): the extreme-parameter catalogue and the fuzzers'
# seed corpus and regression reproducers replayed through the loaders (no fuzzer
# needed); then bad command lines of every program, and a short soak of tarsus-sim.
find_package(Catch2 2 REQUIRED)
include(Catch)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The tree's root, also when this folder is added by tests/reliability/standalone.
get_filename_component(TARSUS_RELIABILITY_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

tarsus_test(tarsus-reliability-tests
  SOURCES extreme_params_test.cpp fuzz_replay_test.cpp
  LIBS tarsus::scene tarsus::world tarsus::locomotion TBB::tbb nlohmann_json::nlohmann_json)
target_include_directories(tarsus-reliability-tests PRIVATE "${TARSUS_RELIABILITY_ROOT}/tests/fuzz")

# Bad command lines: exit status 2, one line on stderr naming the flag or file. Each
# case is "name|regex|program|arg|arg...".
set(data "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(assets "${TARSUS_RELIABILITY_ROOT}/assets")
set(scratch "${CMAKE_CURRENT_BINARY_DIR}/cli")
file(MAKE_DIRECTORY "${scratch}")
set(cases
  "sim-dt-nan|--dt|tarsus-sim|--dt|nan"
  "sim-seconds-nan|--seconds|tarsus-sim|--seconds|nan"
  "sim-seconds-huge|--seconds|tarsus-sim|--seconds|1e7"
  "sim-dt-zero|--dt|tarsus-sim|--dt|0"
  "sim-count-zero|--count|tarsus-sim|--count|0"
  "sim-count-huge|--count|tarsus-sim|--count|99999999999"
  "sim-threads-zero|--threads|tarsus-sim|--threads|0"
  "sim-up-x|--up|tarsus-sim|--up|x"
  "sim-scale-nan|scale|tarsus-sim|--terrain|${TARSUS_RELIABILITY_ROOT}/assets/terrains/step.obj|--scale|nan"
  "sim-scale-without-terrain|--terrain|tarsus-sim|--scale|2"
  "sim-unknown-flag|--bogus|tarsus-sim|--bogus"
  "sim-unknown-creature|unicorn|tarsus-sim|--creature|unicorn"
  "sim-unknown-gait|nogait|tarsus-sim|--gait|nogait"
  "sim-missing-scene|no-such-scene.json|tarsus-sim|--scene|no-such-scene.json"
  "sim-overflow-scene|terrain.size: must be a finite number|tarsus-sim|--scene|${data}/overflow_scene.json"
  "sim-empty-terrain|empty.obj|tarsus-sim|--terrain|${data}/empty.obj"
  "sim-missing-assets|assets|tarsus-sim|--assets|${scratch}/no-assets-here"
  "terrain-size-nan|size|tarsus-terrain|generate|flat|--size|nan|--out|${scratch}/t.obj"
  "terrain-cells-zero|--cells|tarsus-terrain|generate|flat|--cells|0|--out|${scratch}/t.obj"
  "terrain-scale-nan|scale|tarsus-terrain|info|${TARSUS_RELIABILITY_ROOT}/assets/terrains/step.obj|--scale|nan"
  "terrain-no-subcommand|subcommand|tarsus-terrain"
  "bench-seconds-nan|--seconds|tarsus-bench|--seconds|nan|--creatures|1|--threads|1|--lod|off"
  "bench-creatures-zero|--creatures|tarsus-bench|--creatures|0"
  "bench-unknown-species|unicorn|tarsus-bench|--species|unicorn|--creatures|1|--threads|1|--lod|off"
  "demo-width-tiny|--width|tarsus-demo|--width|10"
  "demo-bad-spawn|--spawn|tarsus-demo|--spawn|:3"
  "sim-spawn-zero|--spawn ant:0|tarsus-sim|--spawn|ant:0"
  "sim-spawn-unknown|--spawn unicorn:2: unknown creature|tarsus-sim|--spawn|unicorn:2"
  "sim-missing-terrain|--terrain no-such-mesh.ply: |tarsus-sim|--terrain|no-such-mesh.ply"
  "sim-keep-obstacles-alone|--keep-obstacles|tarsus-sim|--keep-obstacles"
  "bench-spawn-some-counts|COUNT on every|tarsus-bench|--spawn|spider:10|--spawn|ant"
  "demo-missing-terrain|--terrain no-such-mesh.ply: |tarsus-demo|--terrain|no-such-mesh.ply"
  "ik-bench-unknown-flag|--bogus|tarsus-ik-bench|--bogus")
foreach(case IN LISTS cases)
  string(REPLACE "|" ";" parts "${case}")
  list(POP_FRONT parts name regex program)
  if(NOT TARGET ${program})
    continue()
  endif()
  set(cmd "$<TARGET_FILE:${program}>")
  if(parts)
    string(APPEND cmd ";${parts}")
  endif()
  add_test(NAME tarsus-reliability:cli-${name}
    COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" "-DREGEX=${regex}"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/expect_refusal.cmake")
  set_tests_properties(tarsus-reliability:cli-${name} PROPERTIES TIMEOUT 120
    ENVIRONMENT "TARSUS_ASSETS=${assets}")
endforeach()

# A short soak (about a minute of wall time): scripts/soak.sh on tarsus-sim.
if(TARGET tarsus-sim)
  add_test(NAME tarsus-reliability:soak-short
    COMMAND bash "${TARSUS_RELIABILITY_ROOT}/scripts/soak.sh" --sim $<TARGET_FILE:tarsus-sim>
            --creatures 48 --seconds 60 --out "${CMAKE_CURRENT_BINARY_DIR}/soak-short"
            --result "${CMAKE_CURRENT_BINARY_DIR}/soak-short/result.json")
  set_tests_properties(tarsus-reliability:soak-short PROPERTIES TIMEOUT 600
    ENVIRONMENT "TARSUS_ASSETS=${assets}")
  # Its result file is JSON that holds what the soak checked, and the report beside it.
  add_test(NAME tarsus-reliability:soak-short-result
    COMMAND ${CMAKE_COMMAND} "-DFILE=${CMAKE_CURRENT_BINARY_DIR}/soak-short/result.json"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/check_soak_result.cmake")
  set_tests_properties(tarsus-reliability:soak-short-result PROPERTIES
    DEPENDS tarsus-reliability:soak-short)
endif()
