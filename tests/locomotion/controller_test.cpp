#include "tarsus/locomotion/controller.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "tarsus/core/rng.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {
ControllerState makeState(const vec3& up) {
    ControllerState s;
    s.up_ws = up;
    s.ref_forward_ws = referenceForward(up);
    return s;
}
}  // namespace

TEST_CASE("updateController limits", "[locomotion][controller]") {
    ControllerLimits lim;
    lim.max_speed_mps = 1.0f;
    lim.max_accel_mps2 = 2.0f;
    lim.max_turn_rate_radps = 1.0f;
    const float dt = 1.0f / 60.0f;
    SECTION("acceleration and speed limits, any up vector") {
        Rng rng(5);
        for (int seed = 0; seed < 12; ++seed) {
            const vec3 up = rng.unitVector();
            ControllerState s = makeState(up);
            s.mode = DriveMode::kVelocity;
            s.desired_velocity_ws = rng.unitVector() * 10.0f;
            vec3 prev = s.velocity_ws;
            for (int f = 0; f < 120; ++f) {
                updateController(lim, {}, vec3(0.0f), dt, s);
                CHECK(glm::length(s.velocity_ws - prev) <= lim.max_accel_mps2 * dt * 1.001f);
                CHECK(glm::length(s.velocity_ws) <= lim.max_speed_mps * 1.001f);
                CHECK(std::abs(glm::dot(s.velocity_ws, up)) < 1e-4f);
                prev = s.velocity_ws;
            }
            CHECK(glm::length(s.velocity_ws) == Approx(lim.max_speed_mps).epsilon(0.01));
        }
    }
    SECTION("turn-rate limit") {
        ControllerState s = makeState(vec3(0, 1, 0));
        s.mode = DriveMode::kVelocity;
        s.desired_heading_rad = 3.0f;
        float prev = s.heading_rad;
        for (int f = 0; f < 300; ++f) {
            updateController(lim, {}, vec3(0.0f), dt, s);
            CHECK(std::abs(wrapAngle(s.heading_rad - prev)) <=
                  lim.max_turn_rate_radps * dt * 1.001f);
            prev = s.heading_rad;
        }
        CHECK(s.heading_rad == Approx(3.0f).margin(0.01));
    }
}

TEST_CASE("updateController goal and path", "[locomotion][controller]") {
    ControllerLimits lim;
    const float dt = 1.0f / 60.0f;
    SECTION("reaches a goal and stops") {
        ControllerState s = makeState(vec3(0, 1, 0));
        s.mode = DriveMode::kGoal;
        s.goal_ws = vec3(3, 0, 4);
        for (int f = 0; f < 60 * 30 && s.mode == DriveMode::kGoal; ++f)
            updateController(lim, {}, vec3(0.0f), dt, s);
        CHECK(s.mode == DriveMode::kStand);
        CHECK(glm::length(s.root_ws - s.goal_ws) < lim.arrive_radius_m + 0.02f);
    }
    SECTION("turns on the spot toward a goal behind it") {
        ControllerState s = makeState(vec3(0, 1, 0));
        s.mode = DriveMode::kGoal;
        s.goal_ws = -headingDirection(s, 0.0f) * 5.0f;
        for (int f = 0; f < 20; ++f) updateController(lim, {}, vec3(0.0f), dt, s);
        CHECK(glm::length(s.root_ws) < 1e-4f);
        CHECK(std::abs(s.heading_rad) > 0.2f);
    }
    SECTION("a crab faces sideways to its travel") {
        ControllerLimits crab = lim;
        crab.preferred_angle_rad = kPi / 2;
        ControllerState s = makeState(vec3(0, 1, 0));
        s.mode = DriveMode::kGoal;
        s.goal_ws = vec3(0, 0, 10);  // straight along heading 0
        for (int f = 0; f < 60 * 5; ++f) updateController(crab, {}, vec3(0.0f), dt, s);
        CHECK(wrapAngle(s.heading_rad + kPi / 2) == Approx(0.0f).margin(0.02));
        CHECK(s.root_ws.z > 0.5f);
    }
    SECTION("follows waypoints in order") {
        const std::vector<vec3> path = {vec3(1, 0, 0), vec3(1, 0, 1), vec3(0, 0, 1)};
        ControllerState s = makeState(vec3(0, 1, 0));
        s.mode = DriveMode::kPath;
        uint32_t max_index = 0;
        for (int f = 0; f < 60 * 40 && s.mode == DriveMode::kPath; ++f) {
            updateController(lim, path, vec3(0.0f), dt, s);
            CHECK(s.path_index >= max_index);
            max_index = s.path_index;
        }
        CHECK(s.mode == DriveMode::kStand);
        CHECK(glm::length(s.root_ws - path.back()) < lim.arrive_radius_m + 0.02f);
    }
}

TEST_CASE("updateController bad input", "[locomotion][controller]") {
    ControllerLimits lim;
    ControllerState s = makeState(vec3(0, 1, 0));
    s.mode = DriveMode::kVelocity;
    s.desired_velocity_ws = vec3(std::nanf(""), 0, 1);
    s.desired_heading_rad = std::nanf("");
    updateController(lim, {}, vec3(INFINITY, 0, 0), 1.0f / 60.0f, s);
    updateController(lim, {}, vec3(0.0f), std::nanf(""), s);
    updateController(lim, {}, vec3(0.0f), -1.0f, s);
    CHECK(isFinite(s.root_ws));
    CHECK(isFinite(s.velocity_ws));
    CHECK(std::isfinite(s.heading_rad));
}

TEST_CASE("predictPose", "[locomotion][controller]") {
    ControllerState s = makeState(vec3(0, 1, 0));
    s.velocity_ws = vec3(0.5f, 0, 0);
    s.yaw_rate_radps = 0.2f;
    const PredictedPose p = predictPose(s, 2.0f);
    CHECK(p.root_ws.x == Approx(1.0f));
    CHECK(p.heading_rad == Approx(0.4f));
    const PredictedPose q = predictPose(s, std::nanf(""));
    CHECK(q.root_ws == s.root_ws);
}
