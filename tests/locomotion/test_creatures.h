#pragma once
// Creatures and gaits built in code for the locomotion tests (the shipped JSON assets
// are tested by engine/io and tarsus-sim).

#include <cmath>
#include <string>
#include <vector>

#include "tarsus/locomotion/gait_desc.h"
#include "tarsus/locomotion/morphology.h"

namespace tarsus::loco::test {

// A leg whose hip sits at `hip_bs` and whose rest foot lies `out_angle_rad` from the
// body's +x (toward +z), `rest_fraction` of its reach from the hip, `height_m` below it.
// First joint: an elliptical cone (swing and lift); the others: pitch hinges.
inline LegDesc makeLeg(const std::string& name, Side side, uint32_t segment, vec3 hip_bs,
                       float out_angle_rad, std::vector<float> lengths, float height_m,
                       float rest_fraction = 0.6f) {
    LegDesc l;
    l.name = name;
    l.side = side;
    l.body_segment = segment;
    l.hip_bs = hip_bs;
    float reach = 0.0f;
    for (float len : lengths) reach += len;
    const float d = rest_fraction * reach;
    const float horizontal = std::sqrt(std::max(1e-6f, d * d - height_m * height_m));
    l.rest_foot_bs = hip_bs + vec3(std::cos(out_angle_rad) * horizontal, -height_m,
                                   std::sin(out_angle_rad) * horizontal);
    l.bend_hint_bs = vec3(0.0f, 1.0f, 0.0f);
    l.foot_radius_m = 0.08f * reach;
    for (size_t k = 0; k < lengths.size(); ++k) {
        SegmentDesc s;
        s.length_m = lengths[k];
        s.radius_m = 0.02f * reach;
        if (k == 0) {
            s.joint.kind = JointKind::kCone;
            s.joint.cone_x_rad = 1.2f;
            s.joint.cone_y_rad = 1.0f;
            s.joint.twist_min_rad = -0.5f;
            s.joint.twist_max_rad = 0.5f;
        } else {
            s.joint.kind = JointKind::kHinge;
            s.joint.axis_lf = vec3(0, 0, 1);
            s.joint.min_rad = -2.0f;
            s.joint.max_rad = 2.0f;
        }
        l.segments.push_back(s);
    }
    return l;
}

// "R" + number, built without operator+ on a literal (GCC 12 -Wrestrict false positive).
inline std::string legName(const char* prefix, int number) {
    std::string s(prefix);
    s += std::to_string(number);
    return s;
}

inline BodyDesc makeBody(float radius_m, float height_m, uint32_t segments = 1,
                         float spacing_m = 0.0f) {
    BodyDesc b;
    b.segment_count = segments;
    b.segment_spacing_m = spacing_m;
    b.standing_height_m = height_m;
    for (uint32_t k = 0; k < segments; ++k) {
        BodyPartDesc p;
        p.body_segment = k;
        p.radii_m = vec3(radius_m, 0.5f * radius_m, radius_m);
        b.parts.push_back(p);
    }
    return b;
}

// Symmetric legs: `per_side` pairs spread from front (+z) to back, mirrored.
inline void addPairs(CreatureDesc& c, int per_side, float hip_radius, std::vector<float> lengths,
                     float height, float spread_rad = 1.2f) {
    for (int k = 0; k < per_side; ++k) {
        const float t = per_side == 1 ? 0.0f : 1.0f - 2.0f * float(k) / float(per_side - 1);
        const float a = t * spread_rad * 0.5f;  // angle from +x toward +z
        const vec3 hip(hip_radius * std::cos(a), 0.0f, hip_radius * std::sin(a) * 1.5f);
        LegDesc r = makeLeg(legName("R", k + 1), Side::kRight, 0, hip, a, lengths, height);
        c.legs.push_back(mirrorLeg(r, legName("L", k + 1)));
        c.legs.push_back(r);
    }
}

inline CreatureDesc spider() {
    CreatureDesc c;
    c.name = "test-spider";
    c.body = makeBody(0.05f, 0.08f);
    addPairs(c, 4, 0.04f, {0.025f, 0.08f, 0.08f, 0.04f}, 0.08f, 2.2f);
    c.limits.max_speed_mps = 0.4f;
    return c;
}

inline CreatureDesc insect() {
    CreatureDesc c;
    c.name = "test-insect";
    c.body = makeBody(0.04f, 0.06f);
    addPairs(c, 3, 0.03f, {0.03f, 0.07f, 0.07f}, 0.06f, 1.6f);
    c.limits.max_speed_mps = 0.3f;
    return c;
}

inline CreatureDesc robot5() {
    CreatureDesc c;
    c.name = "test-robot5";
    c.body = makeBody(0.08f, 0.1f);
    for (int k = 0; k < 5; ++k) {
        const float a = kPi / 2 + float(k) * kTwoPi / 5.0f;  // leg 0 points forward
        const vec3 hip(0.07f * std::cos(a), 0.0f, 0.07f * std::sin(a));
        const float x = std::cos(a);
        const Side side = std::abs(x) < 0.1f ? Side::kCenter : x > 0 ? Side::kRight : Side::kLeft;
        c.legs.push_back(
            makeLeg(legName("leg", k), side, 0, hip, a, {0.04f, 0.1f, 0.1f}, 0.1f, 0.62f));
    }
    c.limits.max_speed_mps = 0.3f;
    return c;
}

inline CreatureDesc centipede(uint32_t segments = 16) {
    CreatureDesc c;
    c.name = "test-centipede";
    const float spacing = 0.05f;
    c.body = makeBody(0.02f, 0.03f, segments, spacing);
    for (uint32_t k = 0; k < segments; ++k) {
        LegDesc r = makeLeg(legName("R", k + 1), Side::kRight, k, vec3(0.015f, 0.0f, 0.0f), 0.0f,
                            {0.035f, 0.045f}, 0.03f, 0.65f);
        c.legs.push_back(mirrorLeg(r, legName("L", k + 1)));
        c.legs.push_back(r);
    }
    c.limits.max_speed_mps = 0.2f;
    c.limits.max_turn_rate_radps = 1.0f;
    return c;
}

inline CreatureDesc harvestman() {
    CreatureDesc c;
    c.name = "test-harvestman";
    c.body = makeBody(0.03f, 0.12f);
    addPairs(c, 4, 0.025f, {0.02f, 0.2f, 0.25f, 0.15f}, 0.12f, 2.2f);
    for (LegDesc& l : c.legs) {
        l.foot_radius_m = 0.02f;
        for (SegmentDesc& s : l.segments) s.radius_m = 0.004f;
    }
    c.limits.max_speed_mps = 0.6f;
    return c;
}

inline GaitDesc gait(GaitPattern p) {
    GaitDesc g;
    g.pattern = p;
    g.name = gaitPatternName(p);
    if (p == GaitPattern::kWave || p == GaitPattern::kMetachronal || p == GaitPattern::kRipple) {
        g.duty_factor_slow = 0.75f;
        g.duty_factor_fast = 0.65f;
    }
    return g;
}

inline std::vector<CreatureDesc> allCreatures() {
    return {spider(), insect(), robot5(), centipede(), harvestman()};
}

}  // namespace tarsus::loco::test
