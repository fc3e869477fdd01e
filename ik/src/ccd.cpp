// Cyclic Coordinate Descent.
//
// Design note. CCD (Wang & Chen, "A combined optimization method for solving the
// inverse kinematics problem of mechanical manipulators", IEEE Trans. Robotics and
// Automation 7(4), 1991; popularised for games by Welman 1993 and Lander 1998) visits
// the joints from the tip to the root and rotates each one so that the line from the
// joint to the end effector points at the target. Every step is a rigid rotation of the
// sub-chain, so lengths are preserved and the limits of the descendants (expressed in
// their parents' frames) stay satisfied; only the rotated joint's own limit is checked:
// - hinge: the step is the signed angle between the projections of joint→effector and
//   joint→target on the plane normal to the axis, with the hinge angle clamped to range;
// - cone / elliptical cone / free: the shortest arc, then the bone direction is
//   projected into the limit (same projection as FABRIK) and the twist clamped.
// The step can be capped (max_angle_rad), the classic remedy for CCD's tip-first curl.
// Cost is O(N²) per sweep (each step moves the whole sub-chain).

#include "tarsus/ik/ccd.h"

#include "chain_internal.h"

namespace tarsus::ik {

namespace {

quat capAngle(const quat& q, float max_angle) {
    const float w = std::clamp(std::abs(q.w), 0.0f, 1.0f);
    const float angle = 2.0f * std::acos(w);
    if (angle <= max_angle) return q;
    const vec3 axis =
        safeNormalize(vec3(q.x, q.y, q.z) * (q.w < 0.0f ? -1.0f : 1.0f), vec3(0, 1, 0));
    return glm::angleAxis(max_angle, axis);
}

}  // namespace

SolveResult solveCcd(const CcdSettings& settings, const ChainView& chain, const vec3& target_ws) {
    if (!isFinite(target_ws) || settings.max_iterations < 1 || !(settings.tolerance_m > 0.0f) ||
        !isFinite(settings.tolerance_m) || !(settings.max_angle_rad > 0.0f) ||
        !(settings.min_progress_fraction >= 0.0f) || !isValid(chain))
        return {SolveStatus::kInvalidInput, 0, 0.0f};

    const size_t n = chain.lengths_m.size();
    vec3* j = chain.joints_ws.data();
    quat* f = chain.frames_ws.empty() ? nullptr : chain.frames_ws.data();
    const JointConstraint* cs = chain.constraints.empty() ? nullptr : chain.constraints.data();
    const float tol = settings.tolerance_m;
    const float total = chainLength(chain.lengths_m);
    const float dist = glm::distance(j[0], target_ws);

    const vec3 reach_dir = detail::reachDirection(chain, target_ws);
    detail::ensureLengths(chain, reach_dir);
    float error = glm::distance(j[n], target_ws);
    if (error <= tol) return {SolveStatus::kReached, 0, error};
    if (!cs && dist >= total - tol) {
        detail::stretchToward(chain, reach_dir);
        error = glm::distance(j[n], target_ws);
        return {detail::finalStatus(error, tol, dist, total), 1, error};
    }

    const float min_progress = settings.min_progress_fraction * tol;
    int it = 0;
    while (it < settings.max_iterations) {
        ++it;
        for (size_t i = n; i-- > 0;) {
            const vec3 pivot = j[i];
            const vec3 to_e = j[n] - pivot;
            const vec3 to_t = target_ws - pivot;
            if (glm::dot(to_e, to_e) < 1e-14f || glm::dot(to_t, to_t) < 1e-14f) continue;
            quat r;
            const JointConstraint* c = cs ? cs + i : nullptr;
            if (!f) {
                r = capAngle(detail::shortestArc(glm::normalize(to_e), glm::normalize(to_t)),
                             settings.max_angle_rad);
            } else {
                const quat parent = i == 0 ? chain.root_frame_ws : f[i - 1];
                const quat inv_parent = glm::conjugate(parent);
                if (c && c->type == ConstraintType::kHinge) {
                    const vec3 axis = parent * c->axis_ps;
                    const vec3 pe = projectOnPlane(to_e, axis), pt = projectOnPlane(to_t, axis);
                    if (glm::dot(pe, pe) < 1e-14f || glm::dot(pt, pt) < 1e-14f) continue;
                    float step = signedAngle(pe, pt, axis);
                    step = std::clamp(step, -settings.max_angle_rad, settings.max_angle_rad);
                    const vec3 dir_ps = inv_parent * (f[i] * kBoneAxis_ls);
                    const float cur = signedAngle(c->ref_ps, dir_ps, c->axis_ps);
                    const float next = std::clamp(cur + step, c->min_rad, c->max_rad);
                    r = glm::angleAxis(next - cur, axis);
                } else {
                    r = capAngle(detail::shortestArc(glm::normalize(to_e), glm::normalize(to_t)),
                                 settings.max_angle_rad);
                    if (c) {
                        quat local = inv_parent * (r * f[i]);
                        const vec3 d = local * kBoneAxis_ls;
                        const vec3 dc =
                            detail::constrainDir(*c, d, inv_parent * (f[i] * kBoneAxis_ls));
                        local = glm::normalize(detail::shortestArc(d, dc) * local);
                        if (detail::hasTwistLimit(*c)) local = detail::clampTwist(*c, local);
                        r = glm::normalize(parent * local * glm::conjugate(f[i]));
                    }
                }
                for (size_t k = i; k < n; ++k) f[k] = glm::normalize(r * f[k]);
            }
            for (size_t k = i + 1; k <= n; ++k) j[k] = pivot + r * (j[k] - pivot);
            // Re-place along the bones to keep lengths exact despite rounding.
            for (size_t k = i; k < n; ++k) {
                const vec3 dir =
                    f ? f[k] * kBoneAxis_ls : safeNormalize(j[k + 1] - j[k], vec3(0, 1, 0));
                j[k + 1] = j[k] + dir * chain.lengths_m[k];
            }
        }
        const float e = glm::distance(j[n], target_ws);
        const float gain = error - e;
        error = e;
        if (error <= tol || (gain >= 0.0f && gain < min_progress)) break;
    }
    return {detail::finalStatus(error, tol, dist, total), it, error};
}

}  // namespace tarsus::ik
