# The Python module's tests (pytest, one ctest test per file) and the literal promise
# that `/usr/bin/python3 -c "import tarsus"` works from the build folder. Not in
# sanitizer builds, where the module is not built (python/CMakeLists.txt).
if(NOT TARGET tarsus_python)
  return()
endif()
set(env "PYTHONPATH=${PROJECT_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1"
        "TARSUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "TARSUS_EXPECTED_VERSION=${PROJECT_VERSION}"
        "MPLBACKEND=Agg")
file(GLOB tests RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS test_*.py)
foreach(t IN LISTS tests)
  get_filename_component(name "${t}" NAME_WE)
  add_test(NAME tarsus-python:${name}
           COMMAND ${TARSUS_PYTHON} -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/${t}"
           WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties(tarsus-python:${name} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 600)
endforeach()
add_test(NAME tarsus-python:import-from-build-tree
         COMMAND ${TARSUS_PYTHON} -c "import tarsus; print(tarsus.__version__)"
         WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
set_tests_properties(tarsus-python:import-from-build-tree PROPERTIES
                     PASS_REGULAR_EXPRESSION "^${PROJECT_VERSION}\n$")
