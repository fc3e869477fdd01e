// GaitManager building blocks.
//
// Design note. Following Abdul Karim et al. 2013 (section 4), a creature has one global
// cycle phase phi advanced by the tempo f (Hz); leg i is at phase phi_i = phi + o_i
// (mod 1), planted for phi_i in [0, beta) and swinging for phi_i in [beta, 1), where beta
// is the duty factor. Tempo follows speed so that the body travels one stride per cycle
// (f = v / stride, clamped to the tempo range): a planted foot then never has to slide,
// and a swing covers stride / (1 - beta) of ground per cycle. Beta falls with speed, as
// it does in insects (Wilson 1966, cited by the paper). Offsets are generated from each
// leg's rank along its side of the body so that the same pattern names work for 5, 6, 8
// or 40 legs. Static support is the classic test of the centre of mass projected inside
// the support polygon of the planted feet (convex hull), used to delay a lift-off when
// it would leave the body unsupported.

#include "tarsus/locomotion/gait.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace tarsus::loco {

float wrap01(float x) {
    if (!std::isfinite(x)) return 0.0f;
    float r = x - std::floor(x);
    if (r >= 1.0f) r = 0.0f;
    return r;
}

float legSpan(const CreatureDesc& c) {
    if (c.legs.empty()) return 0.1f;
    double sum = 0.0;
    for (const LegDesc& l : c.legs) {
        const vec3 d = l.rest_foot_bs - l.hip_bs;
        sum += std::sqrt(double(d.x) * d.x + double(d.z) * d.z);
    }
    const float span = float(sum / double(c.legs.size()));
    return std::isfinite(span) && span > 1e-4f ? span : 0.1f;
}

GaitParams gaitParams(const GaitDesc& d, float span) {
    auto fin = [](float v, float fallback) { return std::isfinite(v) ? v : fallback; };
    GaitParams g;
    g.duty_slow = std::clamp(fin(d.duty_factor_slow, 0.65f), 0.05f, 0.95f);
    g.duty_fast = std::clamp(fin(d.duty_factor_fast, 0.5f), 0.05f, g.duty_slow);
    g.stride_m = std::clamp(fin(d.stride_scale, 0.8f), 0.05f, 4.0f) * span;
    g.step_height_m = std::clamp(fin(d.step_height_scale, 0.25f), 0.0f, 2.0f) * span;
    g.tempo_min_hz = std::clamp(fin(d.tempo_min_hz, 0.5f), 0.05f, 1000.0f);
    g.tempo_max_hz = std::clamp(fin(d.tempo_max_hz, 4.0f), g.tempo_min_hz, 1000.0f);
    g.feet_spacing = std::clamp(fin(d.feet_spacing_scale, 1.0f), 0.1f, 2.0f);
    g.stand_speed_mps = std::max(0.0f, fin(d.stand_speed_mps, 0.01f));
    return g;
}

namespace {

struct Ranked {
    int side;   // 0 left, 1 right, 2 center
    int rank;   // 0 = front
    int count;  // legs on that side
};

std::vector<Ranked> rankLegs(std::span<const LegDesc> legs) {
    std::vector<Ranked> r(legs.size());
    for (int side = 0; side < 3; ++side) {
        std::vector<size_t> idx;
        for (size_t i = 0; i < legs.size(); ++i) {
            const int s = legs[i].side == Side::kLeft ? 0 : legs[i].side == Side::kRight ? 1 : 2;
            if (s == side) idx.push_back(i);
        }
        std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
            if (legs[a].body_segment != legs[b].body_segment)
                return legs[a].body_segment < legs[b].body_segment;
            return legs[a].hip_bs.z > legs[b].hip_bs.z;
        });
        for (size_t k = 0; k < idx.size(); ++k) r[idx[k]] = Ranked{side, int(k), int(idx.size())};
    }
    return r;
}

}  // namespace

void gaitPhaseOffsets(GaitPattern pattern, std::span<const LegDesc> legs,
                      std::span<const float> explicit_offsets, std::span<float> out) {
    const size_t n = std::min(legs.size(), out.size());
    if (pattern == GaitPattern::kExplicit) {
        for (size_t i = 0; i < n; ++i)
            out[i] = i < explicit_offsets.size() ? wrap01(explicit_offsets[i]) : 0.0f;
        return;
    }
    const std::vector<Ranked> r = rankLegs(legs);
    // Wave order: left side back to front, then right, then center.
    int left = 0, right = 0;
    for (size_t i = 0; i < n; ++i) {
        if (r[i].side == 0) ++left;
        if (r[i].side == 1) ++right;
    }
    const int total = int(n);
    for (size_t i = 0; i < n; ++i) {
        const Ranked& k = r[i];
        const int from_rear = k.count - 1 - k.rank;
        const float side_shift = k.side == 1 ? 0.5f : 0.0f;
        float o = 0.0f;
        switch (pattern) {
            case GaitPattern::kTripod:
                o = 0.5f * float((k.rank + (k.side == 1 ? 1 : 0)) % 2);
                break;
            case GaitPattern::kTetrapod:
                o = float(((k.side == 1 ? 1 : 0) - k.rank % 3 + 3) % 3) / 3.0f;
                break;
            case GaitPattern::kRipple:
                o = -float(from_rear) / float(std::max(1, k.count)) + side_shift;
                break;
            case GaitPattern::kWave: {
                const int base = k.side == 0 ? 0 : k.side == 1 ? left : left + right;
                o = -float(base + from_rear) / float(std::max(1, total));
                break;
            }
            case GaitPattern::kMetachronal: {
                const int per_wave = k.count <= 6 ? std::max(1, k.count) : 6;
                o = -float(from_rear) / float(per_wave) + side_shift;
                break;
            }
            case GaitPattern::kExplicit: break;
        }
        out[i] = wrap01(o);
    }
}

float reachableSpeed(const CreatureDesc& creature, const GaitDesc& gait) {
    const GaitParams g = gaitParams(gait, legSpan(creature));
    return std::min(creature.limits.max_speed_mps,
                    kStrideSpeedFraction * g.stride_m * g.tempo_max_hz);
}

float gaitTempo(const GaitParams& g, float speed_mps) {
    const float s = std::isfinite(speed_mps) ? std::max(0.0f, speed_mps) : 0.0f;
    return std::clamp(s / std::max(1e-4f, g.stride_m), g.tempo_min_hz, g.tempo_max_hz);
}

float gaitDutyFactor(const GaitParams& g, float speed_mps, float top_speed_mps) {
    const float t = top_speed_mps > 0.0f && std::isfinite(speed_mps)
                        ? std::clamp(speed_mps / top_speed_mps, 0.0f, 1.0f)
                        : 0.0f;
    return g.duty_slow + (g.duty_fast - g.duty_slow) * t;
}

GaitParams blendGaitParams(const GaitParams& a, const GaitParams& b, float t) {
    t = std::clamp(t, 0.0f, 1.0f);
    auto l = [t](float x, float y) { return x + (y - x) * t; };
    GaitParams g;
    g.duty_slow = l(a.duty_slow, b.duty_slow);
    g.duty_fast = l(a.duty_fast, b.duty_fast);
    g.stride_m = l(a.stride_m, b.stride_m);
    g.step_height_m = l(a.step_height_m, b.step_height_m);
    g.tempo_min_hz = l(a.tempo_min_hz, b.tempo_min_hz);
    g.tempo_max_hz = l(a.tempo_max_hz, b.tempo_max_hz);
    g.feet_spacing = l(a.feet_spacing, b.feet_spacing);
    g.stand_speed_mps = l(a.stand_speed_mps, b.stand_speed_mps);
    return g;
}

float blendPhase(float from, float to, float t) {
    float d = wrap01(to - from);
    if (d > 0.5f) d -= 1.0f;
    return wrap01(from + d * std::clamp(t, 0.0f, 1.0f));
}

bool staticallySupported(std::span<const vec2> feet, const vec2& com, float margin_m) {
    if (feet.size() < 3) return false;
    // Convex hull (monotone chain) into a fixed buffer sized for the most feet a creature
    // may have; then the point's distance to every hull edge.
    constexpr size_t kMax = kMaxLegsPerCreature;
    vec2 pts[kMax];
    const size_t n = std::min(feet.size(), kMax);
    for (size_t i = 0; i < n; ++i) pts[i] = feet[i];
    std::sort(pts, pts + n,
              [](const vec2& a, const vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    vec2 hull[2 * kMax];
    size_t k = 0;
    auto cross = [](const vec2& o, const vec2& a, const vec2& b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    for (size_t i = 0; i < n; ++i) {
        while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0f) --k;
        hull[k++] = pts[i];
    }
    for (size_t i = n - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0f) --k;
        hull[k++] = pts[i];
    }
    if (k < 4) return false;  // degenerate (collinear) polygon: k counts the closing point
    for (size_t i = 0; i + 1 < k; ++i) {
        const vec2 e = hull[i + 1] - hull[i];
        const float len = glm::length(e);
        if (len < 1e-9f) continue;
        const float dist = cross(hull[i], hull[i + 1], com) / len;  // > 0 inside (CCW hull)
        if (dist < margin_m) return false;
    }
    return true;
}

}  // namespace tarsus::loco
