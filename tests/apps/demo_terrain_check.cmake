# tarsus-demo --terrain MESH: run as `cmake -DXVFB_RUN=... -DDEMO=... -DTERRAIN=MESH
# -DOUT=PREFIX -P demo_terrain_check.cmake`. Alone, a default crowd stands on the mesh and
# none of the scene's obstacles (placed for its own terrain) is kept; with
# --keep-obstacles they are. Read from the demo's --dump-ui file.

function(run_demo tag)
  set(dump ${OUT}-${tag}.json)
  file(REMOVE ${dump})
  execute_process(COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x720x24" ${DEMO} --terrain ${TERRAIN}
                          --frames 10 --width 640 --height 360 --dump-ui ${dump} ${ARGN}
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tarsus-demo --terrain ${TERRAIN} ${ARGN} exited with ${rc}: ${err}")
  endif()
  file(READ ${dump} json)
  string(JSON creatures GET "${json}" creature_count)
  string(JSON obstacles GET "${json}" obstacle_count)
  set(creatures ${creatures} PARENT_SCOPE)
  set(obstacles ${obstacles} PARENT_SCOPE)
endfunction()

run_demo(alone)
if(creatures LESS 3 OR NOT obstacles EQUAL 0)
  message(FATAL_ERROR "--terrain alone: ${creatures} creatures and ${obstacles} obstacles; "
                      "expected a crowd and none of the scene's obstacles")
endif()
message(STATUS "--terrain alone: ${creatures} creatures, no obstacles")
run_demo(keep --keep-obstacles --spawn ant:2)
if(NOT creatures EQUAL 2 OR obstacles LESS 1)
  message(FATAL_ERROR "--keep-obstacles --spawn ant:2: ${creatures} creatures and ${obstacles} "
                      "obstacles; expected the 2 ants and the scene's obstacles")
endif()
message(STATUS "--keep-obstacles --spawn ant:2: ${creatures} creatures, ${obstacles} obstacles")
