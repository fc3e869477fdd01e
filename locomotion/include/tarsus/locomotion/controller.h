#pragma once
// CharacterController: turns a desired velocity and heading, a goal point, a waypoint
// path and a steering vector into the pelvis's planar trajectory (position, velocity,
// heading, yaw rate) within acceleration and turn-rate limits, and predicts it ahead
// for the footstep planner. Works in the plane perpendicular to the creature's own up.

#include <cstdint>
#include <span>

#include "tarsus/core/math.h"

namespace tarsus::loco {

enum class DriveMode : uint8_t {
    kStand,     ///< desired velocity zero; the legs settle
    kVelocity,  ///< keyboard: desired velocity and heading
    kGoal,      ///< walk to goal_ws, then stand
    kPath,      ///< follow waypoints, then stand at the last one
};

struct ControllerLimits {
    float max_speed_mps = 0.5f;        ///< unit: m/s, > 0
    float max_accel_mps2 = 1.0f;       ///< unit: m/s², > 0
    float max_turn_rate_radps = 1.5f;  ///< unit: rad/s, > 0
    /// Angle from the body's forward (+z) to its preferred walking direction, about up:
    /// 0 for most creatures, pi/2 for a crab walking toward body +x. unit: radian
    float preferred_angle_rad = 0.0f;
    float arrive_radius_m = 0.1f;  ///< goal reached within this distance. unit: meter
    /// Heading error beyond which the body slows to turn on the spot first. unit: radian
    float turn_in_place_rad = 1.0f;
};

struct ControllerState {
    vec3 root_ws{0.0f};                     ///< the body's ground-plane position. unit: meter
    vec3 velocity_ws{0.0f};                 ///< planar velocity. unit: m/s
    float heading_rad = 0.0f;               ///< facing, about up from ref_forward_ws. unit: radian
    float yaw_rate_radps = 0.0f;            ///< unit: rad/s
    vec3 up_ws{0.0f, 1.0f, 0.0f};           ///< the creature's up (unit)
    vec3 ref_forward_ws{0.0f, 0.0f, 1.0f};  ///< heading 0 (unit, perpendicular to up)
    DriveMode mode = DriveMode::kStand;
    uint32_t path_index = 0;           ///< next waypoint (kPath)
    vec3 goal_ws{0.0f};                ///< kGoal target. unit: meter
    vec3 desired_velocity_ws{0.0f};    ///< kVelocity input. unit: m/s
    float desired_heading_rad = 0.0f;  ///< kVelocity input. unit: radian
    /// Speed limit factor in [0.1, 1] set by the legs (footstep failures, a leg held for
    /// support); it recovers toward 1 at 1/s.
    float speed_scale = 1.0f;
};

/// The reference forward of heading 0 for an up vector: +z projected on the plane
/// perpendicular to up, or +x when up is (nearly) along z.
vec3 referenceForward(const vec3& up_ws);
/// The unit forward direction of a heading (right-handed rotation about up).
vec3 headingDirection(const ControllerState& s, float heading_rad);
/// The heading of a direction (projected on the plane). unit: radian
float headingOf(const ControllerState& s, const vec3& direction_ws);

/// One controller step. `path` holds the waypoints of kPath; `steering_ws` (m/s) is added
/// to the desired velocity (crowd separation). Never produces NaN: bad input is ignored.
void updateController(const ControllerLimits& limits, std::span<const vec3> path,
                      const vec3& steering_ws, float dt_s, ControllerState& state);

/// The pelvis's planar pose `ahead_s` seconds ahead at constant velocity and yaw rate.
struct PredictedPose {
    vec3 root_ws{0.0f};
    float heading_rad = 0.0f;
};
PredictedPose predictPose(const ControllerState& state, float ahead_s);

}  // namespace tarsus::loco
