#include "tarsus/locomotion/crowd.h"

#include <catch2/catch.hpp>

#include <tbb/global_control.h>

#include <cmath>

#include "tarsus/core/rng.h"
#include "tarsus/world/analytic_ground.h"
#include "test_creatures.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {

struct WalkResult {
    Metrics metrics;
    float goal_distance_m = 0.0f;
    uint64_t min_leg_steps = 0;
};

// Walks one creature toward a goal and records how many steps each leg took.
WalkResult walkTo(const world::GroundQuery& ground, const CreatureDesc& creature,
                  const GaitDesc& gait, const vec3& start, const vec3& goal, float seconds,
                  uint64_t seed = 1) {
    CrowdSettings s;
    s.seed = seed;
    Crowd crowd(ground, s);
    auto id = crowd.spawn(creature, gait, SpawnDesc{start, 0.0f, vec3(0, 1, 0)});
    REQUIRE(id.ok());
    crowd.setGoal(*id, goal);
    std::vector<uint64_t> steps(creature.legs.size(), 0);
    std::vector<bool> was_swing(creature.legs.size(), false);
    const float dt = 1.0f / 60.0f;
    for (int f = 0; f < int(seconds / dt); ++f) {
        crowd.step(dt);
        const PoseView p = crowd.pose(*id);
        for (size_t i = 0; i < p.leg_count; ++i) {
            const bool swing = !p.leg(i).in_stance;
            if (was_swing[i] && !swing) ++steps[i];
            was_swing[i] = swing;
        }
    }
    WalkResult r;
    r.metrics = crowd.metrics();
    const vec3 d = crowd.position(*id) - goal;
    r.goal_distance_m = std::sqrt(d.x * d.x + d.z * d.z);
    r.min_leg_steps = *std::min_element(steps.begin(), steps.end());
    return r;
}

}  // namespace

TEST_CASE("Crowd walk on flat ground", "[locomotion][crowd]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    SECTION("spider walks 3 m") {
        const WalkResult r = walkTo(ground, test::spider(), test::gait(GaitPattern::kTripod),
                                    vec3(0), vec3(0, 0, 3), 15.0f);
        INFO("slide " << r.metrics.stance_slide_mm_max << " pen " << r.metrics.penetration_mm_max
                      << " ikp99 " << r.metrics.ik_error_mm_p99 << " ikmax "
                      << r.metrics.ik_error_mm_max << " over " << r.metrics.overextension_count
                      << " fail " << r.metrics.footstep_failures << " steps "
                      << r.metrics.steps_taken << " dist " << r.goal_distance_m);
        CHECK(r.goal_distance_m < 0.2f);
        CHECK(r.metrics.stance_slide_mm_max <= 0.1);
        CHECK(r.metrics.penetration_mm_max <= 5.0);
        CHECK(r.metrics.ik_error_mm_p99 <= 1.0);
        CHECK(r.metrics.nan_count == 0);
        CHECK(r.min_leg_steps > 5);
    }
}
