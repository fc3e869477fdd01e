#include "plausibility.h"

#include <algorithm>
#include <cmath>

namespace tarsus::loco::plaus {
namespace {

constexpr vec3 kUp_ls{0.0f, 1.0f, 0.0f};

bool hasTwistLimit(const ik::JointConstraint& c) {
    return c.type != ik::ConstraintType::kHinge &&
           (c.twist_min_rad > -kPi + 1e-6f || c.twist_max_rad < kPi - 1e-6f);
}

// Twist of a local rotation about its bone axis (+Y) relative to the shortest swing, in
// (-pi, pi]: the swing-twist decomposition ik measures its twist limits with.
float twistAngle(const quat& q) {
    const float s = q.w < 0.0f ? -1.0f : 1.0f;
    return wrapAngle(2.0f * std::atan2(s * q.y, s * q.w));
}

struct Box {
    vec3 lo{1e30f}, hi{-1e30f};
};

bool overlaps(const Box& a, const Box& b) {
    return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y &&
           a.lo.z <= b.hi.z && b.lo.z <= a.hi.z;
}

mat3 inverseShape(const Ellipsoid& e) {
    const mat3 r = glm::mat3_cast(glm::normalize(e.orientation_ws));
    const vec3 r2 = e.radii_m * e.radii_m;
    return r * mat3(vec3(r2.x, 0, 0), vec3(0, r2.y, 0), vec3(0, 0, r2.z)) * glm::transpose(r);
}

}  // namespace

namespace {

// The two parts of jointExcess, of a normalised local rotation, each on its own (the
// joint-limit pass measures only the part that failed its quick test).
float swingExcess(const ik::JointConstraint& c, const quat& q) {
    if (c.type == ik::ConstraintType::kNone) return 0.0f;
    const vec3 dir = q * kUp_ls;
    const vec3 allowed = ik::constrainDirection(c, dir, dir);
    return angleBetween(dir, allowed);
}

float twistExcess(const ik::JointConstraint& c, const quat& q) {
    if (!hasTwistLimit(c)) return 0.0f;
    // Around the circle: a range that ends at +pi (clamped there from a rest twist near
    // pi) goes on past -pi, which is where a twist a little beyond pi reads.
    const float t = twistAngle(q);
    if (t < c.twist_min_rad || t > c.twist_max_rad)
        return std::min(std::abs(wrapAngle(t - c.twist_min_rad)),
                        std::abs(wrapAngle(t - c.twist_max_rad)));
    return 0.0f;
}

}  // namespace

JointExcess jointExcess(const ik::JointConstraint& c, const quat& local_ls) {
    const quat q = glm::normalize(local_ls);
    return {swingExcess(c, q), twistExcess(c, q)};
}

LimitCheck makeLimitCheck(const ik::JointConstraint& c, float tol) {
    LimitCheck k;
    k.c = c;
    k.tolerance_rad = tol;
    switch (c.type) {
        case ik::ConstraintType::kNone: break;
        case ik::ConstraintType::kCone:
            k.cos_inside = std::cos(std::min(kPi, c.half_angle_rad + tol));
            break;
        case ik::ConstraintType::kEllipticalCone:
            k.cos_inside =
                std::cos(std::min(kPi, std::min(c.half_angle_rad, c.half_angle_b_rad) + tol));
            break;
        case ik::ConstraintType::kHinge: {
            k.cos_inside = std::sin(tol);
            const float mid = 0.5f * (c.min_rad + c.max_rad);
            const float half = 0.5f * (c.max_rad - c.min_rad) + tol;
            const vec3 b = glm::cross(c.axis_ps, c.ref_ps);
            k.mid_ps = c.ref_ps * std::cos(mid) + b * std::sin(mid);
            k.cos_range = half >= kPi ? -2.0f : std::cos(half);
            break;
        }
    }
    k.twist = hasTwistLimit(c);
    if (k.twist) {
        // The half twist angle is in [-pi/2, pi/2] and its sine grows with it.
        k.sin_lo = std::sin(std::max(-0.5f * kPi, 0.5f * (c.twist_min_rad - tol)));
        k.sin_hi = std::sin(std::min(0.5f * kPi, 0.5f * (c.twist_max_rad + tol)));
    }
    return k;
}

namespace {

// The quick tests: true when the bone's direction (twist) is within the check's tolerance
// of its limits.
bool swingPasses(const LimitCheck& k, const vec3& dir_ps) {
    const ik::JointConstraint& c = k.c;
    switch (c.type) {
        case ik::ConstraintType::kNone: return true;
        case ik::ConstraintType::kCone:
        case ik::ConstraintType::kEllipticalCone:
            return glm::dot(dir_ps, c.axis_ps) >= k.cos_inside;
        case ik::ConstraintType::kHinge: {
            const float off = glm::dot(dir_ps, c.axis_ps);
            if (std::abs(off) > k.cos_inside) return false;
            const vec3 p = dir_ps - c.axis_ps * off;
            return glm::dot(p, k.mid_ps) >= k.cos_range * std::sqrt(glm::dot(p, p));
        }
    }
    return true;
}

// Of a local rotation's w and y components (its twist about the bone), for a check with a
// twist limit.
bool twistPasses(const LimitCheck& k, float w, float y_part) {
    const float s = w < 0.0f ? -1.0f : 1.0f;
    const float r = std::sqrt(w * w + y_part * y_part);
    const float y = s * y_part;
    return r > 1e-12f && y >= k.sin_lo * r && y <= k.sin_hi * r;
}

// safeNormalize's rule, inline: v / |v|, or `fallback` when |v| is tiny or not finite.
inline vec3 unitOr(const vec3& v, const vec3& fallback) {
    const float len = glm::length(v);
    if (!(len > kEpsilonLength) || !std::isfinite(len)) return fallback;
    return v / len;
}

}  // namespace

void legJointExcess(std::span<const vec3> joints_ws, std::span<const quat> frames_ws,
                    const quat& root_frame_ws, std::span<const LimitCheck> checks,
                    std::span<JointExcess> out) {
    const size_t n = frames_ws.size();
    if (joints_ws.size() != n + 1 || checks.size() != n || out.size() != n) return;
    quat parent = root_frame_ws;
    for (size_t k = 0; k < n; ++k) {
        quat frame = frames_ws[k];
        // The frame's +Y (its rotation's second column).
        const vec3 y_old(2.0f * (frame.x * frame.y - frame.w * frame.z),
                         1.0f - 2.0f * (frame.x * frame.x + frame.z * frame.z),
                         2.0f * (frame.y * frame.z + frame.w * frame.x));
        const vec3 y_new = unitOr(joints_ws[k + 1] - joints_ws[k], y_old);
        if (glm::dot(y_old, y_new) < 1.0f - 1e-7f)
            frame = glm::normalize(rotationBetween(y_old, y_new) * frame);
        const quat inv = glm::conjugate(parent);
        const vec3 dir_ps = inv * y_new;
        const LimitCheck& check = checks[k];
        const bool swing = swingPasses(check, dir_ps);
        // Only a twist limit needs the local rotation when the direction passes: its w and
        // y components (glm's product, term for term).
        bool twist = true;
        if (check.twist)
            twist = twistPasses(
                check, inv.w * frame.w - inv.x * frame.x - inv.y * frame.y - inv.z * frame.z,
                inv.w * frame.y + inv.y * frame.w + inv.z * frame.x - inv.x * frame.z);
        if (swing && twist) {
            out[k] = {};
        } else {
            const quat q = glm::normalize(inv * frame);
            out[k] = {swing ? 0.0f : swingExcess(check.c, q),
                      twist ? 0.0f : twistExcess(check.c, q)};
        }
        parent = frame;
    }
}

float segmentDistance(const vec3& p1, const vec3& q1, const vec3& p2, const vec3& q2) {
    // Closest points of two segments: minimise |p1 + s d1 - (p2 + t d2)| over [0, 1]²,
    // clamping s, then t, then s again.
    const vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
    const float a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
    constexpr float kTiny = 1e-12f;
    float s = 0.0f, t = 0.0f;
    if (a <= kTiny && e <= kTiny) return glm::length(r);
    if (a <= kTiny) {
        t = std::clamp(f / e, 0.0f, 1.0f);
    } else {
        const float c = glm::dot(d1, r);
        if (e <= kTiny) {
            s = std::clamp(-c / a, 0.0f, 1.0f);
        } else {
            const float b = glm::dot(d1, d2), denom = a * e - b * b;
            s = denom > kTiny * a * e ? std::clamp((b * f - c * e) / denom, 0.0f, 1.0f) : 0.0f;
            t = (b * s + f) / e;
            if (t < 0.0f) {
                t = 0.0f;
                s = std::clamp(-c / a, 0.0f, 1.0f);
            } else if (t > 1.0f) {
                t = 1.0f;
                s = std::clamp((b - c) / a, 0.0f, 1.0f);
            }
        }
    }
    return glm::length((p1 + d1 * s) - (p2 + d2 * t));
}

size_t bonePairs(std::span<const vec3> rest_joints, std::span<const LegSpan> legs,
                 std::span<const float> radii_m, std::span<BonePair> out) {
    size_t count = 0;
    for (uint32_t la = 0; la < legs.size(); ++la)
        for (uint32_t lb = la + 1; lb < legs.size(); ++lb)
            for (uint32_t ka = 0; ka < legs[la].bone_count; ++ka)
                for (uint32_t kb = 0; kb < legs[lb].bone_count; ++kb) {
                    if (count < out.size()) {
                        const LegSpan& a = legs[la];
                        const LegSpan& b = legs[lb];
                        BonePair& p = out[count];
                        p.bone_a = a.bone_begin + ka;
                        p.bone_b = b.bone_begin + kb;
                        p.leg_a = la;
                        p.leg_b = lb;
                        const float d = segmentDistance(
                            rest_joints[a.joint_begin + ka], rest_joints[a.joint_begin + ka + 1],
                            rest_joints[b.joint_begin + kb], rest_joints[b.joint_begin + kb + 1]);
                        p.rest_depth_m = std::max(0.0f, radii_m[p.bone_a] + radii_m[p.bone_b] - d);
                    }
                    ++count;
                }
    return count;
}

LegContacts legLegContacts(std::span<const vec3> joints_ws, std::span<const LegSpan> legs,
                           std::span<const float> radii_m, std::span<const BonePair> pairs) {
    constexpr size_t kMaxLegs = 64, kMaxBones = 512;
    Box boxes[kMaxLegs];
    // Each bone's bounding sphere (centre, half its length plus its radius), by bone index.
    vec4 spheres[kMaxBones];
    const bool broad = legs.size() <= kMaxLegs && radii_m.size() <= kMaxBones;
    if (broad)
        for (size_t i = 0; i < legs.size(); ++i) {
            const LegSpan& l = legs[i];
            for (uint32_t k = 0; k < l.bone_count; ++k) {
                const vec3 a = joints_ws[l.joint_begin + k], b = joints_ws[l.joint_begin + k + 1];
                const float r = radii_m[l.bone_begin + k];
                spheres[l.bone_begin + k] = vec4(0.5f * (a + b), 0.5f * glm::length(b - a) + r);
                boxes[i].lo = glm::min(boxes[i].lo, glm::min(a, b) - r);
                boxes[i].hi = glm::max(boxes[i].hi, glm::max(a, b) + r);
            }
        }
    LegContacts out;
    // The pairs of two legs are contiguous (bonePairs' order): skip them together.
    for (size_t i = 0; i < pairs.size();) {
        const BonePair& first = pairs[i];
        const size_t group = std::max<size_t>(
            1, size_t(legs[first.leg_a].bone_count) * legs[first.leg_b].bone_count);
        if (broad && !overlaps(boxes[first.leg_a], boxes[first.leg_b])) {
            i += group;
            continue;
        }
        const size_t end = std::min(pairs.size(), i + group);
        for (; i < end; ++i) {
            const BonePair& p = pairs[i];
            if (broad) {
                const vec4 sa = spheres[p.bone_a], sb = spheres[p.bone_b];
                const vec3 d = vec3(sa) - vec3(sb);
                if (glm::dot(d, d) >= (sa.w + sb.w) * (sa.w + sb.w)) continue;
            }
            const LegSpan& a = legs[p.leg_a];
            const LegSpan& b = legs[p.leg_b];
            const uint32_t ja = a.joint_begin + (p.bone_a - a.bone_begin);
            const uint32_t jb = b.joint_begin + (p.bone_b - b.bone_begin);
            const float sum = radii_m[p.bone_a] + radii_m[p.bone_b];
            const float d =
                segmentDistance(joints_ws[ja], joints_ws[ja + 1], joints_ws[jb], joints_ws[jb + 1]);
            const float depth = sum - d - p.rest_depth_m;
            if (depth > kLegContactTolerance * sum) {
                ++out.pairs;
                out.depth_max_m = std::max(out.depth_max_m, depth);
            }
        }
    }
    return out;
}

FootOrder footOrder(std::span<const vec3> feet_ws, std::span<const vec3> forward_ws,
                    std::span<const FootPair> pairs) {
    FootOrder out;
    for (const FootPair& p : pairs) {
        if (p.front >= feet_ws.size() || p.back >= feet_ws.size() || p.front >= forward_ws.size())
            continue;
        const float ahead = glm::dot(feet_ws[p.front] - feet_ws[p.back], forward_ws[p.front]);
        const float behind = -ahead - p.tolerance_m;
        if (behind > 0.0f) {
            ++out.swaps;
            out.swap_max_m = std::max(out.swap_max_m, behind);
        }
    }
    return out;
}

BodyKinematics bodyKinematics(BodyHistory& h, const vec3& position_ws, const quat& orientation_ws,
                              const vec3& up_ws, float dt_s) {
    BodyKinematics k;
    const vec3 body_up = safeNormalize(orientation_ws * kUp_ls, up_ws);
    const float height = glm::dot(position_ws, up_ws);
    const float dt = std::max(dt_s, 1e-6f);
    if (h.frames >= 1) {
        k.has_rate = true;
        k.tilt_rate_radps = angleBetween(h.up_ws, body_up) / dt;
        k.height_jump_m = std::abs(height - h.height_m[0]);
    }
    if (h.frames >= 2) {
        k.has_accel = true;
        k.vertical_accel_mps2 = std::abs(height - 2.0f * h.height_m[0] + h.height_m[1]) / (dt * dt);
    }
    h.height_m[1] = h.height_m[0];
    h.height_m[0] = height;
    h.up_ws = body_up;
    h.frames = uint8_t(std::min(2, h.frames + 1));
    return k;
}

float ellipsoidLevel(const Ellipsoid& e, const vec3& p_ws) {
    const vec3 p_ls = glm::conjugate(e.orientation_ws) * (p_ws - e.center_ws);
    return glm::length(p_ls / glm::max(e.radii_m, vec3(1e-9f)));
}

float ellipsoidContactScale(const Ellipsoid& a, const Ellipsoid& b) {
    // F(l) = l (1 - l) r^T [(1 - l) A^-1 + l B^-1]^-1 r, with A^-1 = R diag(radii²) R^T,
    // is concave on [0, 1]; its maximum is the squared contact scale.
    const mat3 ia = inverseShape(a), ib = inverseShape(b);
    const vec3 r = b.center_ws - a.center_ws;
    auto f = [&](float l) {
        const mat3 c = ia * (1.0f - l) + ib * l;
        const float det = glm::determinant(c);
        if (!(std::abs(det) > 1e-30f)) return 0.0f;
        return l * (1.0f - l) * glm::dot(r, glm::inverse(c) * r);
    };
    constexpr float kInvPhi = 0.618034f;
    float lo = 0.0f, hi = 1.0f;
    float x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
    float f1 = f(x1), f2 = f(x2);
    while (hi - lo > 1e-4f) {
        if (f1 < f2) {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + kInvPhi * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - kInvPhi * (hi - lo);
            f1 = f(x1);
        }
    }
    return std::sqrt(std::max(0.0f, std::max(f1, f2)));
}

float depthFromScale(float scale, float distance_m) {
    if (!(scale < 1.0f)) return 0.0f;
    return distance_m * (1.0f / std::max(scale, 1e-3f) - 1.0f);
}

namespace {

float largestRadius(const Ellipsoid& e) {
    return std::max({e.radii_m.x, e.radii_m.y, e.radii_m.z});
}

// The bounding sphere of some ellipsoids (centre of the first, every part inside).
vec4 boundingSphere(std::span<const Ellipsoid> parts) {
    if (parts.empty()) return vec4(0.0f, 0.0f, 0.0f, -1.0f);
    const vec3 c = parts.front().center_ws;
    float r = 0.0f;
    for (const Ellipsoid& e : parts)
        r = std::max(r, glm::length(e.center_ws - c) + largestRadius(e));
    return vec4(c, r);
}

bool inSphere(const vec3& p, const vec4& s) {
    const vec3 d = p - vec3(s);
    return glm::dot(d, d) < s.w * s.w;
}

// Joints of `pose` inside the parts of `body`: the count and the deepest.
void jointsInside(const BodyPose& pose, std::span<const Ellipsoid> body, CreatureContacts& out) {
    const vec4 bound = boundingSphere(body);
    for (const vec3& p : pose.joints_ws) {
        if (!inSphere(p, bound)) continue;
        for (const Ellipsoid& e : body) {
            const float r = largestRadius(e);
            if (!inSphere(p, vec4(e.center_ws, r))) continue;
            const float level = ellipsoidLevel(e, p);
            if (level < 1.0f) {
                ++out.joints_inside;
                out.joint_depth_m = std::max(out.joint_depth_m,
                                             depthFromScale(level, glm::length(p - e.center_ws)));
                break;
            }
        }
    }
}

}  // namespace

CreatureContacts creatureContacts(const BodyPose& a, const BodyPose& b) {
    CreatureContacts out;
    for (const Ellipsoid& x : a.parts)
        for (const Ellipsoid& y : b.parts) {
            const float reach = largestRadius(x) + largestRadius(y);
            if (!inSphere(y.center_ws, vec4(x.center_ws, reach))) continue;
            const float s = ellipsoidContactScale(x, y);
            if (s < 1.0f) {
                out.body_overlap = true;
                out.body_depth_m = std::max(
                    out.body_depth_m, depthFromScale(s, glm::length(y.center_ws - x.center_ws)));
            }
        }
    jointsInside(a, b.parts, out);
    jointsInside(b, a.parts, out);
    const size_t na = std::min(a.feet_ws.size(), a.foot_radii_m.size());
    const size_t nb = std::min(b.feet_ws.size(), b.foot_radii_m.size());
    // Only feet near the other creature's feet at all (their bounding sphere) are paired.
    vec4 feet_b(0.0f, 0.0f, 0.0f, -1.0f);
    float rb = 0.0f;
    if (nb > 0) {
        feet_b = vec4(b.feet_ws[0], 0.0f);
        for (size_t j = 0; j < nb; ++j) {
            feet_b.w = std::max(feet_b.w, glm::length(b.feet_ws[j] - vec3(feet_b)));
            rb = std::max(rb, b.foot_radii_m[j]);
        }
    }
    for (size_t i = 0; i < na && !out.feet_touch; ++i) {
        if (!inSphere(a.feet_ws[i], vec4(vec3(feet_b), feet_b.w + rb + a.foot_radii_m[i])))
            continue;
        for (size_t j = 0; j < nb; ++j)
            if (inSphere(a.feet_ws[i], vec4(b.feet_ws[j], a.foot_radii_m[i] + b.foot_radii_m[j]))) {
                out.feet_touch = true;
                break;
            }
    }
    return out;
}

namespace {

uint64_t cellKey(int x, int y, int z) {
    auto u = [](int v) { return uint64_t(uint32_t(v + (1 << 20)) & 0x1FFFFFu); };
    return (u(x) << 42) | (u(y) << 21) | u(z);
}

}  // namespace

void SphereGrid::build(std::span<const vec4> spheres) {
    spheres_ = spheres;
    // A non-finite sphere (never expected) joins no pair: it is left out of the grid, so
    // the pairs need not test for it.
    auto finite = [](const vec4& v) { return isFinite(vec3(v)) && std::isfinite(v.w); };
    float rmax = 1e-3f;
    for (const vec4& b : spheres)
        if (finite(b)) rmax = std::max(rmax, b.w);
    const float cell_m = 2.0f * rmax;
    grid_.clear();
    for (size_t i = 0; i < spheres.size(); ++i) {
        const vec4& b = spheres[i];
        if (!finite(b)) continue;
        // floor(clamp(x / cell)) without a library call: within the clamp an int holds it.
        auto cell = [cell_m](float x) {
            const float t = std::clamp(x / cell_m, -1e6f, 1e6f);
            const int k = int(t);
            return float(k) > t ? k - 1 : k;
        };
        grid_.push_back({cellKey(cell(b.x), cell(b.y), cell(b.z)), uint32_t(i)});
    }
    std::sort(grid_.begin(), grid_.end());
    runs_.clear();
    const size_t n = grid_.size();
    for (size_t b = 0; b < n;) {
        size_t e = b + 1;
        while (e < n && grid_[e].first == grid_[b].first) ++e;
        runs_.push_back(Cell{grid_[b].first, uint32_t(b), uint32_t(e)});
        b = e;
    }
}

size_t SphereGrid::lowerBound(uint64_t key) const {
    return size_t(std::lower_bound(runs_.begin(), runs_.end(), key,
                                   [](const Cell& c, uint64_t k) { return c.key < k; }) -
                  runs_.begin());
}

size_t SphereGrid::bytes() const {
    return grid_.capacity() * sizeof(grid_[0]) + runs_.capacity() * sizeof(Cell);
}

}  // namespace tarsus::loco::plaus
