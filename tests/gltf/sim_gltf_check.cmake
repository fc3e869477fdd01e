# Smoke tests of tarsus-sim's glTF flags, run by ctest as
#   cmake -DSIM=... -DNODE=... -DVALIDATE=... -DVALIDATOR=... -DMODE=... -DOUT=... [-DRIG=... -DMAP=...]
#   MODE=export  a short run with --gltf --gltf-terrain --gltf-tolerance-mm writes a file
#                the Khronos validator passes
#   MODE=rig     the test rig walked with --rig --rig-map, and again auto-mapped: both
#                files pass the validator, and the auto-map prints what it matched
function(check_valid file)
  execute_process(COMMAND ${NODE} ${VALIDATE} ${VALIDATOR} ${file}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "gltf-validator on ${file}: exit ${rc}: ${out} ${err}")
  endif()
  string(JSON errors GET "${out}" errors)
  if(NOT errors EQUAL 0)
    message(FATAL_ERROR "gltf-validator on ${file}: ${out}")
  endif()
endfunction()

function(run_sim)
  execute_process(COMMAND ${SIM} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tarsus-sim ${ARGN}: exit ${rc}: ${err}")
  endif()
  if(NOT out MATCHES "gltf: [^\n]*: [0-9]+ creatures, [0-9]+ frames")
    message(FATAL_ERROR "tarsus-sim printed no glTF summary: ${out}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

if(MODE STREQUAL "export")
  run_sim(--seconds 1 --count 2 --gltf ${OUT}.glb --gltf-terrain --gltf-tolerance-mm 0.5)
  check_valid(${OUT}.glb)
elseif(MODE STREQUAL "rig")
  run_sim(--seconds 1 --count 2 --rig ${RIG} --rig-map ${MAP} --gltf ${OUT}-map.glb)
  check_valid(${OUT}-map.glb)
  run_sim(--seconds 1 --rig ${RIG} --creature spider --count 1 --gltf ${OUT}-auto.gltf)
  if(NOT out MATCHES "auto-map: body 'Pelvis'")
    message(FATAL_ERROR "the auto-map report is missing: ${out}")
  endif()
  check_valid(${OUT}-auto.gltf)
else()
  message(FATAL_ERROR "unknown MODE ${MODE}")
endif()
