#include "tarsus/locomotion/morphology.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace tarsus::loco {
namespace {

std::string num(float v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", double(v));
    return buf;
}

Error fieldError(const std::string& path, const std::string& what) {
    return Error{path + ": " + what};
}

bool finite3(const vec3& v) { return isFinite(v); }

// The checks below return the first problem found, as "path: expected, got value".
Status checkPositive(const std::string& path, float v) {
    if (!(v > 0.0f) || !std::isfinite(v)) return fieldError(path, "must be > 0, got " + num(v));
    return {};
}

Status checkFinite(const std::string& path, const vec3& v) {
    if (!finite3(v)) return fieldError(path, "must be finite, got a NaN or infinite component");
    return {};
}

Status checkUnit(const std::string& path, const vec3& v) {
    if (!finite3(v)) return fieldError(path, "must be finite, got a NaN or infinite component");
    const float len = glm::length(v);
    if (std::abs(len - 1.0f) > 1e-3f)
        return fieldError(path, "must be a unit vector, got length " + num(len));
    return {};
}

Status checkRange(const std::string& path, float v, float lo, float hi, const char* range) {
    if (!std::isfinite(v) || v < lo || v > hi)
        return fieldError(path, std::string("must be in ") + range + ", got " + num(v));
    return {};
}

Status checkJoint(const std::string& p, const JointDesc& j) {
    if (j.kind != JointKind::kFree && j.kind != JointKind::kHinge && j.kind != JointKind::kCone)
        return fieldError(p + ".kind", "must be free, hinge or cone");
    if (j.kind == JointKind::kHinge) {
        if (Status s = checkUnit(p + ".axis_lf", j.axis_lf); !s) return s;
        if (Status s = checkRange(p + ".min_rad", j.min_rad, -kPi, kPi, "[-pi, pi]"); !s) return s;
        if (Status s = checkRange(p + ".max_rad", j.max_rad, -kPi, kPi, "[-pi, pi]"); !s) return s;
        if (j.min_rad > j.max_rad)
            return fieldError(p + ".min_rad",
                              "must be <= max_rad (" + num(j.max_rad) + "), got " + num(j.min_rad));
    } else if (j.kind == JointKind::kCone) {
        if (Status s = checkRange(p + ".cone_x_rad", j.cone_x_rad, 1e-4f, kPi, "(0, pi]"); !s)
            return s;
        if (Status s = checkRange(p + ".cone_y_rad", j.cone_y_rad, 1e-4f, kPi, "(0, pi]"); !s)
            return s;
        if (Status s = checkRange(p + ".twist_min_rad", j.twist_min_rad, -kPi, kPi, "[-pi, pi]");
            !s)
            return s;
        if (Status s = checkRange(p + ".twist_max_rad", j.twist_max_rad, -kPi, kPi, "[-pi, pi]");
            !s)
            return s;
        if (j.twist_min_rad > j.twist_max_rad)
            return fieldError(p + ".twist_min_rad", "must be <= twist_max_rad (" +
                                                        num(j.twist_max_rad) + "), got " +
                                                        num(j.twist_min_rad));
    }
    return {};
}

}  // namespace

Status validateCreature(const CreatureDesc& desc) {
    if (desc.name.empty()) return fieldError("name", "must not be empty");
    const BodyDesc& b = desc.body;
    if (b.segment_count < 1 || b.segment_count > kMaxBodySegments)
        return fieldError("body.segment_count",
                          "must be in [1, 256], got " + std::to_string(b.segment_count));
    if (b.segment_count > 1) {
        if (Status s = checkPositive("body.segment_spacing_m", b.segment_spacing_m); !s) return s;
    }
    if (Status s = checkPositive("body.standing_height_m", b.standing_height_m); !s) return s;
    if (b.parts.empty()) return fieldError("body.parts", "must hold at least one part, got none");
    if (b.parts.size() > kMaxBodyParts)
        return fieldError("body.parts", "must hold at most " + std::to_string(kMaxBodyParts) +
                                            " parts, got " + std::to_string(b.parts.size()));
    for (size_t i = 0; i < b.parts.size(); ++i) {
        const std::string p = "body.parts[" + std::to_string(i) + "]";
        const BodyPartDesc& part = b.parts[i];
        if (Status s = checkFinite(p + ".center_bs", part.center_bs); !s) return s;
        if (Status s = checkPositive(p + ".radii_m.x", part.radii_m.x); !s) return s;
        if (Status s = checkPositive(p + ".radii_m.y", part.radii_m.y); !s) return s;
        if (Status s = checkPositive(p + ".radii_m.z", part.radii_m.z); !s) return s;
        if (part.body_segment >= b.segment_count)
            return fieldError(p + ".body_segment", "must be < body.segment_count (" +
                                                       std::to_string(b.segment_count) + "), got " +
                                                       std::to_string(part.body_segment));
    }
    if (desc.legs.empty()) return fieldError("legs", "must hold at least one leg, got none");
    if (desc.legs.size() > kMaxLegsPerCreature)
        return fieldError("legs", "must hold at most " + std::to_string(kMaxLegsPerCreature) +
                                      " legs, got " + std::to_string(desc.legs.size()));
    std::set<std::string> names;
    for (size_t i = 0; i < desc.legs.size(); ++i) {
        const std::string p = "legs[" + std::to_string(i) + "]";
        const LegDesc& leg = desc.legs[i];
        if (leg.name.empty()) return fieldError(p + ".name", "must not be empty");
        if (!names.insert(leg.name).second)
            return fieldError(p + ".name", "must be unique, got a second \"" + leg.name + "\"");
        if (leg.side != Side::kLeft && leg.side != Side::kCenter && leg.side != Side::kRight)
            return fieldError(p + ".side", "must be left, center or right");
        if (leg.body_segment >= b.segment_count)
            return fieldError(p + ".body_segment", "must be < body.segment_count (" +
                                                       std::to_string(b.segment_count) + "), got " +
                                                       std::to_string(leg.body_segment));
        if (Status s = checkFinite(p + ".hip_bs", leg.hip_bs); !s) return s;
        if (Status s = checkFinite(p + ".rest_foot_bs", leg.rest_foot_bs); !s) return s;
        if (Status s = checkFinite(p + ".bend_hint_bs", leg.bend_hint_bs); !s) return s;
        if (!(glm::length(leg.bend_hint_bs) > 1e-6f))
            return fieldError(p + ".bend_hint_bs", "must not be the zero vector");
        if (Status s = checkPositive(p + ".foot_radius_m", leg.foot_radius_m); !s) return s;
        if (leg.segments.size() < kMinSegmentsPerLeg || leg.segments.size() > kMaxSegmentsPerLeg)
            return fieldError(p + ".segments", "must hold " + std::to_string(kMinSegmentsPerLeg) +
                                                   " to " + std::to_string(kMaxSegmentsPerLeg) +
                                                   " segments, got " +
                                                   std::to_string(leg.segments.size()));
        for (size_t k = 0; k < leg.segments.size(); ++k) {
            const std::string q = p + ".segments[" + std::to_string(k) + "]";
            const SegmentDesc& seg = leg.segments[k];
            if (Status s = checkPositive(q + ".length_m", seg.length_m); !s) return s;
            if (Status s = checkPositive(q + ".radius_m", seg.radius_m); !s) return s;
            if (Status s = checkJoint(q + ".joint", seg.joint); !s) return s;
        }
        const float reach = legReach(leg);
        const float rest = glm::length(leg.rest_foot_bs - leg.hip_bs);
        if (rest > 0.95f * reach)
            return fieldError(p + ".rest_foot_bs", "must be within 95% of the leg's reach (" +
                                                       num(reach) + " m) from the hip, got " +
                                                       num(rest) + " m");
        if (rest < 0.1f * reach)
            return fieldError(p + ".rest_foot_bs", "must be at least 10% of the leg's reach (" +
                                                       num(reach) + " m) from the hip, got " +
                                                       num(rest) + " m");
        if (!(leg.hip_bs.y - leg.rest_foot_bs.y > 0.0f))
            return fieldError(p + ".rest_foot_bs.y",
                              "must be below the hip (hip y = " + num(leg.hip_bs.y) + "), got " +
                                  num(leg.rest_foot_bs.y));
    }
    // The legs must reach the ground from the standing height: the hip of the best
    // placed leg is standing_height + hip.y above the ground, at most its reach.
    float reachable = 0.0f;
    for (const LegDesc& leg : desc.legs)
        reachable = std::max(reachable, legReach(leg) - leg.hip_bs.y);
    if (b.standing_height_m > reachable)
        return fieldError(
            "body.standing_height_m",
            num(b.standing_height_m) + " is beyond the legs' reach (" + num(reachable) + " m)");
    const MotionLimits& m = desc.limits;
    if (Status s = checkPositive("limits.max_speed_mps", m.max_speed_mps); !s) return s;
    if (Status s = checkPositive("limits.max_accel_mps2", m.max_accel_mps2); !s) return s;
    if (Status s = checkPositive("limits.max_turn_rate_radps", m.max_turn_rate_radps); !s) return s;
    if (Status s = checkRange("limits.max_slope_rad", m.max_slope_rad, 1e-4f, kPi / 2, "(0, pi/2]");
        !s)
        return s;
    if (Status s = checkFinite("limits.preferred_direction_bs", m.preferred_direction_bs); !s)
        return s;
    const vec3 pd = m.preferred_direction_bs;
    if (!(glm::length(vec2(pd.x, pd.z)) > 1e-3f) || std::abs(pd.y) > 0.01f * glm::length(pd))
        return fieldError("limits.preferred_direction_bs",
                          "must be a non-zero horizontal vector (y = 0), got (" + num(pd.x) + ", " +
                              num(pd.y) + ", " + num(pd.z) + ")");
    return {};
}

LegDesc mirrorLeg(const LegDesc& leg, std::string mirrored_name) {
    LegDesc m = leg;
    m.name = std::move(mirrored_name);
    m.side = leg.side == Side::kLeft    ? Side::kRight
             : leg.side == Side::kRight ? Side::kLeft
                                        : Side::kCenter;
    auto flip = [](vec3 v) { return vec3(-v.x, v.y, v.z); };
    m.hip_bs = flip(leg.hip_bs);
    m.rest_foot_bs = flip(leg.rest_foot_bs);
    m.bend_hint_bs = flip(leg.bend_hint_bs);
    // Joint axes live in the leg frame (x outward, y up, z = x × y), which mirrors with
    // the leg itself: the same numbers describe the mirrored joint.
    return m;
}

float legReach(const LegDesc& leg) {
    float r = 0.0f;
    for (const SegmentDesc& s : leg.segments) r += s.length_m;
    return r;
}

}  // namespace tarsus::loco
