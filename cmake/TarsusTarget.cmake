# Helpers shared by every tarsus target.
#
# tarsus_warnings(target): the project's warning flags, PRIVATE so that they are
# never forced on code that links a tarsus library.
function(tarsus_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(TARSUS_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

# tarsus_library(name [NO_INSTALL] SOURCES ...): a static library tarsus_<name> with alias
# tarsus::<name>, public headers in include/ beside its CMakeLists.txt.
# Unless NO_INSTALL, `cmake --install` puts the library in CMAKE_INSTALL_LIBDIR, exports
# it as tarsus::<name> in the tarsusTargets set (cmake/TarsusPackage.cmake writes the
# package files) and installs that include/ folder, and only it: what sits in src/
# stays internal.
function(tarsus_library name)
  cmake_parse_arguments(ARG "NO_INSTALL" "" "SOURCES" ${ARGN})
  add_library(tarsus_${name} STATIC ${ARG_SOURCES})
  add_library(tarsus::${name} ALIAS tarsus_${name})
  target_include_directories(tarsus_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(tarsus_${name} PUBLIC cxx_std_20)
  set_target_properties(tarsus_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
                                                  EXPORT_NAME ${name})
  tarsus_warnings(tarsus_${name})
  if(NOT ARG_NO_INSTALL)
    tarsus_install(tarsus_${name})
    install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/include/"
            DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" COMPONENT development)
  endif()
endfunction()

# tarsus_install(target): installs a library target into the GNUInstallDirs folders and
# adds it to the tarsusTargets export set.
function(tarsus_install target)
  install(TARGETS ${target} EXPORT tarsusTargets
    ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development
    LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT runtime
            NAMELINK_COMPONENT development
    RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT runtime)
endfunction()

# tarsus_app(name SOURCES ...): an executable with the project's warnings.
function(tarsus_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  tarsus_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
endfunction()

# tarsus_test(name SOURCES ... LIBS ... [TEST_SPEC spec]): a Catch2 v2 test executable
# registered with ctest through catch_discover_tests (discovery runs the binary, so it
# must not need a display; TEST_SPEC "~[gl]" leaves window tests to an xvfb-run test).
function(tarsus_test name)
  cmake_parse_arguments(ARG "" "TEST_SPEC" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} Catch2::Catch2WithMain)
  target_compile_definitions(${name} PRIVATE
    TARSUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CATCH_CONFIG_ENABLE_BENCHMARKING)
  tarsus_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
  if(ARG_TEST_SPEC)
    catch_discover_tests(${name} TEST_SPEC "${ARG_TEST_SPEC}" TEST_PREFIX "${name}:"
                         PROPERTIES TIMEOUT 600)
  else()
    catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 600)
  endif()
endfunction()
