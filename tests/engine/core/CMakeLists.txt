tarsus_test(tarsus-core-tests
  SOURCES math_test.cpp rng_test.cpp result_test.cpp atomic_file_test.cpp
  LIBS tarsus::core)
