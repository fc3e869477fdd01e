# Smoke tests of the programs: each runs a real, short job and its output is checked.
add_executable(tarsus-png-check png_check.cpp)
target_link_libraries(tarsus-png-check PRIVATE tarsus::render CLI11::CLI11)
tarsus_warnings(tarsus-png-check)
find_program(XVFB_RUN xvfb-run REQUIRED)

# The programs' command-line parsers (apps/<app>/<app>_cli.cpp, no I/O): random argument
# lists and the fuzz-cli corpus and reproducers, through tests/fuzz/cli_oracle.h. With
# TARSUS_BUILD_APPS=OFF the parser libraries come from adding apps/ for them only.
if(NOT TARGET tarsus_terrain_cli)
  add_subdirectory("${PROJECT_SOURCE_DIR}/apps" "${PROJECT_BINARY_DIR}/apps-cli")
endif()
tarsus_test(tarsus-apps-cli-tests
  SOURCES cli_parse_test.cpp demo_layout_test.cpp
  LIBS tarsus_terrain_cli tarsus_ik_bench_cli tarsus_bench_cli tarsus_demo_cli tarsus_sim_cli)
target_include_directories(tarsus-apps-cli-tests PRIVATE "${PROJECT_SOURCE_DIR}/tests/fuzz")

if(TARGET tarsus-demo)
  set(shot "${CMAKE_CURRENT_BINARY_DIR}/demo-smoke.png")
  # 90 frames of the default scene with a spider selected (the camera follows it and
  # draws a magenta selection ring), then the screenshot is checked.
  add_test(NAME tarsus-demo:smoke-run
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x720x24" $<TARGET_FILE:tarsus-demo>
                   --frames 90 --width 960 --height 540 --spawn spider:3 --select 0
                   --panel gait --screenshot ${shot})
  add_test(NAME tarsus-demo:smoke-png
           COMMAND tarsus-png-check ${shot} --size 960x540 --nonuniform
                   --color ff00ff --tolerance 30 --min-pixels 20)
  set_tests_properties(tarsus-demo:smoke-run PROPERTIES TIMEOUT 300 FIXTURES_SETUP demo_png
                                                   RESOURCE_LOCK xvfb)
  set_tests_properties(tarsus-demo:smoke-png PROPERTIES FIXTURES_REQUIRED demo_png)
  # The demo driven like a user (demo_user_test.py): xdotool clicks and keys, ImageMagick
  # screenshots, Dear ImGui's window rectangles from --dump-ui. A 1920x1080 screen: the
  # window starts at 1280x720 and is resized to 1920x1080.
  find_program(XDOTOOL xdotool REQUIRED)
  find_program(IMPORT import REQUIRED)
  add_test(NAME tarsus-demo:user
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" /usr/bin/python3
                   ${CMAKE_CURRENT_SOURCE_DIR}/demo_user_test.py --demo $<TARGET_FILE:tarsus-demo>
                   --png-check $<TARGET_FILE:tarsus-png-check>
                   --out ${CMAKE_CURRENT_BINARY_DIR}/demo-user --assets ${PROJECT_SOURCE_DIR}/assets)
  set_tests_properties(tarsus-demo:user PROPERTIES TIMEOUT 600 RESOURCE_LOCK xvfb)
  # --terrain MESH alone: a default crowd on the mesh, the scene's obstacles only with
  # --keep-obstacles.
  add_test(NAME tarsus-demo:terrain
           COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${XVFB_RUN} -DDEMO=$<TARGET_FILE:tarsus-demo>
                   -DTERRAIN=${PROJECT_SOURCE_DIR}/assets/terrains/stairs-8m.obj
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/demo-terrain
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/demo_terrain_check.cmake)
  set_tests_properties(tarsus-demo:terrain PROPERTIES TIMEOUT 300 RESOURCE_LOCK xvfb)
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=address")
    # Mesa's unloaded driver leaks unattributable bytes: see tests/engine/render/CMakeLists.txt.
    set_tests_properties(tarsus-demo:smoke-run tarsus-demo:user tarsus-demo:terrain PROPERTIES
                         ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  # Bad files and arguments: exit 2 and one line on stderr naming the problem.
  foreach(case "bad-scene|--scene|no-such-scene.json|no-such-scene.json"
               "bad-spawn|--spawn|spider:lots|spider:lots.*COUNT"
               "unknown-creature|--spawn|unicorn:2|unicorn"
               "missing-terrain|--terrain|no-such-mesh.ply|^tarsus-demo: --terrain no-such-mesh.ply: "
               "keep-obstacles-alone|--keep-obstacles|--reset-layout|--keep-obstacles applies to a --terrain")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 3 regex)
    list(SUBLIST parts 1 2 args)
    string(REPLACE ";" "|" args "${args}")
    add_test(NAME tarsus-demo:${name}-exits-2
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:tarsus-demo> "-DARGS=${args}"
                     -DEXPECTED=2 -DREGEX=${regex} -P ${PROJECT_SOURCE_DIR}/tests/cmake/expect_exit.cmake)
  endforeach()
endif()

if(TARGET tarsus-bench)
  set(bj "${CMAKE_CURRENT_BINARY_DIR}/bench-smoke.json")
  add_test(NAME tarsus-bench:quick
           COMMAND $<TARGET_FILE:tarsus-bench> --quick --creatures 10,100 --threads 1,2
                   --json ${bj} --csv ${CMAKE_CURRENT_BINARY_DIR}/bench-smoke.csv)
  set_tests_properties(tarsus-bench:quick PROPERTIES TIMEOUT 600 FIXTURES_SETUP bench_json)
  add_test(NAME tarsus-bench:json-schema
           COMMAND ${CMAKE_COMMAND} -DFILE=${bj} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_json.cmake)
  set_tests_properties(tarsus-bench:json-schema PROPERTIES FIXTURES_REQUIRED bench_json)
  add_test(NAME tarsus-bench:bad-flag-exits-2
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:tarsus-bench> "-DARGS=--lod|maybe"
                   -DEXPECTED=2 -DREGEX=maybe -P ${PROJECT_SOURCE_DIR}/tests/cmake/expect_exit.cmake)
endif()

if(TARGET tarsus-sim)
  # The report and foot trace, written and read back.
  tarsus_test(tarsus-sim-report-tests
    SOURCES sim_report_test.cpp
    LIBS tarsus_sim_report tarsus::scene)
  target_include_directories(tarsus-sim-report-tests PRIVATE "${PROJECT_SOURCE_DIR}/tests/scene")
  # Smoke tests of tarsus-sim (plain add_test: they run the program).
  foreach(mode report bad threads terrain)
    add_test(NAME tarsus-sim:${mode}
      COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:tarsus-sim> -DMODE=${mode}
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sim-${mode}
              -DBAD=${CMAKE_CURRENT_SOURCE_DIR}/data/bad_creature.json
              -DTERRAIN=${PROJECT_SOURCE_DIR}/assets/terrains/stairs-8m.obj
              -P ${CMAKE_CURRENT_SOURCE_DIR}/sim_check.cmake)
    set_tests_properties(tarsus-sim:${mode} PROPERTIES TIMEOUT 300)
  endforeach()
endif()

# Every program's --version: the project's version, from project(VERSION).
foreach(program tarsus-demo tarsus-sim tarsus-terrain tarsus-bench tarsus-ik-bench
                tarsus-world-bench)
  if(TARGET ${program})
    add_test(NAME ${program}:version
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}> -DNAME=${program}
                     -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_version.cmake)
  endif()
endforeach()
