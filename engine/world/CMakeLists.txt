# tarsus::world_query — the GroundQuery interface and the analytic ground used by
# locomotion's unit tests. Depends on core only: locomotion links this, not Embree.
tarsus_library(world_query SOURCES src/analytic_ground.cpp)
target_link_libraries(tarsus_world_query PUBLIC tarsus::core)
