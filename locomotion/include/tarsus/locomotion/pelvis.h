#pragma once
// PelvisController: the body's height and tilt from the ground under it and from the
// feet actually planted (a least-squares plane through the stance feet), spring-damped;
// leaning into turns and bobbing with the gait (Abdul Karim et al. 2013, section 7).

#include <span>

#include "tarsus/core/math.h"

namespace tarsus::loco {

struct PelvisSettings {
    float standing_height_m = 0.1f;  ///< pelvis above the ground at rest. unit: meter
    float frequency_hz = 2.5f;       ///< spring natural frequency (critically damped). unit: Hz
    float tilt_tau_s = 0.15f;        ///< time constant of the tilt follower. unit: second
    float max_tilt_rad = 0.6f;       ///< largest tilt from the creature's up. unit: radian
    float feet_weight = 0.5f;        ///< weight of the stance-feet plane vs ground rays, [0, 1]
    float turn_lean = 0.15f;         ///< roll per (speed × yaw rate), rad / (m/s²); 0 = none
    float max_lean_rad = 0.25f;      ///< largest roll into a turn. unit: radian
    float bob_m = 0.0f;              ///< bob amplitude (at full swing load). unit: meter
    /// Largest vertical acceleration of the body, up or down, whatever the target or the
    /// floor asks: the body never jumps in a frame and the legs absorb the difference.
    /// unit: m/s²
    float max_accel_mps2 = 2.5f * 9.81f;
};

/// Least-squares plane through points (height along up as a linear function of the two
/// in-plane coordinates). Returns false (and leaves outputs) with fewer than 3 points or
/// nearly collinear ones (spread across less than a tenth of their spread along). The
/// normal is unit and on up's side; the height at the centre stays within the points'
/// range of heights widened by that range on each side (a centre far off their hull).
bool fitPlane(std::span<const vec3> points_ws, const vec3& up_ws, const vec3& center_ws,
              float* height_at_center_m, vec3* normal_ws);

struct PelvisState {
    float height_m = 0.1f;             ///< pelvis above the root plane, along up. unit: meter
    float height_rate_mps = 0.0f;      ///< unit: m/s
    vec3 normal_ws{0.0f, 1.0f, 0.0f};  ///< body up after tilt (unit)
    float lean_rad = 0.0f;             ///< roll into the turn. unit: radian
};

struct PelvisInput {
    vec3 root_ws{0.0f};  ///< controller root (reference plane). unit: meter
    vec3 up_ws{0.0f, 1.0f, 0.0f};
    vec3 forward_ws{0.0f, 0.0f, 1.0f};  ///< heading direction (unit, perpendicular to up)
    /// Ground heights (along up, relative to root) sampled under the body; may be empty.
    std::span<const float> ground_heights_m;
    vec3 ground_normal_ws{0.0f, 1.0f, 0.0f};  ///< mean ground normal under the body
    bool have_ground = false;
    /// Feet in stance, for the plane fit. unit: meter
    std::span<const vec3> stance_feet_ws;
    float speed_mps = 0.0f;
    float yaw_rate_radps = 0.0f;
    float swing_fraction = 0.0f;  ///< share of legs in swing, [0, 1]: drives the bob
    /// A height (relative to root, along up) the body must not stay below: it rises to it
    /// as fast as max_accel_mps2 allows and stops there without overshoot, whatever the
    /// spring's target. unit: meter
    float floor_m = 0.0f;
    bool have_floor = false;
};

/// One spring-damped step, its acceleration within max_accel_mps2 (the second difference
/// of the height over a frame is the acceleration of that frame). Returns the body
/// orientation (body → world).
quat updatePelvis(const PelvisSettings& settings, const PelvisInput& in, float dt_s,
                  PelvisState& state);

}  // namespace tarsus::loco
