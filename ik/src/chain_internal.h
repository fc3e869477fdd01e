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

inline bool hasTwistLimit(const JointConstraint& c) {
    return c.type != ConstraintType::kHinge &&
           (c.twist_min_rad > -kPi + 1e-6f || c.twist_max_rad < kPi - 1e-6f);
}

/// Twist of a local rotation about its bone axis (+Y), relative to the shortest swing.
inline float twistAngle(const quat& q) {
    const float s = q.w < 0.0f ? -1.0f : 1.0f;
    return wrapAngle(2.0f * std::atan2(s * q.y, s * q.w));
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
            const float a = std::atan2(glm::dot(p, b), glm::dot(p, c.ref_ps));
            if (a >= c.min_rad && a <= c.max_rad) return p / std::sqrt(len2);
            // Outside: the nearer limit, measured around the circle.
            const float to_min = std::abs(wrapAngle(a - c.min_rad));
            const float to_max = std::abs(wrapAngle(a - c.max_rad));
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
        const float a = signedAngle(old_dir, new_dir, c->axis_ps);
        return glm::normalize(glm::angleAxis(a, c->axis_ps) * old_local);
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
    const float a = std::atan2(glm::dot(dir_ls, b), glm::dot(dir_ls, h.ref_ps));
    if (a >= h.min_rad && a <= h.max_rad) return 0.0f;
    return std::min(std::abs(wrapAngle(a - h.min_rad)), std::abs(wrapAngle(a - h.max_rad)));
}

/// Twists `local` (a non-hinge bone, parent space) about its own axis so that the
/// child hinge `h` can point along `want_ps` (parent space), preferring the solution
/// inside the hinge range, then the smaller twist; the bone's twist limits apply.
inline quat twistTowardHinge(const JointConstraint& self, const JointConstraint& h,
                             const quat& local, const vec3& want_ps) {
    const vec3 d = local * kBoneAxis_ls;
    const vec3 w = glm::normalize(want_ps);
    const vec3 a = local * h.axis_ps;
    const vec3 a_p = a - d * glm::dot(a, d);
    const vec3 w_p = w - d * glm::dot(w, d);
    const float ap = glm::length(a_p), wp = glm::length(w_p);
    if (ap < 1e-4f || wp < 1e-4f) return local;
    const float k = -glm::dot(a, d) * glm::dot(w, d) / (ap * wp);
    if (std::abs(k) > 1.0f) return local;
    const float beta = signedAngle(a_p / ap, w_p / wp, d);
    const float spread = std::acos(k);
    float best_tau = 0.0f, best_cost = 1e30f;
    for (float tau : {wrapAngle(beta - spread), wrapAngle(beta + spread)}) {
        const quat q = glm::angleAxis(tau, d) * local;
        const float cost = hingeViolation(h, glm::conjugate(q) * w) * 10.0f + std::abs(tau);
        if (cost < best_cost) {
            best_cost = cost;
            best_tau = tau;
        }
    }
    const quat q = glm::normalize(glm::angleAxis(best_tau, d) * local);
    return hasTwistLimit(self) ? clampTwist(self, q) : q;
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
            const vec3 d = safeNormalize(j[i + 1] - j[i], fallback_dir);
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
        const vec3 d_ws = safeNormalize(j[i + 1] - j[i], parent_new * old_dir_ps);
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
        vec3 d = safeNormalize(j[i] - j[i + 1], i + 1 < n ? -(next_new * kBoneAxis_ls) : back_dir);
        quat self_new;
        if (i + 1 < n && cs[i + 1].type == ConstraintType::kHinge) {
            const JointConstraint& h = cs[i + 1];
            const vec3 a_ws = next_new * h.axis_ps;
            const vec3 dn = next_new * kBoneAxis_ls;
            const float phi = signedAngle(kBoneAxis_ls, h.ref_ps, h.axis_ps);
            vec3 p = -d - a_ws * glm::dot(-d, a_ws);
            if (glm::dot(p, p) < 1e-12f) p = dn;
            const float alpha = signedAngle(glm::normalize(p), dn, a_ws);
            float theta = wrapAngle(alpha - phi);
            if (theta < h.min_rad || theta > h.max_rad) {
                const float to_min = std::abs(wrapAngle(theta - h.min_rad));
                const float to_max = std::abs(wrapAngle(theta - h.max_rad));
                theta = to_min <= to_max ? h.min_rad : h.max_rad;
            }
            const float c = std::cos(-(theta + phi)), s = std::sin(-(theta + phi));
            d = -rotateAbout(dn, a_ws, c, s);
            // The parent frame that makes bone i+1 a pure hinge rotation of angle theta.
            const quat old_local = glm::conjugate(f[i]) * f[i + 1];
            const float old_theta = signedAngle(h.ref_ps, old_local * kBoneAxis_ls, h.axis_ps);
            const quat new_local = glm::angleAxis(theta - old_theta, h.axis_ps) * old_local;
            self_new = glm::normalize(next_new * glm::conjugate(new_local));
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

/// Fallback direction root → target (or the root frame's +Y when they coincide).
inline vec3 reachDirection(const ChainView& ch, const vec3& target) {
    return safeNormalize(target - ch.joints_ws[0], ch.root_frame_ws * kBoneAxis_ls);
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
        p[k] = p[pk] + safeNormalize(b, vec3(0, 1, 0)) * len[k];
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

inline SolveStatus finalStatus(float error, float tolerance, float dist, float total) {
    if (error <= tolerance) return SolveStatus::kReached;
    if (dist > total - tolerance) return SolveStatus::kUnreachable;
    return SolveStatus::kIterationLimit;
}

}  // namespace tarsus::ik::detail
