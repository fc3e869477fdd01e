tarsus_library(core SOURCES
  src/atomic_file.cpp
  src/log.cpp
  src/math.cpp
  src/memory.cpp
)
target_link_libraries(tarsus_core PUBLIC glm::glm)
# GLM's experimental extensions (gtx) are used for quaternion helpers.
target_compile_definitions(tarsus_core PUBLIC GLM_ENABLE_EXPERIMENTAL GLM_FORCE_XYZW_ONLY)

# tarsus/version.h: the project's version for C and C++, generated into the build tree
# and installed beside the other public headers.
configure_file(version.h.in "${PROJECT_BINARY_DIR}/include/tarsus/version.h" @ONLY)
target_include_directories(tarsus_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
install(FILES "${PROJECT_BINARY_DIR}/include/tarsus/version.h"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/tarsus" COMPONENT development)
