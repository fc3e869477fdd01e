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
  src/model.cpp
  src/tables.cpp
  src/body.cpp
  src/footstep.cpp
  src/stage_controller.cpp
  src/stage_gait.cpp
  src/stage_support.cpp
  src/stage_hazards.cpp
  src/stage_planner.cpp
  src/stage_swing.cpp
  src/stage_pelvis.cpp
  src/stage_legs.cpp
  src/stage_recovery.cpp
  src/stage_ground.cpp
  src/stage_metrics.cpp
  src/debug_draw.cpp
  src/crowd.cpp
  src/separation.cpp
  src/plausibility.cpp
  src/plausibility_tracker.cpp
)
target_link_libraries(tarsus_locomotion PUBLIC tarsus::core tarsus::world_query tarsus::ik TBB::tbb)
