# tarsus::world_query — the GroundQuery interface and the analytic ground used by
# locomotion's unit tests. Depends on core only: locomotion links this, not Embree.
tarsus_library(world_query SOURCES src/analytic_ground.cpp)
target_link_libraries(tarsus_world_query PUBLIC tarsus::core)

# tarsus::world — meshes (OpenMesh IO), procedural terrains and the Embree-backed World.
find_package(OpenMesh REQUIRED)  # no version: Debian's OpenMesh ships no version file
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
tarsus_library(world SOURCES
  src/ceiling_grid.cpp
  src/mesh_check.cpp
  src/mesh_io.cpp
  src/mesh_off_obj_stl.cpp
  src/mesh_ply.cpp
  src/terrain.cpp
  src/triangle_mesh.cpp
  src/world.cpp
)
target_link_libraries(tarsus_world
  PUBLIC tarsus::world_query
  PRIVATE OpenMeshCore embree TBB::tbb)
# GCC 12 with -fsanitize=address reports a false -Wmaybe-uninitialized inside OpenMesh's
# PropertyT<VectorT>::push_back (instantiated by the readers); only this file includes them
# (the format checks in mesh_ply.cpp and mesh_off_obj_stl.cpp include no OpenMesh).
set_source_files_properties(src/mesh_io.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
