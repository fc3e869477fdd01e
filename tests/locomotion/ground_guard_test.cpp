// The body never walks off the world (in the soak, crowd separation and goals beyond
// the terrain's edge pushed creatures over it). Shipped creatures on a plateau whose
// edge is a 50 m cliff: walking to a goal beyond the edge, or crowding at a goal on it,
// nobody's body centre passes the edge (by more than a frame's step), and nobody falls.
// A gap narrower than the body stays crossable.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "shipped.h"
#include "tarsus/core/rng.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/scene/assets.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/scene.h"
#include "tarsus/world/analytic_ground.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {

constexpr float kDt = 1.0f / 60.0f;

using test::loadShipped;
using test::Shipped;

// Ground level at 0 for x < 0, a cliff down to -50 m at x = 0 (along +x).
world::AnalyticGround cliff() {
    return world::AnalyticGround({vec2(-200, 0), vec2(0, 0), vec2(0, -50), vec2(200, -50)},
                                 vec3(0, 1, 0), vec3(1, 0, 0));
}

const char* const kNames[] = {"spider", "ant", "beetle", "crab", "harvestman", "robot5", "mite"};

}  // namespace

TEST_CASE("a creature stops at a cliff's edge instead of walking off it",
          "[locomotion][crowd][ground_guard]") {
    const world::AnalyticGround ground = cliff();
    for (uint64_t seed = 1; seed <= 14; ++seed) {
        Rng rng(seed);
        const Shipped s = loadShipped(kNames[seed % 7]);
        const float d = scene::footprintDiameter(s.creature);
        INFO("seed " << seed << ", " << s.creature.name << ", footprint " << d << " m");
        Crowd crowd(ground, CrowdSettings{});
        const vec3 start(-rng.uniform(1.0f, 3.0f) * d, 0.0f, rng.uniform(-2.0f, 2.0f));
        auto id = crowd.spawn(s.creature, s.gait, {start, kPi / 2});  // facing +x
        REQUIRE(id.ok());
        // The goal is out over the void, at an angle.
        crowd.setGoal(
            *id, vec3(rng.uniform(3.0f, 6.0f) * d, 0.0f, start.z + rng.uniform(-2.0f, 2.0f) * d));
        float max_x = -1e9f;
        for (int f = 0; f < 60 * 12; ++f) {
            crowd.step(kDt);
            const vec3 p = crowd.position(*id);
            REQUIRE(std::isfinite(p.x));
            max_x = std::max(max_x, p.x);
            REQUIRE(p.y > -0.5f * d);  // never falls
        }
        CAPTURE(max_x);
        // It walked up to the edge (its centre within a footprint of it) and its centre
        // stopped there (one frame's step over it at most).
        CHECK(max_x > -1.0f * d);
        CHECK(max_x < 0.05f * d);
        CHECK(crowd.metrics().nan_count == 0);
    }
}

TEST_CASE("a crowd at a goal on a cliff's edge pushes nobody over it",
          "[locomotion][crowd][ground_guard]") {
    const world::AnalyticGround ground = cliff();
    for (uint64_t seed = 1; seed <= 4; ++seed) {
        Rng rng(100 + seed);
        const Shipped s = loadShipped(seed % 2 ? "spider" : "harvestman");
        const float d = scene::footprintDiameter(s.creature);
        INFO("seed " << seed << ", " << s.creature.name);
        Crowd crowd(ground, CrowdSettings{});
        std::vector<CreatureId> ids;
        const vec3 goal(-0.2f * d, 0.0f, 0.0f);
        for (int i = 0; i < 16; ++i) {
            const vec3 at(-(2.0f + float(i / 4)) * 1.2f * d, 0.0f,
                          (float(i % 4) - 1.5f) * 1.2f * d);
            auto id = crowd.spawn(s.creature, s.gait, {at, kPi / 2});
            REQUIRE(id.ok());
            // Everybody to nearly the same spot at the edge: separation pushes them apart.
            crowd.setGoal(*id, goal + vec3(0.0f, 0.0f, rng.uniform(-0.1f, 0.1f) * d));
            ids.push_back(*id);
        }
        for (int f = 0; f < 60 * 15; ++f) crowd.step(kDt);
        for (const CreatureId id : ids) {
            const vec3 p = crowd.position(id);
            CAPTURE(p.x, p.y, p.z);
            CHECK(p.x < 0.05f * d);
            CHECK(p.y > -0.5f * d);
        }
    }
}

TEST_CASE("a gap narrower than the body stays crossable", "[locomotion][crowd][ground_guard]") {
    for (uint64_t seed = 1; seed <= 4; ++seed) {
        Rng rng(200 + seed);
        const Shipped s = loadShipped(seed % 2 ? "spider" : "beetle");
        const float d = scene::footprintDiameter(s.creature);
        const float w = rng.uniform(0.05f, 0.15f) * d;  // the gap's width
        INFO("seed " << seed << ", " << s.creature.name << ", gap " << w << " m");
        const world::AnalyticGround ground(
            {vec2(-200, 0), vec2(0, 0), vec2(0, -5), vec2(w, -5), vec2(w, 0), vec2(200, 0)},
            vec3(0, 1, 0), vec3(1, 0, 0));
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(s.creature, s.gait, {vec3(-1.5f * d, 0, 0), kPi / 2});
        REQUIRE(id.ok());
        const vec3 goal(w + 2.0f * d, 0.0f, 0.0f);
        crowd.setGoal(*id, goal);
        for (int f = 0; f < 60 * 20; ++f) crowd.step(kDt);
        const vec3 p = crowd.position(*id);
        CAPTURE(p.x, p.y, p.z);
        CHECK(glm::length(vec2(p.x - goal.x, p.z - goal.z)) < 0.5f * d);
    }
}
