tarsus_library(core SOURCES
  src/atomic_file.cpp
  src/log.cpp
  src/math.cpp
  src/memory.cpp
)
target_link_libraries(tarsus_core PUBLIC glm::glm)
# GLM's experimental extensions (gtx) are used for quaternion helpers.
target_compile_definitions(tarsus_core PUBLIC GLM_ENABLE_EXPERIMENTAL GLM_FORCE_XYZW_ONLY)
