#include "tarsus/locomotion/gait_desc.h"

#include <cmath>
#include <cstdio>

namespace tarsus::loco {
namespace {

std::string num(float v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", double(v));
    return buf;
}

Status inOpen(const char* field, float v, float lo, float hi, const char* range) {
    if (!std::isfinite(v) || !(v > lo) || !(v < hi))
        return Error{std::string(field) + ": must be in " + range + ", got " + num(v)};
    return {};
}

Status inHalfOpen(const char* field, float v, float lo, float hi, const char* range) {
    if (!std::isfinite(v) || !(v > lo) || !(v <= hi))
        return Error{std::string(field) + ": must be in " + range + ", got " + num(v)};
    return {};
}

}  // namespace

const char* gaitPatternName(GaitPattern p) {
    switch (p) {
        case GaitPattern::kTripod: return "tripod";
        case GaitPattern::kTetrapod: return "tetrapod";
        case GaitPattern::kRipple: return "ripple";
        case GaitPattern::kWave: return "wave";
        case GaitPattern::kMetachronal: return "metachronal";
        case GaitPattern::kExplicit: return "explicit";
    }
    return "unknown";
}

bool parseGaitPattern(const std::string& name, GaitPattern* out) {
    static constexpr GaitPattern kAll[] = {GaitPattern::kTripod,      GaitPattern::kTetrapod,
                                           GaitPattern::kRipple,      GaitPattern::kWave,
                                           GaitPattern::kMetachronal, GaitPattern::kExplicit};
    for (GaitPattern p : kAll) {
        if (name == gaitPatternName(p)) {
            if (out) *out = p;
            return true;
        }
    }
    return false;
}

Status validateGait(const GaitDesc& d, size_t leg_count) {
    if (d.name.empty()) return Error{"name: must not be empty"};
    if (std::string(gaitPatternName(d.pattern)) == "unknown")
        return Error{"pattern: must be tripod, tetrapod, ripple, wave, metachronal or explicit"};
    if (d.pattern == GaitPattern::kExplicit) {
        if (d.phase_offsets.empty())
            return Error{"phase_offsets: an explicit gait needs one offset per leg, got none"};
        if (leg_count > 0 && d.phase_offsets.size() != leg_count)
            return Error{"phase_offsets: must hold one offset per leg (" +
                         std::to_string(leg_count) + "), got " +
                         std::to_string(d.phase_offsets.size())};
        for (size_t i = 0; i < d.phase_offsets.size(); ++i) {
            const float v = d.phase_offsets[i];
            if (!std::isfinite(v) || v < 0.0f || !(v < 1.0f))
                return Error{"phase_offsets[" + std::to_string(i) + "]: must be in [0, 1), got " +
                             num(v)};
        }
    }
    if (Status s = inOpen("duty_factor_slow", d.duty_factor_slow, 0.0f, 1.0f, "(0, 1)"); !s)
        return s;
    if (Status s = inOpen("duty_factor_fast", d.duty_factor_fast, 0.0f, 1.0f, "(0, 1)"); !s)
        return s;
    if (d.duty_factor_fast > d.duty_factor_slow)
        return Error{"duty_factor_fast: must be <= duty_factor_slow (" + num(d.duty_factor_slow) +
                     "), got " + num(d.duty_factor_fast)};
    if (Status s = inHalfOpen("stride_scale", d.stride_scale, 0.0f, 4.0f, "(0, 4]"); !s) return s;
    if (!std::isfinite(d.step_height_scale) || d.step_height_scale < 0.0f ||
        d.step_height_scale > 2.0f)
        return Error{"step_height_scale: must be in [0, 2], got " + num(d.step_height_scale)};
    if (Status s = inHalfOpen("tempo_min_hz", d.tempo_min_hz, 0.0f, 1e3f, "(0, 1000]"); !s)
        return s;
    if (Status s = inHalfOpen("tempo_max_hz", d.tempo_max_hz, 0.0f, 1e3f, "(0, 1000]"); !s)
        return s;
    if (d.tempo_min_hz > d.tempo_max_hz)
        return Error{"tempo_min_hz: must be <= tempo_max_hz (" + num(d.tempo_max_hz) + "), got " +
                     num(d.tempo_min_hz)};
    if (Status s = inHalfOpen("feet_spacing_scale", d.feet_spacing_scale, 0.0f, 2.0f, "(0, 2]"); !s)
        return s;
    if (!std::isfinite(d.stand_speed_mps) || d.stand_speed_mps < 0.0f)
        return Error{"stand_speed_mps: must be >= 0, got " + num(d.stand_speed_mps)};
    return {};
}

}  // namespace tarsus::loco
