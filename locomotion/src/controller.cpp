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
//
// Obstacle avoidance (feelers, as Reynolds' "unaligned collision avoidance" and the
// whiskers of game steering; the cone test is a one-sided velocity obstacle, Fiorini &
// Shiller 1998). A few rays a frame are cast in the creature's ground plane, at a probe
// height above the ground under the body, along its velocity: parallel rays across the
// corridor the body and legs sweep and a fan to the sides, cycling through a fixed
// pattern so that within a few frames the corridor is covered densely (a post thinner
// than the corridor is found). A hit flatter than the slope limit is ground; a steeper
// one gets a second ray down onto its top: a walkable top no higher than the climb
// height is a ledge to step onto (a stair, a low crate), anything else (a forbidden
// surface, a wall, the inside of a post) is an obstacle, and its hit point is kept for
// a second in a small memory (in its geometry's frame, so a moving obstacle carries it).
// Every remembered point within the look-ahead is a cone of half-angle asin(r / d)
// around its direction, r the corridor's half-width; the travel direction is turned
// off the straight line to the target by the smallest angle that leaves every cone on
// one side, the side the creature committed to when the path first became blocked (no
// dithering between sides in front of a symmetric obstacle). The angle is followed
// with a time constant and a rate limit, so the heading stays smooth; the creature still
// walks at full speed around the obstacle, then turns back to its target.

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

// (Also declared in frame.h, for the controller stage.)
void updateController(const ControllerLimits& lim, std::span<const vec3> path,
                      const vec3& steering_ws, float dt, ControllerState& s, bool face_steering);

void updateController(const ControllerLimits& lim, std::span<const vec3> path,
                      const vec3& steering_ws, float dt, ControllerState& s) {
    updateController(lim, path, steering_ws, dt, s, false);
}

void updateController(const ControllerLimits& lim, std::span<const vec3> path,
                      const vec3& steering_ws, float dt, ControllerState& s, bool face_steering) {
    if (!(dt > 0.0f) || !std::isfinite(dt)) return;
    const vec3 up = s.up_ws;
    const float vmax = std::max(0.0f, lim.max_speed_mps) * std::clamp(s.speed_scale, 0.0f, 1.0f);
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
        vec3 dir = safeNormalize(d, vec3(0.0f));
        if (s.avoid_angle_rad != 0.0f && std::isfinite(s.avoid_angle_rad)) {
            // Around an obstacle: off the straight line by the avoidance angle.
            const vec3 side = glm::cross(up, dir);
            dir = dir * std::cos(s.avoid_angle_rad) + side * std::sin(s.avoid_angle_rad);
        }
        desired = dir * speed;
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
    vec3 steer = projectOnPlane(steering_ws, up);
    if (!isFinite(steer)) steer = vec3(0.0f);
    if (face_travel)
        want_heading =
            headingOf(s, face_steering ? desired + steer : desired) - lim.preferred_angle_rad;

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

    desired += steer;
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

bool seekTarget(const ControllerState& s, std::span<const vec3> path, vec3* target) {
    if (s.mode == DriveMode::kGoal) {
        if (!isFinite(s.goal_ws)) return false;
        *target = s.goal_ws;
        return true;
    }
    if (s.mode == DriveMode::kPath && s.path_index < path.size()) {
        *target = path[s.path_index];
        return isFinite(*target);
    }
    return false;
}

namespace {

// The feeler pattern: lateral offset (fraction of the corridor's half-width) and angle
// off the travel direction (degrees), interleaved so that consecutive frames spread.
struct Feeler {
    float lateral, angle_deg;
};
constexpr Feeler kFeelers[] = {
    {0.0f, 0.0f},   {1.0f, 0.0f},   {-1.0f, 0.0f},  {0.0f, 35.0f},  {0.5f, 0.0f},
    {-0.5f, 0.0f},  {0.0f, -35.0f}, {0.75f, 0.0f},  {-0.25f, 0.0f}, {0.0f, 65.0f},
    {-0.75f, 0.0f}, {0.25f, 0.0f},  {0.0f, -65.0f},
};
constexpr int kFeelerCount = int(sizeof(kFeelers) / sizeof(kFeelers[0]));
// The widest detour off the target line: beyond it the creature would turn back.
constexpr float kMaxDetour_rad = 1.75f;

// The smallest angle off the target line, toward `side` (+1: positive angles), outside
// every cone [theta - beta, theta + beta].
float passAngle(const float* theta, const float* beta, int n, float side) {
    float a = 0.0f;
    for (int pass = 0; pass <= n; ++pass) {
        bool moved = false;
        for (int k = 0; k < n; ++k) {
            const float lo = theta[k] - beta[k], hi = theta[k] + beta[k];
            if (a > lo && a < hi) {
                a = side > 0.0f ? hi : lo;
                moved = true;
            }
        }
        if (!moved) break;
    }
    return a;
}

}  // namespace

uint32_t updateAvoidance(const world::GroundQuery& g, const AvoidanceSettings& set,
                         std::span<const vec3> path, const vec3& ground_ws, float dt,
                         ControllerState& s, AvoidanceState& av) {
    if (!(dt > 0.0f) || !std::isfinite(dt)) return 0;
    const vec3 up = s.up_ws;
    uint32_t rays = 0;
    for (int k = 0; k < AvoidanceState::kSlots; ++k)
        if (av.age_s[k] >= 0.0f) {
            av.age_s[k] += dt;
            if (av.age_s[k] > AvoidanceState::kMemory_s) av.age_s[k] = -1.0f;
        }
    vec3 target(0.0f);
    const bool seeking = seekTarget(s, path, &target);
    const vec3 to_target = projectOnPlane(target - s.root_ws, up);
    const float target_dist = glm::length(to_target);
    const float radius = std::max(1e-4f, set.radius_m);
    float want = 0.0f;
    if (seeking && target_dist > 1e-4f && isFinite(ground_ws)) {
        const vec3 fwd = to_target / target_dist;
        const vec3 side = glm::cross(up, fwd);
        // Feelers along the velocity (the intended direction when slow).
        const float a0 = s.avoid_angle_rad;
        vec3 travel = fwd * std::cos(a0) + side * std::sin(a0);
        if (glm::length(s.velocity_ws) > 1e-3f * set.lookahead_m)
            travel = safeNormalize(projectOnPlane(s.velocity_ws, up), travel);
        const vec3 travel_side = glm::cross(up, travel);
        const vec3 base = ground_ws + up * set.probe_height_m;
        const float above = std::max(0.0f, set.climb_m - set.probe_height_m);
        for (int f = 0; f < std::clamp(set.feelers, 0, 4); ++f) {
            const Feeler& fe = kFeelers[av.scan % kFeelerCount];
            av.scan = uint8_t((av.scan + 1) % kFeelerCount);
            const float a = glm::radians(fe.angle_deg);
            world::Ray r;
            r.direction_ws = travel * std::cos(a) + travel_side * std::sin(a);
            r.origin_ws = base + travel_side * (fe.lateral * radius);
            r.t_max_m = set.lookahead_m;
            // A feeler in a box the ground knows to be empty meets nothing: no ray.
            if (g.capsuleBoxClear(r.origin_ws, r.origin_ws + r.direction_ws * r.t_max_m, 0.0f))
                continue;
            const world::RayHit h = g.raycast(r);
            ++rays;
            if (!h.hit || !isFinite(h.point_ws)) continue;
            const vec3 n = safeNormalize(h.normal_ws, up);
            if (h.tag == world::SurfaceTag::kWalkable && angleBetween(n, up) <= set.max_slope_rad)
                continue;  // rising ground, not a wall
            // A walkable surface facing down: the underside of the ground (the feeler
            // started under a bump the body's ground estimate has not risen to) or an
            // overhang, not a wall. (A forbidden one facing down is the rounded foot of a
            // post or a ball: an obstacle.)
            if (h.tag == world::SurfaceTag::kWalkable && glm::dot(n, up) < -0.3f) continue;
            // A steep face: a ledge to step onto, or an obstacle? Look down onto its top a
            // little past the face: a walkable top between the hit and the climb height
            // is a ledge (a stair, a low crate, a bump of steep ground). Landing below the
            // hit means the ray went through a thin obstacle or started inside one.
            world::Ray down;
            const float past = std::min(0.25f * radius, 0.5f * set.probe_height_m);
            down.origin_ws = h.point_ws + r.direction_ws * past + up * above;
            down.direction_ws = -up;
            down.t_max_m = above + 0.05f * set.probe_height_m;
            const world::RayHit top = g.raycast(down);
            ++rays;
            if (top.hit && top.tag == world::SurfaceTag::kWalkable) continue;
            // An obstacle point: refresh a slot nearby, or take the oldest (or a free one).
            const bool moves =
                h.geometry_id != world::kNoGeometry && g.geometryMoves(h.geometry_id);
            const vec3 p_ls = moves ? vec3(glm::inverse(g.geometryTransform(h.geometry_id)) *
                                           vec4(h.point_ws, 1.0f))
                                    : h.point_ws;
            int slot = -1, free_slot = -1, oldest = 0;
            for (int k = 0; k < AvoidanceState::kSlots; ++k) {
                if (av.age_s[k] < 0.0f) {
                    if (free_slot < 0) free_slot = k;
                    continue;
                }
                if (av.geometry_id[k] == h.geometry_id &&
                    glm::length(av.point_ls[k] - p_ls) < 0.2f * radius) {
                    slot = k;
                    break;
                }
                if (av.age_s[k] > av.age_s[oldest] || av.age_s[oldest] < 0.0f) oldest = k;
            }
            if (slot < 0) slot = free_slot >= 0 ? free_slot : oldest;
            if (slot < 0) continue;
            av.point_ls[slot] = p_ls;
            av.geometry_id[slot] = h.geometry_id;
            av.age_s[slot] = 0.0f;
            av.moving = uint8_t(moves ? av.moving | (1u << slot) : av.moving & ~(1u << slot));
        }
        // Cones of the remembered points, as angles off the target line.
        float theta[AvoidanceState::kSlots], beta[AvoidanceState::kSlots];
        int nc = 0;
        for (int k = 0; k < AvoidanceState::kSlots; ++k) {
            if (av.age_s[k] < 0.0f) continue;
            vec3 p = av.point_ls[k];
            if (av.moving & (1u << k))
                p = vec3(g.geometryTransform(av.geometry_id[k]) * vec4(p, 1.0f));
            const vec3 rel = projectOnPlane(p - s.root_ws, up);
            const float d = glm::length(rel);
            if (!(d < set.lookahead_m) || !std::isfinite(d)) continue;
            // Past the target: no need to go around it.
            if (glm::dot(rel, fwd) > target_dist + radius) continue;
            const float th = std::atan2(glm::dot(rel, side), glm::dot(rel, fwd));
            // (Capped below a right angle: a point beside the body, inside the corridor,
            // pushes it away a little, never around.)
            const float b = d > radius ? std::min(1.35f, std::asin(radius / d)) : 1.35f;
            // Behind and to the side, out of the way whatever the direction.
            if (std::abs(th) - b > 0.5f * kPi) continue;
            theta[nc] = th;
            beta[nc] = b;
            ++nc;
        }
        const float right = passAngle(theta, beta, nc, 1.0f);
        const float left = passAngle(theta, beta, nc, -1.0f);
        const bool blocked = right != 0.0f || left != 0.0f;
        if (!blocked) {
            av.clear_s += dt;
            if (av.clear_s > 0.5f) av.side = 0;
        } else {
            av.clear_s = 0.0f;
            if (av.side == 0) {
                // Commit to the cheaper side (ties: the side the body already leans to).
                const float dr = std::abs(right), dl = std::abs(left);
                if (std::abs(dr - dl) > 1e-3f)
                    av.side = dr < dl ? 1 : -1;
                else
                    av.side = s.avoid_angle_rad < 0.0f ? -1 : 1;
            } else {
                // Keep the side unless it has become far worse than the other.
                const float keep = av.side > 0 ? right : left;
                const float other = av.side > 0 ? left : right;
                if (std::abs(keep) > std::abs(other) + 1.5f) av.side = int8_t(-av.side);
            }
            want = av.side > 0 ? right : left;
            // Boxed in (both ways turn the body back): walk on and let the legs cope.
            if (std::abs(right) > kMaxDetour_rad && std::abs(left) > kMaxDetour_rad) want = 0.0f;
            want = std::clamp(want, -kMaxDetour_rad, kMaxDetour_rad);
        }
    } else {
        av.side = 0;
        av.clear_s = 0.0f;
    }
    // Follow the wanted angle: time constant 0.15 s, at most half the turn rate (the
    // body turns with it, and a crab walking sideways turns its whole body).
    const float tau = 0.15f;
    float da = (want - s.avoid_angle_rad) * std::min(1.0f, dt / tau);
    const float max_da = 0.5f * std::max(0.0f, set.max_turn_rate_radps) * dt;
    da = std::clamp(da, -max_da, max_da);
    s.avoid_angle_rad = std::clamp(s.avoid_angle_rad + da, -kPi, kPi);
    if (!std::isfinite(s.avoid_angle_rad)) s.avoid_angle_rad = 0.0f;
    return rays;
}

}  // namespace tarsus::loco
