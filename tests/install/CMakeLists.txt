# The installed package as a user gets it: `cmake --install` into a scratch prefix in
# the build tree, then examples/ (and a check that every installed header compiles
# against the install alone) configured and built out of tree with find_package(tarsus)
# and pkg-config, then both example programs run. Needs every installed target built
# (`make test` builds them all).
set(prefix "${PROJECT_BINARY_DIR}/install-test/prefix")
set(build "${PROJECT_BINARY_DIR}/install-test/build")
set(check "${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake")

add_test(NAME tarsus-install:install
         COMMAND ${CMAKE_COMMAND} -DMODE=install "-DBUILD_DIR=${PROJECT_BINARY_DIR}"
                 "-DPREFIX=${prefix}" "-DVERSION=${PROJECT_VERSION}" -P ${check})
add_test(NAME tarsus-install:build-examples
         COMMAND ${CMAKE_COMMAND} -DMODE=build "-DPREFIX=${prefix}" "-DBUILD=${build}"
                 "-DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/project"
                 "-DEXAMPLES=${PROJECT_SOURCE_DIR}/examples"
                 "-DC_COMPILER=${CMAKE_C_COMPILER}" "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
                 "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}" "-DC_FLAGS=${CMAKE_C_FLAGS}"
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${check})
# Run from a folder with no assets in it: each program must find the installed ones.
add_test(NAME tarsus-install:example-host COMMAND ${build}/examples/tarsus-example-host
         WORKING_DIRECTORY ${build})
add_test(NAME tarsus-install:example-c COMMAND ${build}/examples/tarsus-example-c
         WORKING_DIRECTORY ${build})
set_tests_properties(tarsus-install:install PROPERTIES FIXTURES_SETUP tarsus_installed
                                                      RESOURCE_LOCK tarsus_install_prefix)
set_tests_properties(tarsus-install:build-examples PROPERTIES TIMEOUT 600
                     FIXTURES_REQUIRED tarsus_installed FIXTURES_SETUP tarsus_examples
                     RESOURCE_LOCK tarsus_install_prefix)
set_tests_properties(tarsus-install:example-host tarsus-install:example-c PROPERTIES
                     FIXTURES_REQUIRED "tarsus_installed;tarsus_examples"
                     ENVIRONMENT "TARSUS_ASSETS=")

# The README's "Using the library" is examples/host.cpp, word for word.
add_test(NAME tarsus-install:readme-is-the-example
         COMMAND ${CMAKE_COMMAND} -DMODE=readme "-DREADME=${PROJECT_SOURCE_DIR}/README.md"
                 "-DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/host.cpp" -P ${check})
