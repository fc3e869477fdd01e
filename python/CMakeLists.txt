# The Python module `tarsus` (pybind11 over the C API, capi/): python/tarsus/ is the
# package, python/src/ the extension `tarsus._tarsus`. Both land in the build tree's
# tarsus/ folder, so that `cd build/release && /usr/bin/python3 -c "import tarsus"`
# works after a build (tests/python sets PYTHONPATH to the build folder).
#
# Built for Debian's /usr/bin/python3, which has python3-numpy, python3-pytest and
# pybind11 (a pyenv python on PATH has none of them). Not built with sanitizers: an
# instrumented extension cannot be imported into an uninstrumented python.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "tarsus: Python module skipped in a sanitizer build")
  return()
endif()

set(TARSUS_PYTHON /usr/bin/python3 CACHE FILEPATH "The python the module is built for")
set(Python_EXECUTABLE "${TARSUS_PYTHON}")
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(TARSUS_PYTHON_PACKAGE_DIR "${PROJECT_BINARY_DIR}/tarsus" CACHE INTERNAL "")
# NO_EXTRAS: no link-time optimisation (minutes of serial LTO for no measured gain here).
pybind11_add_module(tarsus_python MODULE NO_EXTRAS src/module.cpp src/descs.cpp src/crowd.cpp)
target_link_libraries(tarsus_python PRIVATE tarsus_c_objects)
set_target_properties(tarsus_python PROPERTIES
  OUTPUT_NAME _tarsus
  LIBRARY_OUTPUT_DIRECTORY "${TARSUS_PYTHON_PACKAGE_DIR}")
tarsus_warnings(tarsus_python)

# The pure-Python part of the package, beside the extension (configure_file: an edit
# re-runs the configure step at the next build).
configure_file(tarsus/__init__.py "${TARSUS_PYTHON_PACKAGE_DIR}/__init__.py" COPYONLY)
