// CharacterController.
//
// Design note. Abdul Karim et al. 2013 (section 3) drive the pelvis along a 2D
// trajectory from which every other stage reads the body's future position. Here the
// trajectory is integrated frame by frame: a desired velocity (from the mode, with
// arrival slow-down) plus crowd steering, limited in acceleration; a desired heading
// (travel direction rotated by the creature's preferred walking angle, so crabs walk
// sideways), followed by a first-order yaw servo limited in turn rate. When the heading
// error is large the speed fades out (cos of the error), so a creature turns on the
// spot before walking off. Everything is expressed in the plane perpendicular to the
// creature's own up vector; no world axis is assumed.

#include "tarsus/locomotion/controller.h"

#include <algorithm>
#include <cmath>

namespace tarsus::loco {

vec3 referenceForward(const vec3& up_in) {
    const vec3 up = safeNormalize(up_in, vec3(0, 1, 0));
    vec3 f = projectOnPlane(vec3(0, 0, 1), up);
    if (glm::length(f) < 0.1f) f = projectOnPlane(vec3(1, 0, 0), up);
    return safeNormalize(f, anyPerpendicular(up));
}

vec3 headingDirection(const ControllerState& s, float heading_rad) {
    const vec3 f = s.ref_forward_ws;
    const vec3 side = glm::cross(s.up_ws, f);  // +90° about up
    return f * std::cos(heading_rad) + side * std::sin(heading_rad);
}

float headingOf(const ControllerState& s, const vec3& d) {
    const vec3 side = glm::cross(s.up_ws, s.ref_forward_ws);
    return std::atan2(glm::dot(d, side), glm::dot(d, s.ref_forward_ws));
}

void updateController(const ControllerLimits& lim, std::span<const vec3> path,
                      const vec3& steering_ws, float dt, ControllerState& s) {
    if (!(dt > 0.0f) || !std::isfinite(dt)) return;
    const vec3 up = s.up_ws;
    const float vmax = std::max(0.0f, lim.max_speed_mps) * std::clamp(s.speed_scale, 0.1f, 1.0f);
    vec3 desired(0.0f);
    float want_heading = s.heading_rad;
    bool face_travel = false;
    auto seek = [&](const vec3& target, bool arrive) {
        const vec3 d = projectOnPlane(target - s.root_ws, up);
        const float dist = glm::length(d);
        if (arrive && dist < lim.arrive_radius_m) return false;
        const float brake = std::max(lim.arrive_radius_m,
                                     vmax * vmax / (2.0f * std::max(1e-3f, lim.max_accel_mps2)));
        const float speed = arrive ? vmax * std::min(1.0f, dist / (2.0f * brake)) : vmax;
        desired = safeNormalize(d, vec3(0.0f)) * speed;
        face_travel = dist > 1e-4f;
        return true;
    };
    switch (s.mode) {
        case DriveMode::kStand: break;
        case DriveMode::kVelocity:
            desired = projectOnPlane(s.desired_velocity_ws, up);
            if (!isFinite(desired)) desired = vec3(0.0f);
            if (glm::length(desired) > vmax) desired = glm::normalize(desired) * vmax;
            if (std::isfinite(s.desired_heading_rad)) want_heading = s.desired_heading_rad;
            break;
        case DriveMode::kGoal:
            if (!isFinite(s.goal_ws) || !seek(s.goal_ws, true)) s.mode = DriveMode::kStand;
            break;
        case DriveMode::kPath:
            while (s.path_index < path.size()) {
                const bool last = s.path_index + 1 == path.size();
                const float pass = std::max(lim.arrive_radius_m, 3.0f * lim.arrive_radius_m);
                const vec3 d = projectOnPlane(path[s.path_index] - s.root_ws, up);
                if (!isFinite(d) || (!last && glm::length(d) < pass)) {
                    ++s.path_index;
                    continue;
                }
                if (!seek(path[s.path_index], last)) ++s.path_index;
                break;
            }
            if (s.path_index >= path.size()) s.mode = DriveMode::kStand;
            break;
    }
    if (face_travel) want_heading = headingOf(s, desired) - lim.preferred_angle_rad;

    // Turn first when the heading error is large (turn on the spot).
    const float err = wrapAngle(want_heading - s.heading_rad);
    if (s.mode == DriveMode::kGoal || s.mode == DriveMode::kPath) {
        const float a = std::abs(err);
        if (a > lim.turn_in_place_rad)
            desired *= 0.0f;
        else
            desired *=
                std::max(0.0f, std::cos(a * (kPi / 2) / std::max(0.1f, lim.turn_in_place_rad)));
    }

    vec3 steer = projectOnPlane(steering_ws, up);
    if (isFinite(steer)) desired += steer;
    if (glm::length(desired) > vmax) desired = safeNormalize(desired, vec3(0.0f)) * vmax;

    // Acceleration limit.
    vec3 dv = desired - s.velocity_ws;
    const float dv_max = std::max(0.0f, lim.max_accel_mps2) * dt;
    if (glm::length(dv) > dv_max) dv = safeNormalize(dv, vec3(0.0f)) * dv_max;
    s.velocity_ws = projectOnPlane(s.velocity_ws + dv, up);
    if (glm::length(s.velocity_ws) < 1e-5f && glm::length(desired) < 1e-5f)
        s.velocity_ws = vec3(0.0f);
    s.root_ws += s.velocity_ws * dt;

    // Yaw servo with a 0.25 s time constant, limited in rate and in yaw acceleration.
    const float tau = 0.25f;
    float rate =
        std::clamp(err / std::max(tau, dt), -lim.max_turn_rate_radps, lim.max_turn_rate_radps);
    const float dr_max = 4.0f * lim.max_turn_rate_radps * dt;
    rate = std::clamp(rate, s.yaw_rate_radps - dr_max, s.yaw_rate_radps + dr_max);
    if (std::abs(err) < 1e-5f && std::abs(rate) < 1e-4f) rate = 0.0f;
    s.yaw_rate_radps = rate;
    s.heading_rad = wrapAngle(s.heading_rad + rate * dt);
    s.speed_scale = std::min(1.0f, s.speed_scale + dt);
    if (!isFinite(s.root_ws) || !isFinite(s.velocity_ws)) {
        s.velocity_ws = vec3(0.0f);
        if (!isFinite(s.root_ws)) s.root_ws = vec3(0.0f);
    }
}

PredictedPose predictPose(const ControllerState& s, float ahead_s) {
    const float t = std::clamp(std::isfinite(ahead_s) ? ahead_s : 0.0f, 0.0f, 5.0f);
    PredictedPose p;
    vec3 move = s.velocity_ws * t;
    if (s.mode == DriveMode::kGoal && isFinite(s.goal_ws)) {
        // The body stops at the goal: no prediction past it (feet planned for a body that
        // kept going would land out of reach once it stands).
        const vec3 to_goal = projectOnPlane(s.goal_ws - s.root_ws, s.up_ws);
        const float ahead = glm::dot(move, safeNormalize(to_goal, vec3(0.0f)));
        const float left = glm::length(to_goal);
        if (ahead > left && ahead > 0.0f) move *= left / ahead;
    }
    p.root_ws = s.root_ws + move;
    p.heading_rad = s.heading_rad + std::clamp(s.yaw_rate_radps * t, -1.0f, 1.0f);
    return p;
}

}  // namespace tarsus::loco
