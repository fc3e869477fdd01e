#pragma once
// GaitManager: the cycle of Abdul Karim et al. 2013, section 4 — a global phase advanced
// by a tempo, a phase offset per leg, a duty factor, and the rules that decide when a
// leg may lift (static support) and how a gait change is blended. Plain functions over
// plain data; the frame stages that use them are in locomotion/src (stage_gait.cpp,
// stage_support.cpp).

#include <cstdint>
#include <span>

#include "tarsus/core/math.h"
#include "tarsus/locomotion/gait_desc.h"
#include "tarsus/locomotion/morphology.h"

namespace tarsus::loco {

/// Gait values in meters and Hz for one creature (a GaitDesc scaled by its leg span).
struct GaitParams {
    float duty_slow = 0.65f;        ///< duty factor at rest speed, (0, 1)
    float duty_fast = 0.5f;         ///< duty factor at the creature's top speed, (0, duty_slow]
    float stride_m = 0.2f;          ///< body travel per cycle at nominal tempo. unit: meter
    float step_height_m = 0.05f;    ///< swing apex above the lift-off→touch-down line. unit: m
    float tempo_min_hz = 0.5f;      ///< unit: Hz
    float tempo_max_hz = 4.0f;      ///< unit: Hz
    float feet_spacing = 1.0f;      ///< rest-stance scale around the hips
    float stand_speed_mps = 0.01f;  ///< below this the creature stands. unit: m/s
};

/// Mean horizontal (body xz) distance hip → rest foot: the creature's leg span. unit: m
float legSpan(const CreatureDesc& creature);

/// Scales a gait description by a leg span. Clamps out-of-range values into their
/// valid ranges (validateGait() reports them; this never produces NaN).
GaitParams gaitParams(const GaitDesc& gait, float leg_span_m);

/// The legs carry the body at most this fraction of one stride per cycle at top tempo.
inline constexpr float kStrideSpeedFraction = 0.95f;

/// The fastest a creature walks with a gait: kStrideSpeedFraction of one stride per cycle
/// at the gait's top tempo, and no faster than the creature's own max_speed_mps. unit: m/s
float reachableSpeed(const CreatureDesc& creature, const GaitDesc& gait);

/// Phase offsets in [0, 1) for every leg of `legs` (lift-off happens at leg phase =
/// duty factor; a larger offset lifts earlier). Works for any leg count and sides:
/// legs are ranked front to back on each side by (body_segment, -hip_bs.z).
///  - tripod: neighbours on a side and the two legs of a pair alternate (0 / 0.5);
///  - tetrapod: three groups a third of a cycle apart;
///  - ripple: a back-to-front wave on each side, the sides half a cycle apart;
///  - wave: one leg at a time, back to front, left side then right side;
///  - metachronal: a back-to-front wave of about 6 legs per wavelength on each side,
///    the sides half a cycle apart (as ripple for 6 legs or fewer per side);
///  - explicit: `explicit_offsets` (wrapped into [0, 1)); missing entries get 0.
void gaitPhaseOffsets(GaitPattern pattern, std::span<const LegDesc> legs,
                      std::span<const float> explicit_offsets, std::span<float> out);

/// Cycle frequency for a body speed: speed / stride within the tempo range. unit: Hz
float gaitTempo(const GaitParams& g, float speed_mps);

/// Duty factor falling linearly from duty_slow at rest to duty_fast at `top_speed_mps`.
float gaitDutyFactor(const GaitParams& g, float speed_mps, float top_speed_mps);

/// Linear blend of two parameter sets, t in [0, 1].
GaitParams blendGaitParams(const GaitParams& a, const GaitParams& b, float t);

/// Blends two phases along the shorter way round the cycle; result in [0, 1).
float blendPhase(float from, float to, float t);

/// x mod 1 in [0, 1).
float wrap01(float x);

/// Static support (Abdul Karim et al. 2013, section 4.2): is `com` (projected on the
/// ground plane) inside the convex polygon of `feet` (the same plane, any order) by at
/// least `margin_m`? Fewer than 3 feet never support.
bool staticallySupported(std::span<const vec2> feet, const vec2& com, float margin_m);

}  // namespace tarsus::loco
