tarsus_test(tarsus-ik-tests
  SOURCES
    alloc_test.cpp
    analytic_test.cpp
    ccd_test.cpp
    chain_test.cpp
    fabrik_test.cpp
    gradient_test.cpp
    jacobian_test.cpp
    leg_test.cpp
    tree_test.cpp
    two_bone_test.cpp
  LIBS tarsus::ik)

# Smoke test of the bench: a quick run must succeed and write JSON with the schema.
if(TARGET tarsus-ik-bench)
  set(_ik_bench_json "${CMAKE_CURRENT_BINARY_DIR}/ik-bench-smoke.json")
  add_test(NAME tarsus-ik-bench-smoke
           COMMAND tarsus-ik-bench --quick --json "${_ik_bench_json}")
  set_tests_properties(tarsus-ik-bench-smoke PROPERTIES
    TIMEOUT 300 FIXTURES_SETUP ik_bench_json)
  add_test(NAME tarsus-ik-bench-smoke-json
           COMMAND ${CMAKE_COMMAND} -DJSON_FILE=${_ik_bench_json}
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/check_bench_json.cmake")
  set_tests_properties(tarsus-ik-bench-smoke-json PROPERTIES FIXTURES_REQUIRED ik_bench_json)
endif()
