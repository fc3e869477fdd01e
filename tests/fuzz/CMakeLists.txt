# libFuzzer targets (issue 8). Built only with clang and TARSUS_FUZZ=ON:
#   fuzz-mesh      world::loadMesh on a temporary .obj/.off/.ply/.stl file
#   fuzz-creature  io::parseCreature
#   fuzz-gait      io::parseGait
#   fuzz-scene     io::parseScene
#   fuzz-cli       every program's command-line parser (apps/<app>/<app>_cli.cpp): byte 0
#                  picks the program, the rest split on NUL bytes is argv (cli_oracle.h)
# The targets get -fsanitize=fuzzer,address,undefined. For coverage inside the
# libraries they fuzz, the whole build needs -fsanitize=fuzzer-no-link,address,undefined
# in CMAKE_CXX_FLAGS: scripts/fuzz.sh configures such a build folder.
# Seeds: corpus/<target>/; reproducers of past findings: regressions/<target>/ (also
# replayed without a fuzzer by tarsus-reliability-tests).
if(NOT TARSUS_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(WARNING "TARSUS_FUZZ needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}: "
                  "no fuzz targets. Configure with -DCMAKE_CXX_COMPILER=clang++.")
  return()
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(STATUS "tarsus fuzz: CMAKE_CXX_FLAGS has no -fsanitize=fuzzer-no-link: the fuzzers "
                 "will not see coverage inside the libraries (use scripts/fuzz.sh)")
endif()

set(TARSUS_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                           -fno-omit-frame-pointer)
set(TARSUS_FUZZ_TARGETS "")

function(tarsus_fuzz_target name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${TARSUS_FUZZ_SANITIZERS} -g)
  target_link_options(${name} PRIVATE ${TARSUS_FUZZ_SANITIZERS})
  tarsus_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
  # Each seed and each past reproducer runs once: a quick regression check of the
  # sanitized build (the long runs are scripts/fuzz.sh).
  set(dirs "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
    list(APPEND dirs "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
  endif()
  add_test(NAME ${name}:replay COMMAND ${name} -runs=0 ${dirs})
  set_tests_properties(${name}:replay PROPERTIES TIMEOUT 300)
  set(TARSUS_FUZZ_TARGETS ${TARSUS_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

tarsus_fuzz_target(fuzz-mesh fuzz_mesh.cpp tarsus::scene tarsus::world)
tarsus_fuzz_target(fuzz-creature fuzz_creature.cpp tarsus::scene)
tarsus_fuzz_target(fuzz-gait fuzz_gait.cpp tarsus::scene)
tarsus_fuzz_target(fuzz-scene fuzz_scene.cpp tarsus::scene)

# The command-line parsers are libraries of apps/ (tarsus_<app>_cli); the fuzz build has
# TARSUS_BUILD_APPS=OFF, so add that folder here for those libraries only.
if(NOT TARGET tarsus_terrain_cli)
  add_subdirectory("${PROJECT_SOURCE_DIR}/apps" "${PROJECT_BINARY_DIR}/apps-cli")
endif()
tarsus_fuzz_target(fuzz-cli fuzz_cli.cpp tarsus_terrain_cli tarsus_ik_bench_cli tarsus_bench_cli
                   tarsus_demo_cli tarsus_sim_cli)

add_custom_target(tarsus-fuzzers DEPENDS ${TARSUS_FUZZ_TARGETS})
