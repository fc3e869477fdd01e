#pragma once
// Hot helpers shared by the chain solvers (inline: they run per bone per iteration).

#include <algorithm>
#include <cmath>

#include "tarsus/ik/chain.h"

namespace tarsus::ik::detail {

/// The shortest rotation taking unit `from` to unit `to`, exact down to tiny angles
/// (core's rotationBetween snaps angles below ~5e-4 rad to identity).
inline quat shortestArc(const vec3& from, const vec3& to) {
    const float d = glm::dot(from, to);
    if (d <= -1.0f + 1e-6f) return glm::angleAxis(kPi, anyPerpendicular(from));
    const vec3 c = glm::cross(from, to);
    return glm::normalize(quat(1.0f + d, c.x, c.y, c.z));
}

/// Wraps an angle in (-3pi, 3pi) to (-pi, pi] without fmod.
inline float wrapPi(float a) {
    if (a > kPi) a -= kTwoPi;
    if (a <= -kPi) a += kTwoPi;
    return a;
}

/// atan2 by the polynomial of Abramowitz & Stegun 4.4.49 (|error| <= 1e-5 rad), for
/// limit tests in the per-bone loops where libm's atan2f dominates the cost.
/// (0, 0) gives 0. unit: radian, in [-pi, pi]
inline float fastAtan2(float y, float x) {
    const float ax = std::abs(x), ay = std::abs(y);
    const float hi = std::max(ax, ay), lo = std::min(ax, ay);
    if (!(hi > 0.0f)) return 0.0f;
    const float t = lo / hi, t2 = t * t;
    float a = t * (0.9998660f +
                   t2 * (-0.3302995f + t2 * (0.1801410f + t2 * (-0.0851330f + t2 * 0.0208351f))));
    if (ay > ax) a = 0.5f * kPi - a;
    if (x < 0.0f) a = kPi - a;
    return y < 0.0f ? -a : a;
}

/// Signed angle from a to b about `axis` (fast form of core's signedAngle). unit: radian
inline float fastSignedAngle(const vec3& a, const vec3& b, const vec3& axis) {
    return fastAtan2(glm::dot(glm::cross(a, b), axis), glm::dot(a, b));
}

/// v / |v|, or `fallback` when |v| is tiny (inline twin of core's safeNormalize).
inline vec3 normalizeOr(const vec3& v, const vec3& fallback) {
    const float l2 = glm::dot(v, v);
    if (!(l2 > 1e-18f) || !std::isfinite(l2)) return fallback;
    return v * (1.0f / std::sqrt(l2));
}

/// normalizeOr whose fallback is computed only when it is used (a rotation, say).
template <class Fallback>
inline vec3 normalizeOrElse(const vec3& v, Fallback fallback) {
    const float l2 = glm::dot(v, v);
    if (!(l2 > 1e-18f) || !std::isfinite(l2)) return fallback();
    return v * (1.0f / std::sqrt(l2));
}

inline bool hasTwistLimit(const JointConstraint& c) {
    return c.type != ConstraintType::kHinge &&
           (c.twist_min_rad > -kPi + 1e-6f || c.twist_max_rad < kPi - 1e-6f);
}

/// Twist of a local rotation about its bone axis (+Y), relative to the shortest swing.
inline float twistAngle(const quat& q) {
    const float s = q.w < 0.0f ? -1.0f : 1.0f;
    return wrapPi(2.0f * std::atan2(s * q.y, s * q.w));
}

inline vec3 rotateAbout(const vec3& v, const vec3& axis, float c, float s) {
    return v * c + glm::cross(axis, v) * s + axis * (glm::dot(axis, v) * (1.0f - c));
}

inline vec3 constrainDir(const JointConstraint& c, const vec3& dir, const vec3& prev) {
    switch (c.type) {
        case ConstraintType::kNone: return dir;
        case ConstraintType::kHinge: {
            vec3 p = dir - c.axis_ps * glm::dot(dir, c.axis_ps);
            float len2 = glm::dot(p, p);
            if (len2 < 1e-12f) {
                p = prev - c.axis_ps * glm::dot(prev, c.axis_ps);
                len2 = glm::dot(p, p);
                if (len2 < 1e-12f) {
                    p = c.ref_ps;
                    len2 = 1.0f;
                }
            }
            const vec3 b = glm::cross(c.axis_ps, c.ref_ps);
            const float a = fastAtan2(glm::dot(p, b), glm::dot(p, c.ref_ps));
            if (a >= c.min_rad && a <= c.max_rad) return p / std::sqrt(len2);
            // Outside: the nearer limit, measured around the circle.
            const float to_min = std::abs(wrapPi(a - c.min_rad));
            const float to_max = std::abs(wrapPi(a - c.max_rad));
            const float lim = to_min <= to_max ? c.min_rad : c.max_rad;
            return c.ref_ps * std::cos(lim) + b * std::sin(lim);
        }
        case ConstraintType::kCone: {
            if (c.half_angle_rad >= kPi) return dir;
            const float d = glm::dot(dir, c.axis_ps);
            const float ch = std::cos(c.half_angle_rad);
            if (d >= ch) return dir;
            const vec3 u = safeNormalize(dir - c.axis_ps * d, c.ref_ps);
            return c.axis_ps * ch + u * std::sin(c.half_angle_rad);
        }
        case ConstraintType::kEllipticalCone: {
            // Radial projection in the swing (log-map) plane: the swing vector
            // phi * (cos psi, sin psi) must lie inside the ellipse (a, b).
            const vec3 b = glm::cross(c.axis_ps, c.ref_ps);
            const float x = glm::dot(dir, c.ref_ps), y = glm::dot(dir, b);
            const float r = std::sqrt(x * x + y * y);
            const float z = glm::dot(dir, c.axis_ps);
            const float ha = std::max(c.half_angle_rad, 1e-7f);
            const float hb = std::max(c.half_angle_b_rad, 1e-7f);
            if (r < 1e-7f) {
                if (z > 0.0f) return dir;
                if (std::min(ha, hb) >= kPi) return dir;
                // Antiparallel: go to the boundary toward ref.
                return c.axis_ps * std::cos(ha) + c.ref_ps * std::sin(ha);
            }
            const float phi = std::atan2(r, z);
            const float ex = x / r / ha, ey = y / r / hb;
            const float boundary = 1.0f / std::sqrt(ex * ex + ey * ey);
            if (phi <= boundary) return dir;
            const vec3 u = (c.ref_ps * x + b * y) / r;
            return c.axis_ps * std::cos(boundary) + u * std::sin(boundary);
        }
    }
    return dir;
}

inline quat clampTwist(const JointConstraint& c, const quat& q) {
    const float t = twistAngle(q);
    if (t >= c.twist_min_rad && t <= c.twist_max_rad) return q;
    const float tc = std::clamp(t, c.twist_min_rad, c.twist_max_rad);
    const quat swing = q * glm::angleAxis(-t, kBoneAxis_ls);
    return glm::normalize(swing * glm::angleAxis(tc, kBoneAxis_ls));
}

/// Shortest rotation from the old bone direction to the new one (both in parent space),
/// applied to the old local rotation; hinges rotate about their axis only.
inline quat recoverLocal(const JointConstraint* c, const quat& old_local, const vec3& new_dir) {
    const vec3 old_dir = old_local * kBoneAxis_ls;
    if (c && c->type == ConstraintType::kHinge) {
        // Both directions are normal to the axis: the shortest arc turns about it.
        const quat r = glm::dot(old_dir, new_dir) <= -1.0f + 1e-6f
                           ? quat(0.0f, c->axis_ps.x, c->axis_ps.y, c->axis_ps.z)
                           : shortestArc(old_dir, new_dir);
        return glm::normalize(r * old_local);
    }
    quat q = glm::normalize(shortestArc(old_dir, new_dir) * old_local);
    // Near-opposite directions lose precision in the half-angle form: refine once.
    if (glm::dot(old_dir, new_dir) < -0.9f)
        q = glm::normalize(shortestArc(q * kBoneAxis_ls, new_dir) * q);
    if (c && hasTwistLimit(*c)) q = clampTwist(*c, q);
    return q;
}

/// Hinge angle of a child direction (in the child's parent space, i.e. this bone's
/// local frame) and how far it is outside the hinge range. unit: radian
inline float hingeViolation(const JointConstraint& h, const vec3& dir_ls) {
    const vec3 b = glm::cross(h.axis_ps, h.ref_ps);
    const float a = fastAtan2(glm::dot(dir_ls, b), glm::dot(dir_ls, h.ref_ps));
    if (a >= h.min_rad && a <= h.max_rad) return 0.0f;
    return std::min(std::abs(wrapPi(a - h.min_rad)), std::abs(wrapPi(a - h.max_rad)));
}

/// Twists `local` (a non-hinge bone, parent space) about its own axis so that the
/// child hinge `h` can point along `want_ps` (parent space): the child's axis must
/// become normal to both this bone and the wanted direction. Of the two such twists,
/// the one whose hinge angle is in range wins, then the smaller. Exact when the hinge
/// axis is normal to this bone (the usual case); the bone's twist limits apply.
inline quat twistTowardHinge(const JointConstraint& self, const JointConstraint& h,
                             const quat& local, const vec3& want_ps) {
    const vec3 d = local * kBoneAxis_ls;
    const vec3 w = glm::normalize(want_ps);
    const vec3 a = local * h.axis_ps;
    if (std::abs(glm::dot(a, w)) < 1e-5f) return local;  // already in the hinge plane
    const vec3 a_p = a - d * glm::dot(a, d);
    const vec3 n = glm::cross(d, w);
    const float ap2 = glm::dot(a_p, a_p), n2 = glm::dot(n, n);
    if (ap2 < 1e-8f || n2 < 1e-10f) return local;
    const vec3 a_u = a_p / std::sqrt(ap2), n_u = n / std::sqrt(n2);
    quat best = local;
    float best_cost = 1e30f;
    for (float sign : {1.0f, -1.0f}) {
        const vec3 goal = n_u * sign;
        const quat r = glm::dot(a_u, goal) <= -1.0f + 1e-6f ? quat(0.0f, d.x, d.y, d.z)
                                                            : shortestArc(a_u, goal);
        const quat q = glm::normalize(r * local);
        const float cost =
            hingeViolation(h, glm::conjugate(q) * w) * 10.0f + (1.0f - std::abs(r.w));
        if (cost < best_cost) {
            best_cost = cost;
            best = q;
        }
    }
    return hasTwistLimit(self) ? clampTwist(self, best) : best;
}

/// Root-to-tip pass keeping lengths: each joint is placed along the direction to its
/// current position. With frames, directions are projected into the constraints (if
/// any) and every bone frame is recovered. `place_joints` false (unconstrained chains
/// only) recovers the frames and leaves the joints bitwise as they are.
inline void forwardPass(const ChainView& ch, vec3 fallback_dir, bool place_joints = true) {
    const size_t n = ch.lengths_m.size();
    vec3* j = ch.joints_ws.data();
    const float* len = ch.lengths_m.data();
    if (ch.frames_ws.empty()) {
        for (size_t i = 0; i < n; ++i) {
            const vec3 d = normalizeOr(j[i + 1] - j[i], fallback_dir);
            j[i + 1] = j[i] + d * len[i];
            fallback_dir = d;
        }
        return;
    }
    const JointConstraint* cs = ch.constraints.empty() ? nullptr : ch.constraints.data();
    quat* f = ch.frames_ws.data();
    quat parent_old = ch.root_frame_ws;
    quat parent_new = ch.root_frame_ws;
    for (size_t i = 0; i < n; ++i) {
        const quat old_frame = f[i];
        const quat old_local = glm::conjugate(parent_old) * old_frame;
        const vec3 old_dir_ps = old_local * kBoneAxis_ls;
        const quat inv_parent = glm::conjugate(parent_new);
        const vec3 d_ws = normalizeOr(j[i + 1] - j[i], parent_new * old_dir_ps);
        vec3 d_ps = inv_parent * d_ws;
        const JointConstraint* c = cs ? cs + i : nullptr;
        if (c) d_ps = constrainDir(*c, d_ps, old_dir_ps);
        quat local = recoverLocal(c, old_local, d_ps);
        if (cs && i + 1 < n && cs[i + 1].type == ConstraintType::kHinge &&
            cs[i].type != ConstraintType::kHinge) {
            // Look-ahead twist: turn this bone about itself so that the child's hinge
            // plane contains the child's wanted direction (within the twist limits).
            const vec3 next = j[i] + (parent_new * d_ps) * len[i];
            const vec3 want_ws = j[i + 2] - next;
            if (glm::dot(want_ws, want_ws) > 1e-14f)
                local = twistTowardHinge(cs[i], cs[i + 1], local, inv_parent * want_ws);
        }
        f[i] = glm::normalize(parent_new * local);
        if (place_joints) j[i + 1] = j[i] + (f[i] * kBoneAxis_ls) * len[i];
        parent_old = old_frame;
        parent_new = f[i];
    }
}

/// Tip-to-root pass of constrained FABRIK: the end effector is pinned to the target and
/// each joint is placed toward its old position, with the limits of the joint below it
/// applied in reverse (a hinge's axis in world space is known from the child's frame,
/// which only turned about that axis; cones about the parent's +Y are symmetric). The
/// frames this pass implies are rolled in locals only: frames_ws keeps the old frames,
/// which the forward pass needs for rotation recovery.
inline void backwardPassConstrained(const ChainView& ch, const vec3& target, const vec3& back_dir) {
    const size_t n = ch.lengths_m.size();
    vec3* j = ch.joints_ws.data();
    const float* len = ch.lengths_m.data();
    const JointConstraint* cs = ch.constraints.data();
    const quat* f = ch.frames_ws.data();
    j[n] = target;
    quat next_new{1, 0, 0, 0};  // new world frame of bone i+1
    for (size_t i = n; i-- > 1;) {
        // d points from joint i+1 back to joint i (the reverse of bone i).
        vec3 d = normalizeOr(j[i] - j[i + 1], i + 1 < n ? -(next_new * kBoneAxis_ls) : back_dir);
        quat self_new;
        if (i + 1 < n && cs[i + 1].type == ConstraintType::kHinge) {
            const JointConstraint& h = cs[i + 1];
            const vec3 a_ws = next_new * h.axis_ps;
            const vec3 dn = next_new * kBoneAxis_ls;
            // Bone i's direction b = -d must lie normal to the axis, with the child at
            // hinge angle theta in range: angle(b -> dn) about the axis = theta + phi,
            // phi = angle(+Y -> ref) of the hinge (0 for the usual ref = +Y).
            vec3 b = -d - a_ws * glm::dot(-d, a_ws);
            if (glm::dot(b, b) < 1e-12f) b = dn;
            b = glm::normalize(b);
            const bool straight_ref = glm::distance(h.ref_ps, kBoneAxis_ls) < 1e-6f;
            const float phi = straight_ref ? 0.0f : signedAngle(kBoneAxis_ls, h.ref_ps, h.axis_ps);
            const float theta = wrapPi(fastSignedAngle(b, dn, a_ws) - phi);
            if (theta < h.min_rad || theta > h.max_rad) {
                const float to_min = std::abs(wrapPi(theta - h.min_rad));
                const float to_max = std::abs(wrapPi(theta - h.max_rad));
                const float lim = (to_min <= to_max ? h.min_rad : h.max_rad) + phi;
                b = rotateAbout(dn, a_ws, std::cos(-lim), std::sin(-lim));
            }
            d = -b;
            const vec3 old_dir = f[i] * kBoneAxis_ls;
            self_new = glm::normalize(shortestArc(old_dir, b) * f[i]);
        } else {
            if (i + 1 < n && cs[i + 1].type == ConstraintType::kCone &&
                glm::distance(cs[i + 1].axis_ps, kBoneAxis_ls) < 1e-3f) {
                // Symmetric cone about the straight continuation.
                const vec3 dn = next_new * kBoneAxis_ls;
                const JointConstraint sym = JointConstraint::cone(dn, cs[i + 1].half_angle_rad);
                d = -constrainDir(sym, -d, dn);
            }
            const vec3 old_dir = f[i] * kBoneAxis_ls;
            self_new = glm::normalize(shortestArc(old_dir, -d) * f[i]);
        }
        j[i] = j[i + 1] + d * len[i];
        next_new = self_new;
    }
}

/// Rotates every interior joint about the line through its neighbours so that it lies
/// on the side of the pole. Keeps bone lengths and the end effector.
inline void applyPole(const ChainView& ch) {
    vec3* j = ch.joints_ws.data();
    const size_t n = ch.lengths_m.size();
    // Tip first, so that the first knee is placed last, against its final neighbours.
    for (size_t i = n - 1; i >= 1; --i) {
        const vec3 a = j[i - 1];
        const vec3 line = j[i + 1] - a;
        const float line_len = glm::length(line);
        if (line_len < 1e-7f) continue;
        const vec3 axis = line / line_len;
        const vec3 v = j[i] - a;
        const float along = glm::dot(v, axis);
        const vec3 vp = v - axis * along;
        const vec3 pp = projectOnPlane(ch.pole_ws - a, axis);
        const float vp_len = glm::length(vp), pp_len = glm::length(pp);
        if (vp_len < 1e-7f || pp_len < 1e-7f) continue;
        j[i] = a + axis * along + pp * (vp_len / pp_len);
    }
}

/// Moves the interior joints onto the plane through root, target and pole (lengths
/// are restored by the FABRIK passes that follow, which keep a planar chain planar).
/// For chains of parallel hinges, whose bend plane must hold the whole chain.
inline void planarize(const ChainView& ch, const vec3& target) {
    vec3* j = ch.joints_ws.data();
    const vec3 nrm = glm::cross(target - j[0], ch.pole_ws - j[0]);
    const float l2 = glm::dot(nrm, nrm);
    if (!(l2 > 1e-14f)) return;
    const vec3 u = nrm / std::sqrt(l2);
    for (size_t i = 1; i < ch.lengths_m.size(); ++i) j[i] -= u * glm::dot(j[i] - j[0], u);
}

/// Fallback direction root → target (or the root frame's +Y when they coincide).
inline vec3 reachDirection(const ChainView& ch, const vec3& target) {
    return normalizeOr(target - ch.joints_ws[0], ch.root_frame_ws * kBoneAxis_ls);
}

/// Re-places joints whose bone length is off (coincident joints, stale input) along
/// their current direction, so every solver starts from a pose with exact lengths;
/// a constrained chain is also projected into its limits. O(N) check, no sqrt.
inline void ensureLengths(const ChainView& ch, const vec3& reach_dir) {
    const size_t n = ch.lengths_m.size();
    const vec3* j = ch.joints_ws.data();
    bool ok = true;
    for (size_t i = 0; i < n && ok; ++i) {
        const vec3 b = j[i + 1] - j[i];
        const float l2 = ch.lengths_m[i] * ch.lengths_m[i];
        ok = std::abs(glm::dot(b, b) - l2) <= 1e-6f * std::max(l2, 1e-4f);
    }
    if (ok) return;
    if (!ch.constraints.empty()) {
        forwardPass(ch, reach_dir);
    } else {
        ChainView positions = ch;
        positions.frames_ws = {};
        forwardPass(positions, reach_dir);
    }
}

/// ensureLengths for a tree (parents first): children whose bone length is off are
/// re-placed along their current direction (coincident ones straight up, +Y).
inline void ensureTreeLengths(vec3* p, const int32_t* parent, const float* len, size_t m) {
    for (size_t k = 1; k < m; ++k) {
        const size_t pk = size_t(parent[k]);
        const vec3 b = p[k] - p[pk];
        const float l2 = len[k] * len[k];
        if (std::abs(glm::dot(b, b) - l2) <= 1e-6f * std::max(l2, 1e-4f)) continue;
        p[k] = p[pk] + normalizeOr(b, vec3(0, 1, 0)) * len[k];
    }
}

/// The closed-form answer for an unconstrained chain and a target beyond reach: a
/// straight chain toward it (frames recovered, if any).
inline void stretchToward(const ChainView& ch, const vec3& reach_dir) {
    const size_t n = ch.lengths_m.size();
    vec3* j = ch.joints_ws.data();
    for (size_t i = 0; i < n; ++i) j[i + 1] = j[i] + reach_dir * ch.lengths_m[i];
    if (!ch.frames_ws.empty()) forwardPass(ch, reach_dir, false);
}

/// The closed-form finish of a positions-only solve, for targets FABRIK approaches only
/// linearly (near full extension): the path p[idx[0]] .. p[idx[cnt-1]] is cut at the
/// joint whose two rigid parts are nearest in span, and the triangle base – cut – target
/// is solved by the law of cosines in the plane of the current bend; both parts turn
/// rigidly, so bone lengths stay exact. Returns false (nothing moved) when the target is
/// outside the two parts' range [|a - b|, a + b]. idx[0] stays.
inline bool finishTwoPart(vec3* p, const int32_t* idx, size_t cnt, const vec3& target) {
    if (cnt < 3) return false;
    const vec3 base = p[idx[0]];
    const vec3 to_t = target - base;
    const float d = glm::length(to_t);
    if (!(d > 1e-9f)) return false;
    const vec3 end0 = p[idx[cnt - 1]];
    size_t cut = 0;
    float best = 1e30f, a = 0.0f, b = 0.0f;
    for (size_t c = 1; c + 1 < cnt; ++c) {
        const float ac = glm::distance(p[idx[c]], base), bc = glm::distance(end0, p[idx[c]]);
        if (d > ac + bc || d < std::abs(ac - bc)) continue;
        const float gap = std::abs(ac - bc);
        if (gap < best) {
            best = gap;
            cut = c;
            a = ac;
            b = bc;
        }
    }
    if (cut == 0 || !(a > 1e-9f) || !(b > 1e-9f)) return false;
    const vec3 u = to_t / d;
    const vec3 v = normalizeOr(projectOnPlane(p[idx[cut]] - base, u),
                               normalizeOr(projectOnPlane(end0 - base, u), anyPerpendicular(u)));
    const float cos_a = std::clamp((a * a + d * d - b * b) / (2.0f * a * d), -1.0f, 1.0f);
    const float sin_a = std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a));
    const vec3 want = u * cos_a + v * sin_a;
    const vec3 from1 = normalizeOr(p[idx[cut]] - base, u);
    quat r1 = shortestArc(from1, want);
    // Near-opposite directions lose precision in the half-angle form: refine once.
    r1 = glm::normalize(shortestArc(r1 * from1, want) * r1);
    for (size_t c = 1; c < cnt; ++c) p[idx[c]] = base + r1 * (p[idx[c]] - base);
    // The second part turns about where the cut actually is (rigid: lengths stay exact).
    const vec3 knee = p[idx[cut]];
    const vec3 from = normalizeOr(p[idx[cnt - 1]] - knee, u);
    const vec3 want2 = normalizeOr(target - knee, from);
    quat r2 = shortestArc(from, want2);
    r2 = glm::normalize(shortestArc(r2 * from, want2) * r2);
    for (size_t c = cut + 1; c < cnt; ++c) p[idx[c]] = knee + r2 * (p[idx[c]] - knee);
    return true;
}

inline SolveStatus finalStatus(float error, float tolerance, float dist, float total) {
    if (error <= tolerance) return SolveStatus::kReached;
    if (dist > total - tolerance) return SolveStatus::kUnreachable;
    return SolveStatus::kIterationLimit;
}

}  // namespace tarsus::ik::detail
