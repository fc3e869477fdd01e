#pragma once
// Gait descriptions: the plain data a gait file holds. A gait is independent of the
// creature: lengths are given relative to the creature's size (its mean leg span, the
// horizontal hip-to-rest-foot distance), so one gait file suits a spider and a mite.

#include <cstdint>
#include <string>
#include <vector>

#include "tarsus/core/result.h"

namespace tarsus::loco {

enum class GaitPattern : uint8_t {
    kTripod,       ///< two alternating groups (for 6 legs: L1 R2 L3 / R1 L2 R3)
    kTetrapod,     ///< three groups, a third of a cycle apart
    kRipple,       ///< each side a back-to-front wave, the sides half a cycle apart
    kWave,         ///< one leg at a time, back to front
    kMetachronal,  ///< a wave travelling along many legs (centipedes)
    kExplicit,     ///< phase_offsets given per leg
};

/// Name used in files: "tripod", "tetrapod", "ripple", "wave", "metachronal", "explicit".
const char* gaitPatternName(GaitPattern p);
/// Parses a name; false when unknown.
bool parseGaitPattern(const std::string& name, GaitPattern* out);

struct GaitDesc {
    std::string name = "tripod";
    GaitPattern pattern = GaitPattern::kTripod;
    /// kExplicit only: one phase offset per leg, in [0, 1), in the creature's leg order.
    std::vector<float> phase_offsets;
    /// Fraction of the cycle a foot is planted, at rest speed and at max speed; the duty
    /// factor falls linearly with speed between them. Range (0, 1); slow >= fast.
    float duty_factor_slow = 0.65f;
    float duty_factor_fast = 0.5f;
    /// Stride length (distance the body moves in one cycle) as a multiple of the leg
    /// span. Range (0, 4]. Cycle frequency = speed / stride, clamped to the tempo range.
    float stride_scale = 0.8f;
    /// Peak swing height above the straight line from lift-off to touch-down, as a
    /// multiple of the leg span. Range [0, 2].
    float step_height_scale = 0.25f;
    /// Tempo range. unit: Hz (cycles per second); 0 < min <= max.
    float tempo_min_hz = 0.5f;
    float tempo_max_hz = 4.0f;
    /// Scale of the rest stance around the hips (1 = as in the creature file). (0, 2].
    float feet_spacing_scale = 1.0f;
    /// Speed below which the creature stands still and the legs settle. unit: m/s; >= 0
    float stand_speed_mps = 0.01f;
};

/// Checks every field. Errors name the field, e.g. "duty_factor_slow: must be in (0, 1), got 1.5".
/// leg_count > 0 also checks that explicit offsets have one entry per leg.
Status validateGait(const GaitDesc& desc, size_t leg_count = 0);

}  // namespace tarsus::loco
