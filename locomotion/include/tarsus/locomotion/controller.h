#pragma once
// CharacterController: turns a desired velocity and heading, a goal point, a waypoint
// path and a steering vector into the pelvis's planar trajectory (position, velocity,
// heading, yaw rate) within acceleration and turn-rate limits, and predicts it ahead
// for the footstep planner. Works in the plane perpendicular to the creature's own up.
// Obstacle avoidance (updateAvoidance) turns the travel direction around geometry too
// tall to step over.

#include <cstdint>
#include <span>

#include "tarsus/core/math.h"
#include "tarsus/world/ground_query.h"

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
    /// Obstacle avoidance: kGoal and kPath travel this angle off the straight line to
    /// their target, about up (positive toward the right, as heading). Set by
    /// updateAvoidance; 0 walks straight. unit: radian, in (-pi, pi]
    float avoid_angle_rad = 0.0f;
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

/// Where kGoal and kPath are heading now (the goal, or the current waypoint); false in the
/// other modes or when the path is done.
bool seekTarget(const ControllerState& state, std::span<const vec3> path, vec3* target_ws);

/// Obstacle avoidance settings of one creature (derived from its size and gait).
struct AvoidanceSettings {
    /// Half-width of the corridor the body and legs sweep (footprint radius plus a
    /// margin): obstacle points closer than this to the path are passed around. unit: m
    float radius_m = 0.3f;
    /// Height above the ground under the body at which feelers are cast: geometry lower
    /// than this is stepped over without a look. unit: meter, > 0
    float probe_height_m = 0.05f;
    /// Highest ledge the creature walks onto (a feeler's hit whose top is within this of
    /// the ground under the body, walkable and not too steep, is no obstacle). unit: m
    float climb_m = 0.1f;
    float lookahead_m = 1.0f;          ///< feeler length and reach of the memory. unit: meter
    float max_slope_rad = 0.6f;        ///< a feeler hit flatter than this is walkable ground
    float max_turn_rate_radps = 1.5f;  ///< how fast the avoidance angle may change
    int feelers = 3;                   ///< feelers this frame, 0..4 (each may add a ledge ray)
};

/// What a creature remembers of the obstacles its feelers found: a few surface points,
/// held in their geometry's frame (a moving obstacle carries its points) for
/// kMemory_s, and the side it committed to passing on. 8 slots: 168 bytes.
struct AvoidanceState {
    static constexpr int kSlots = 8;
    static constexpr float kMemory_s = 1.0f;  ///< how long a point is kept. unit: second
    vec3 point_ls[kSlots]{};  ///< surface point in its geometry's frame. unit: meter
    uint32_t geometry_id[kSlots]{};
    float age_s[kSlots]{-1.0f, -1.0f, -1.0f, -1.0f, -1.0f, -1.0f, -1.0f, -1.0f};  ///< < 0: empty
    uint8_t moving = 0;    ///< bit k: slot k is on a moving geometry
    uint8_t scan = 0;      ///< cursor in the feeler pattern
    int8_t side = 0;       ///< committed passing side: +1 right, -1 left, 0 none
    float clear_s = 0.0f;  ///< time since the path was last blocked. unit: second
};

/// One frame of obstacle avoidance, before updateController: ages the memory, casts
/// `settings.feelers` feelers (rays in the plane perpendicular to the creature's up,
/// probe_height_m above `ground_ws`, the ground under the body) along the velocity,
/// keeps the obstacle points they find, and turns state.avoid_angle_rad toward the
/// smallest angle off the line to the target that passes every remembered point at
/// settings.radius_m, on the committed side. kStand and kVelocity relax the angle to 0
/// and cast nothing. Returns the rays cast. Deterministic: it reads only this
/// creature's state and the world.
uint32_t updateAvoidance(const world::GroundQuery& ground, const AvoidanceSettings& settings,
                         std::span<const vec3> path, const vec3& ground_ws, float dt_s,
                         ControllerState& state, AvoidanceState& avoid);

}  // namespace tarsus::loco
