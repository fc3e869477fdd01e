tarsus_test(tarsus-locomotion-tests
  SOURCES
    morphology_test.cpp
    gait_test.cpp
    controller_test.cpp
    planner_test.cpp
    pelvis_test.cpp
    lod_test.cpp
    metrics_test.cpp
    crowd_test.cpp
    crowd_live_test.cpp
    shipped_creatures_test.cpp
    obstacle_avoidance_test.cpp
    ground_guard_test.cpp
    moving_hazard_test.cpp
    stages_test.cpp
    plausibility_test.cpp
    pelvis_accel_test.cpp
    separation_test.cpp
  LIBS tarsus::locomotion tarsus::world_query tarsus::world tarsus::scene)
# The stage tests reach the frame's internal tables (locomotion/src).
target_include_directories(tarsus-locomotion-tests PRIVATE "${PROJECT_SOURCE_DIR}/locomotion/src")
