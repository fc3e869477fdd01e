# tarsus::locomotion — the frame of Abdul Karim et al. 2013 for any creature:
# controller, gait manager, footstep planner, pelvis, FABRIK legs, LOD, crowd, metrics.
# Sees the world only through tarsus::world_query's GroundQuery interface.
find_package(TBB REQUIRED)

tarsus_library(locomotion SOURCES
  src/morphology.cpp
  src/gait_desc.cpp
  src/gait.cpp
  src/controller.cpp
  src/planner.cpp
  src/pelvis.cpp
  src/leg_ik.cpp
  src/lod.cpp
  src/metrics.cpp
  src/creature.cpp
  src/crowd.cpp
  src/plausibility.cpp
  src/plausibility_tracker.cpp
)
target_link_libraries(tarsus_locomotion PUBLIC tarsus::core tarsus::world_query tarsus::ik TBB::tbb)
