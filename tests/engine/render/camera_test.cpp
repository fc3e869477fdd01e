#include "tarsus/render/camera.h"

#include <catch2/catch.hpp>

#include "tarsus/core/rng.h"

using namespace tarsus;
using namespace tarsus::render;

namespace {
OrbitCamera randomCamera(Rng& rng) {
    OrbitCamera c;
    c.target_ws = vec3(rng.uniform(-50, 50), rng.uniform(-5, 5), rng.uniform(-50, 50));
    c.yaw_rad = rng.uniform(-3, 3);
    c.pitch_rad = rng.uniform(-1.4f, 1.4f);
    c.distance_m = rng.uniform(1, 100);
    return c;
}
}  // namespace

TEST_CASE("pickRay and projectToScreen invert each other", "[render][camera]") {
    SECTION("the centre pixel looks at the target") {
        for (uint64_t seed = 1; seed <= 200; ++seed) {
            Rng rng(seed);
            const OrbitCamera c = randomCamera(rng);
            const PickRay r = pickRay(c, 640, 360, 1280, 720);
            const vec3 to_target = glm::normalize(c.target_ws - r.origin_ws);
            REQUIRE(glm::dot(r.direction_ws, to_target) > 0.9999f);
            REQUIRE(glm::length(c.eye() - c.target_ws) == Approx(c.distance_m).epsilon(1e-4));
        }
    }
    SECTION("a point along a pick ray projects back to its pixel") {
        for (uint64_t seed = 1; seed <= 500; ++seed) {
            Rng rng(seed);
            const OrbitCamera c = randomCamera(rng);
            const float w = rng.uniform(100, 2000), h = rng.uniform(100, 2000);
            const vec2 px(rng.uniform(0, w), rng.uniform(0, h));
            const PickRay r = pickRay(c, px.x, px.y, w, h);
            REQUIRE(std::abs(glm::length(r.direction_ws) - 1.0f) < 1e-4f);
            const vec3 p = r.origin_ws + r.direction_ws * rng.uniform(0.5f, 50.0f);
            vec2 back;
            REQUIRE(projectToScreen(c, p, w, h, &back));
            REQUIRE(glm::length(back - px) < 0.05f * std::max(w, h) / 100.0f + 0.05f);
        }
    }
    SECTION("points behind the eye do not project") {
        for (uint64_t seed = 1; seed <= 100; ++seed) {
            Rng rng(seed);
            const OrbitCamera c = randomCamera(rng);
            const vec3 behind = c.eye() + (c.eye() - c.target_ws);
            vec2 px;
            REQUIRE_FALSE(projectToScreen(c, behind, 800, 600, &px));
        }
    }
}

TEST_CASE("OrbitCamera controls stay in range", "[render][camera]") {
    for (uint64_t seed = 1; seed <= 100; ++seed) {
        Rng rng(seed);
        OrbitCamera c = randomCamera(rng);
        for (int i = 0; i < 50; ++i) {
            c.orbit(rng.uniform(-2, 2), rng.uniform(-2, 2));
            c.zoom(rng.uniform(0.1f, 10.0f));
            c.pan(rng.uniform(-500, 500), rng.uniform(-500, 500), 720);
            REQUIRE(c.pitch_rad >= -1.5f);
            REQUIRE(c.pitch_rad <= 1.5f);
            REQUIRE(c.distance_m >= 0.05f);
            REQUIRE(c.distance_m <= 5000.0f);
            REQUIRE(isFinite(c.eye()));
        }
        c.zoom(0.0f);
        c.zoom(NAN);
        c.follow(vec3(NAN), 0.1f);
        REQUIRE(isFinite(c.eye()));
    }
    SECTION("follow converges on the point") {
        OrbitCamera c;
        for (int i = 0; i < 200; ++i) c.follow(vec3(10, 2, -3), 1.0f / 60.0f);
        REQUIRE(glm::length(c.target_ws - vec3(10, 2, -3)) < 1e-3f);
    }
}
