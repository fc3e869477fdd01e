# The steps of the install tests (tests/install/CMakeLists.txt), by MODE:
#   install  fresh PREFIX from `cmake --install BUILD_DIR`; checks what landed there
#   build    configures SOURCE (the examples and a header check) against PREFIX in
#            BUILD with the same compilers and flags as the tree, and builds it
#   readme   the README's code block after "<!-- examples/host.cpp -->" is EXAMPLE
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "${cmd}: exit ${rc}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

if(MODE STREQUAL "install")
  file(REMOVE_RECURSE "${PREFIX}")
  run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}")
  file(GLOB_RECURSE installed RELATIVE "${PREFIX}" "${PREFIX}/*")
  foreach(f IN LISTS installed)
    if(f MATCHES "(^|/)src/|\\.cpp$")
      message(FATAL_ERROR "an internal file was installed: ${f}")
    endif()
  endforeach()
  foreach(f include/tarsus/c/tarsus.h include/tarsus/version.h include/tarsus/locomotion/crowd.h
            lib/cmake/tarsus/tarsusConfig.cmake lib/cmake/tarsus/tarsusConfigVersion.cmake
            lib/pkgconfig/tarsus.pc lib/pkgconfig/tarsus-c.pc
            share/tarsus/assets/creatures/spider.json share/tarsus/assets/terrains/playground-32m.ply)
    if(NOT EXISTS "${PREFIX}/${f}")
      message(FATAL_ERROR "missing from the install: ${f}")
    endif()
  endforeach()
  # pkg-config finds both modules, at the project's version, with their dependencies.
  find_program(PKG_CONFIG pkg-config REQUIRED)
  set(ENV{PKG_CONFIG_PATH} "${PREFIX}/lib/pkgconfig")
  foreach(module tarsus tarsus-c)
    run(${PKG_CONFIG} --print-errors --modversion ${module})
    string(STRIP "${run_output}" v)
    if(NOT v STREQUAL VERSION)
      message(FATAL_ERROR "pkg-config ${module}: version ${v}, expected ${VERSION}")
    endif()
    run(${PKG_CONFIG} --print-errors --cflags --libs ${module})
    message(STATUS "pkg-config ${module}: ${run_output}")
  endforeach()
elseif(MODE STREQUAL "build")
  file(REMOVE_RECURSE "${BUILD}")
  run(${CMAKE_COMMAND} -S "${SOURCE}" -B "${BUILD}" "-DCMAKE_PREFIX_PATH=${PREFIX}"
      "-DTARSUS_EXAMPLES_DIR=${EXAMPLES}" "-DTARSUS_PREFIX=${PREFIX}"
      "-DCMAKE_C_COMPILER=${C_COMPILER}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
      "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" "-DCMAKE_C_FLAGS=${C_FLAGS}"
      "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
  run(${CMAKE_COMMAND} --build "${BUILD}" -j 2)
elseif(MODE STREQUAL "readme")
  file(READ "${README}" readme)
  file(READ "${EXAMPLE}" example)
  string(FIND "${readme}" "<!-- examples/host.cpp -->\n```cpp\n" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "README.md: no \"<!-- examples/host.cpp -->\" followed by a ```cpp block")
  endif()
  string(SUBSTRING "${readme}" ${at} -1 rest)
  string(REGEX REPLACE "^<!-- examples/host.cpp -->\n```cpp\n" "" rest "${rest}")
  string(FIND "${rest}" "```" end)
  string(SUBSTRING "${rest}" 0 ${end} block)
  if(NOT block STREQUAL example)
    message(FATAL_ERROR "README.md's \"Using the library\" differs from examples/host.cpp: "
                        "copy the file into the README")
  endif()
else()
  message(FATAL_ERROR "MODE must be install, build or readme")
endif()
