#include "tarsus/world/analytic_ground.h"

#include <catch2/catch.hpp>

#include <cmath>

#include "tarsus/core/rng.h"

using namespace tarsus;
using namespace tarsus::world;

TEST_CASE("AnalyticGround::raycast near the profile's end knots", "[world][analytic][property]") {
    SECTION("slanted rays landing just before a step hit the flat extension") {
        // Regression: in float, u on the 1e7 m extension rounded above 1 within about a
        // meter of the knot and such rays fell through the ground.
        for (uint64_t seed = 1; seed <= 500; ++seed) {
            Rng rng(seed);
            const float at = rng.uniform(-5.0f, 5.0f);
            const AnalyticGround g = AnalyticGround::step(at, 0.2f);
            const vec3 land(at - rng.uniform(0.001f, 1.5f), 0.0f, rng.uniform(-3.0f, 3.0f));
            vec3 d = rng.unitVector();
            d.y = -std::abs(d.y) - 0.05f;
            d = glm::normalize(d);
            const float t = rng.uniform(0.1f, 3.0f);
            Ray r;
            r.origin_ws = land - d * t;
            r.t_max_m = 10.0f;
            r.direction_ws = d;
            if (r.origin_ws.x >= at) continue;  // starts over the step: may hit its wall
            const RayHit h = g.raycast(r);
            INFO("seed " << seed);
            REQUIRE(h.hit);
            CHECK(h.point_ws.y == Approx(0.0f).margin(1e-4));
            CHECK(h.distance_m == Approx(t).margin(1e-4));
        }
    }
    SECTION("the recorded failing ray on stairs") {
        const AnalyticGround g = AnalyticGround::stairs(-2.0f, 0.5f, 0.2f, 8);
        Ray r;
        r.origin_ws = vec3(-3.23973f, 0.384186f, 3.49599f);
        r.direction_ws = glm::normalize(vec3(0.349499f, -0.22253f, -0.910127f));
        r.t_max_m = 6.0f;
        const RayHit h = g.raycast(r);
        REQUIRE(h.hit);
        CHECK(h.point_ws.y == Approx(0.0f).margin(1e-4));
    }
}
