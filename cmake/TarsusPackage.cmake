# The installed package: `cmake --install build/release --prefix DIR` puts
#   DIR/lib/libtarsus_*.a, libtarsus_c.so       the libraries (GNUInstallDirs' LIBDIR)
#   DIR/include/tarsus/...                      public headers (every library's include/)
#   DIR/lib/cmake/tarsus/                       tarsusConfig.cmake, version file, targets
#   DIR/lib/pkgconfig/tarsus.pc, tarsus-c.pc    for pkg-config
#   DIR/share/tarsus/assets/                    creatures, gaits, scenes, terrains
#   DIR/share/doc/tarsus/                       README, CHANGELOG, file formats
# so that find_package(tarsus 0.1 REQUIRED) and `pkg-config tarsus` work from any
# program (examples/ is one, built against an install by ctest). Included by the
# top-level CMakeLists.txt after every library.
include(CMakePackageConfigHelpers)

set(TARSUS_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/tarsus")

install(EXPORT tarsusTargets NAMESPACE tarsus:: FILE tarsusTargets.cmake
        DESTINATION "${TARSUS_INSTALL_CMAKEDIR}" COMPONENT development)
configure_package_config_file(
  "${CMAKE_CURRENT_LIST_DIR}/tarsusConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/package/tarsusConfig.cmake"
  INSTALL_DESTINATION "${TARSUS_INSTALL_CMAKEDIR}"
  PATH_VARS TARSUS_INSTALL_ASSETS_DIR)
# 0.x: a new minor version may change the API, so 0.1 accepts any 0.1.z only.
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/package/tarsusConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/package/tarsusConfig.cmake"
              "${PROJECT_BINARY_DIR}/package/tarsusConfigVersion.cmake"
        DESTINATION "${TARSUS_INSTALL_CMAKEDIR}" COMPONENT development)

# pkg-config files, relocatable: the prefix is the .pc file's folder, up as many levels
# as LIBDIR/pkgconfig is deep.
file(RELATIVE_PATH TARSUS_PC_TO_PREFIX "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig"
     "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/$" "" TARSUS_PC_TO_PREFIX "${TARSUS_PC_TO_PREFIX}")
foreach(pc tarsus tarsus-c)
  configure_file("${CMAKE_CURRENT_LIST_DIR}/${pc}.pc.in" "${PROJECT_BINARY_DIR}/package/${pc}.pc"
                 @ONLY)
  install(FILES "${PROJECT_BINARY_DIR}/package/${pc}.pc"
          DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig" COMPONENT development)
endforeach()

install(DIRECTORY "${PROJECT_SOURCE_DIR}/assets/" DESTINATION "${TARSUS_INSTALL_ASSETS_DIR}"
        COMPONENT runtime)
install(FILES "${PROJECT_SOURCE_DIR}/README.md" "${PROJECT_SOURCE_DIR}/CHANGELOG.md"
              "${PROJECT_SOURCE_DIR}/docs/file-formats.md"
        DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT runtime)
