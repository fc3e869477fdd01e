#pragma once
// Random but valid creature and gait descriptions for the round-trip property tests.
// Values are arbitrary floats (not round numbers), so that the tests exercise the
// exact float ⇄ text conversion and the degree ⇄ radian conversion.

#include <string>

#include "tarsus/core/rng.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/locomotion/gait_desc.h"
#include "tarsus/locomotion/morphology.h"

namespace tarsus::scene::test {

inline loco::JointDesc randomJoint(Rng& rng) {
    loco::JointDesc j;
    const uint32_t k = rng.below(3);
    j.kind = k == 0   ? loco::JointKind::kHinge
             : k == 1 ? loco::JointKind::kCone
                      : loco::JointKind::kFree;
    const bool touch_all = rng.below(4) == 0;  // also change the fields of the other kinds
    if (j.kind == loco::JointKind::kHinge || touch_all) {
        j.axis_lf = safeNormalize(rng.unitVector(), vec3(0, 0, 1));
        j.min_rad = rng.uniform(-kPi, 0.0f);
        j.max_rad = rng.uniform(0.0f, kPi);
    }
    if (j.kind == loco::JointKind::kCone || touch_all) {
        j.cone_x_rad = rng.uniform(0.01f, kPi);
        j.cone_y_rad = rng.uniform(0.01f, kPi);
        j.twist_min_rad = rng.uniform(-kPi, 0.0f);
        j.twist_max_rad = rng.uniform(0.0f, kPi);
    }
    return j;
}

inline loco::LegDesc randomLeg(Rng& rng, const std::string& name, loco::Side side,
                               uint32_t body_segments, float scale_m) {
    loco::LegDesc leg;
    leg.name = name;
    leg.side = side;
    leg.body_segment = rng.below(body_segments);
    const float sx = side == loco::Side::kLeft ? -1.0f : side == loco::Side::kRight ? 1.0f : 0.0f;
    leg.hip_bs =
        vec3(sx * rng.uniform(0.1f, 0.5f), rng.uniform(-0.1f, 0.1f), rng.uniform(-0.5f, 0.5f)) *
        scale_m;
    const uint32_t n = 2 + rng.below(5);
    for (uint32_t i = 0; i < n; ++i) {
        loco::SegmentDesc s;
        s.length_m = rng.uniform(0.2f, 1.0f) * scale_m;
        s.radius_m = rng.uniform(0.01f, 0.05f) * scale_m;
        s.joint = randomJoint(rng);
        leg.segments.push_back(s);
    }
    const float reach = loco::legReach(leg);
    const float out = sx != 0.0f ? sx : (rng.below(2) ? 1.0f : -1.0f);
    const vec3 dir = glm::normalize(
        vec3(out * rng.uniform(0.3f, 1.0f), -rng.uniform(0.3f, 1.0f), rng.uniform(-0.5f, 0.5f)));
    leg.rest_foot_bs = leg.hip_bs + dir * (reach * rng.uniform(0.3f, 0.85f));
    leg.bend_hint_bs = safeNormalize(vec3(out, 1.0f, rng.uniform(-0.5f, 0.5f)), vec3(0, 1, 0));
    leg.foot_radius_m = rng.uniform(0.01f, 0.1f) * scale_m;
    return leg;
}

/// A valid description; `pairs` receives the number of exactly mirrored pairs.
inline loco::CreatureDesc randomCreature(uint64_t seed, int* pairs = nullptr) {
    Rng rng(seed);
    loco::CreatureDesc c;
    c.name = "creature-" + std::to_string(seed);
    c.default_gait = rng.below(2) ? "tripod" : "wave";
    const float scale = std::exp(rng.uniform(std::log(0.002f), std::log(2.0f)));
    c.body.segment_count = 1 + (rng.below(3) == 0 ? rng.below(20) : 0);
    c.body.segment_spacing_m = c.body.segment_count > 1 ? rng.uniform(0.1f, 0.5f) * scale : 0.0f;
    c.body.standing_height_m = rng.uniform(0.1f, 0.6f) * scale;
    c.body.color_rgba = uint32_t(rng.nextU64());
    const uint32_t parts = 1 + rng.below(4);
    for (uint32_t i = 0; i < parts; ++i) {
        loco::BodyPartDesc p;
        p.center_bs =
            vec3(rng.uniform(-0.1f, 0.1f), rng.uniform(-0.1f, 0.1f), rng.uniform(-0.5f, 0.5f)) *
            scale;
        p.radii_m =
            vec3(rng.uniform(0.05f, 0.3f), rng.uniform(0.05f, 0.3f), rng.uniform(0.05f, 0.3f)) *
            scale;
        p.body_segment = rng.below(c.body.segment_count);
        c.body.parts.push_back(p);
    }
    c.limits.max_speed_mps = rng.uniform(0.01f, 3.0f);
    c.limits.max_accel_mps2 = rng.uniform(0.1f, 10.0f);
    c.limits.max_turn_rate_radps = rng.uniform(0.1f, 6.0f);
    c.limits.max_slope_rad = rng.uniform(0.05f, kPi / 2);
    const float a = rng.uniform(0.0f, kTwoPi);
    c.limits.preferred_direction_bs = vec3(std::sin(a), 0.0f, std::cos(a));
    int mirrored = 0;
    const uint32_t groups = 1 + rng.below(8);
    for (uint32_t g = 0; g < groups; ++g) {
        const std::string n = std::to_string(g + 1);
        switch (rng.below(4)) {
            case 0: {  // a pair, mirrored with the default name
                loco::LegDesc r =
                    randomLeg(rng, "R" + n, loco::Side::kRight, c.body.segment_count, scale);
                c.legs.push_back(r);
                c.legs.push_back(loco::mirrorLeg(r, "L" + n));
                ++mirrored;
                break;
            }
            case 1: {  // a pair, mirrored with a custom name, left leg first
                loco::LegDesc l =
                    randomLeg(rng, "left_" + n, loco::Side::kLeft, c.body.segment_count, scale);
                c.legs.push_back(l);
                c.legs.push_back(loco::mirrorLeg(l, "other_" + n));
                ++mirrored;
                break;
            }
            case 2: {  // an asymmetric pair
                c.legs.push_back(
                    randomLeg(rng, "R" + n, loco::Side::kRight, c.body.segment_count, scale));
                c.legs.push_back(
                    randomLeg(rng, "L" + n, loco::Side::kLeft, c.body.segment_count, scale));
                break;
            }
            default:  // a single centre leg
                c.legs.push_back(
                    randomLeg(rng, "C" + n, loco::Side::kCenter, c.body.segment_count, scale));
                break;
        }
    }
    if (pairs) *pairs = mirrored;
    return c;
}

inline loco::GaitDesc randomGait(uint64_t seed) {
    Rng rng(seed);
    loco::GaitDesc g;
    g.name = "gait-" + std::to_string(seed);
    const loco::GaitPattern kPatterns[] = {
        loco::GaitPattern::kTripod, loco::GaitPattern::kTetrapod,    loco::GaitPattern::kRipple,
        loco::GaitPattern::kWave,   loco::GaitPattern::kMetachronal, loco::GaitPattern::kExplicit};
    g.pattern = kPatterns[rng.below(6)];
    if (g.pattern == loco::GaitPattern::kExplicit) {
        const uint32_t n = 1 + rng.below(40);
        for (uint32_t i = 0; i < n; ++i) g.phase_offsets.push_back(rng.uniform());
    }
    g.duty_factor_slow = rng.uniform(0.3f, 0.95f);
    g.duty_factor_fast = rng.uniform(0.05f, 1.0f) * g.duty_factor_slow;
    g.stride_scale = rng.uniform(0.05f, 4.0f);
    g.step_height_scale = rng.uniform(0.0f, 2.0f);
    g.tempo_min_hz = rng.uniform(0.01f, 5.0f);
    g.tempo_max_hz = g.tempo_min_hz + rng.uniform(0.0f, 10.0f);
    g.feet_spacing_scale = rng.uniform(0.1f, 2.0f);
    g.stand_speed_mps = rng.uniform(0.0f, 0.1f);
    return g;
}

}  // namespace tarsus::scene::test
