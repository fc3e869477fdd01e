#include "tarsus/locomotion/leg_ik.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace tarsus::loco {

quat legFrame(const LegDesc& leg) {
    const vec3 d = leg.rest_foot_bs - leg.hip_bs;
    const float side = leg.side == Side::kLeft ? -1.0f : 1.0f;
    vec3 out = safeNormalize(vec3(d.x, 0.0f, d.z), vec3(side, 0.0f, 0.0f));
    const vec3 y(0.0f, 1.0f, 0.0f);
    const vec3 z = glm::cross(out, y);
    return glm::normalize(glm::quat_cast(mat3(out, y, z)));
}

void legRestPose(const LegDesc& leg, std::span<vec3> joints, std::span<quat> frames) {
    const size_t n = leg.segments.size();
    if (joints.size() != n + 1 || frames.size() != n) return;
    const quat lf = legFrame(leg);
    const vec3 out = lf * vec3(1, 0, 0), up(0, 1, 0);
    // The pole in the leg's vertical plane (x outward, y up): knees up and out.
    vec3 hint = leg.bend_hint_bs;
    hint = out * glm::dot(hint, out) + up * glm::dot(hint, up);
    hint = safeNormalize(hint, up);
    if (glm::dot(hint, up) < 0.2f) hint = safeNormalize(hint + up * 0.5f, up);
    const float reach = legReach(leg);
    std::vector<float> lengths(n);
    for (size_t i = 0; i < n; ++i) lengths[i] = leg.segments[i].length_m;
    const vec3 a = leg.hip_bs, b = leg.rest_foot_bs;
    ik::FabrikSettings s;
    s.max_iterations = 200;
    s.tolerance_m = 1e-6f * std::max(1.0f, reach);
    s.min_progress_fraction = 0.0f;
    // With 3 segments or more the first one (the coxa) points outward and a little up,
    // so that swinging it about the body's up turns the whole leg plane (yaw); the rest
    // of the leg arches toward the hint to reach the rest foot. A coxa hinged about an
    // axis stays in its hinge's plane (a yaw hinge's coxa is level): the rest pose is
    // within the limits it is measured against.
    size_t first = 0;
    joints[0] = a;
    if (n >= 3) {
        vec3 coxa = safeNormalize(out * 0.94f + up * 0.34f, out);
        if (leg.segments[0].joint.kind == JointKind::kHinge) {
            const vec3 axis = safeNormalize(lf * leg.segments[0].joint.axis_lf, up);
            const vec3 in_plane = coxa - axis * glm::dot(coxa, axis);
            if (glm::length(in_plane) > 0.2f) coxa = glm::normalize(in_plane);
        }
        joints[1] = a + coxa * lengths[0];
        float rest_reach = 0.0f;
        for (size_t i = 1; i < n; ++i) rest_reach += lengths[i];
        if (glm::length(b - joints[1]) < 0.95f * rest_reach) first = 1;
    }
    // Initial guess: an arch bulging toward the hint.
    const vec3 a1 = joints[first];
    for (size_t i = first; i <= n; ++i) {
        const float t = float(i - first) / float(n - first);
        joints[i] = a1 + (b - a1) * t + hint * (0.5f * reach * std::sin(kPi * t));
    }
    ik::ChainView chain;
    chain.joints_ws = joints.subspan(first);
    chain.lengths_m = std::span<const float>(lengths).subspan(first);
    chain.root_frame_ws = lf;
    chain.pole_ws = a1 + (b - a1) * 0.5f + hint * reach;
    chain.use_pole = true;
    (void)ik::solveFabrik(s, chain, b);
    ik::initFrames(joints, lf, lf * vec3(0, 1, 0), frames);
}

void legConstraints(const LegDesc& leg, std::span<const quat> rest_frames,
                    std::span<ik::JointConstraint> out) {
    const size_t n = leg.segments.size();
    if (rest_frames.size() != n || out.size() != n) return;
    const quat lf = legFrame(leg);
    for (size_t i = 0; i < n; ++i) {
        const JointDesc& j = leg.segments[i].joint;
        const quat parent = i == 0 ? lf : rest_frames[i - 1];
        const quat to_ps = glm::conjugate(parent);
        const vec3 dir_ps =
            safeNormalize(to_ps * (rest_frames[i] * ik::kBoneAxis_ls), ik::kBoneAxis_ls);
        ik::JointConstraint c;
        if (j.kind == JointKind::kHinge) {
            const vec3 axis_ps = safeNormalize(to_ps * (lf * j.axis_lf), vec3(0, 0, 1));
            vec3 zero = projectOnPlane(dir_ps, axis_ps);
            if (glm::length(zero) < 0.2f) {
                // The bone lies along its own hinge axis at rest: limit it by a cone.
                c = ik::JointConstraint::cone(dir_ps,
                                              std::max(std::abs(j.min_rad), std::abs(j.max_rad)));
            } else {
                c = ik::JointConstraint::hinge(axis_ps, glm::normalize(zero), j.min_rad, j.max_rad);
            }
        } else if (j.kind == JointKind::kCone) {
            // x across the leg (horizontal swing: toward the leg frame's z), y along the pitch.
            const vec3 across_ps = to_ps * (lf * vec3(0, 0, 1));
            vec3 ref = projectOnPlane(across_ps, dir_ps);
            ref = safeNormalize(ref, anyPerpendicular(dir_ps));
            // Twist limits are relative to the rest twist (swing-twist decomposition of the
            // rest local rotation about the bone axis, as ik measures it).
            const quat local = glm::normalize(to_ps * rest_frames[i]);
            const quat swing = rotationBetween(ik::kBoneAxis_ls, dir_ps);
            const quat twist = glm::conjugate(swing) * local;
            const float rest_twist = wrapAngle(
                2.0f *
                std::atan2(glm::dot(vec3(twist.x, twist.y, twist.z), ik::kBoneAxis_ls), twist.w));
            const float lo = std::max(-kPi, rest_twist + j.twist_min_rad);
            const float hi = std::min(kPi, rest_twist + j.twist_max_rad);
            c = ik::JointConstraint::ellipticalCone(dir_ps, ref, j.cone_x_rad, j.cone_y_rad)
                    .withTwist(std::min(lo, hi), std::max(lo, hi));
        }
        out[i] = c;
    }
}

ik::SolveResult solveLegOnce(LegSolve kind, const ik::FabrikSettings& s, const ik::ChainView& chain,
                             const vec3& target) {
    if (kind == LegSolve::kTwoBone && chain.boneCount() == 2)
        return ik::solveTwoBone(chain, target);
    if (kind == LegSolve::kConstrained && !chain.constraints.empty())
        return ik::solveFabrik(s, chain, target);
    ik::ChainView free = chain;
    free.constraints = {};
    return ik::solveFabrik(s, free, target);
}

ik::SolveResult solveLeg(LegSolve kind, const ik::FabrikSettings& s, const ik::ChainView& chain,
                         const vec3& target, bool* fell_back) {
    if (fell_back) *fell_back = false;
    if (kind == LegSolve::kTwoBone && chain.boneCount() == 2)
        return ik::solveTwoBone(chain, target);
    ik::ChainView free = chain;
    free.constraints = {};
    if (kind != LegSolve::kConstrained || chain.constraints.empty())
        return ik::solveFabrik(s, free, target);
    // Constrained first, from the warm start. When the limits keep the foot off a target
    // the unconstrained solve reaches (constrained FABRIK can stall against hinge limits
    // far from the target), fall back to the unconstrained solve from the same warm start:
    // a planted foot must not slide.
    constexpr size_t kMax = 8;
    const size_t n = chain.boneCount();
    vec3 joints[kMax + 1];
    quat frames[kMax];
    const bool can_retry = n <= kMax && chain.frames_ws.size() == n;
    if (can_retry) {
        for (size_t i = 0; i <= n; ++i) joints[i] = chain.joints_ws[i];
        for (size_t i = 0; i < n; ++i) frames[i] = chain.frames_ws[i];
    }
    const ik::SolveResult r = ik::solveFabrik(s, chain, target);
    if (r.status == ik::SolveStatus::kReached || !can_retry) return r;
    if (fell_back) *fell_back = true;
    // Keep the constrained answer (restored below if the fallback does no better) and
    // restart from the warm start.
    vec3 solved_j[kMax + 1];
    quat solved_f[kMax];
    for (size_t i = 0; i <= n; ++i) {
        solved_j[i] = chain.joints_ws[i];
        chain.joints_ws[i] = joints[i];
    }
    for (size_t i = 0; i < n; ++i) {
        solved_f[i] = chain.frames_ws[i];
        chain.frames_ws[i] = frames[i];
    }
    ik::FabrikSettings more = s;
    more.max_iterations = std::max(30, s.max_iterations);
    ik::SolveResult u = ik::solveFabrik(more, free, target);
    if (u.error_m > r.error_m) {
        // The limits were not the reason: keep the constrained answer.
        for (size_t i = 0; i <= n; ++i) chain.joints_ws[i] = solved_j[i];
        for (size_t i = 0; i < n; ++i) chain.frames_ws[i] = solved_f[i];
        return r;
    }
    u.status = u.status == ik::SolveStatus::kReached ? ik::SolveStatus::kReached : u.status;
    return u;
}

float liftLegOutside(const ik::ChainView& chain, const vec3& target_ws, const vec3& up,
                     std::span<const vec4> planes, float tolerance_m, int iterations,
                     const vec3* last_dir) {
    const size_t nc = chain.boneCount();
    // With last_dir the last bone stands along it from the target and the rest of the
    // chain reaches its top.
    const size_t n = last_dir && nc >= 3 ? nc - 1 : nc;
    const vec3 target = n < nc ? target_ws + *last_dir * chain.lengths_m[nc - 1] : target_ws;
    vec3* j = chain.joints_ws.data();
    const float* len = chain.lengths_m.data();
    if (n < 2 || planes.size() != nc + 1 || chain.joints_ws.size() != nc + 1)
        return glm::length(j[nc] - target_ws);
    constexpr size_t kMax = 8;
    vec3 dir_old[kMax];
    const bool frames = chain.frames_ws.size() == nc && nc <= kMax;
    if (frames)
        for (size_t i = 0; i < nc; ++i) dir_old[i] = safeNormalize(j[i + 1] - j[i], up);
    // Place `k` at `len` from `from` along its current direction, then push it out of its
    // half-space along the plane's normal and put it back at `len` from `from` (lengths
    // stay exact; the constraint converges over the passes).
    auto place = [&](size_t k, const vec3& from, float l) {
        j[k] = from + safeNormalize(j[k] - from, up) * l;
        if (k == 0 || k == n) return;
        const vec3 nrm(planes[k]);
        const float below = planes[k].w - glm::dot(j[k], nrm);
        if (below > 0.0f) j[k] = from + safeNormalize(j[k] + nrm * below - from, up) * l;
    };
    const vec3 root = j[0];
    float err = glm::length(j[n] - target);
    for (int it = 0; it < iterations; ++it) {
        j[n] = target;
        for (size_t k = n; k-- > 1;) place(k, j[k + 1], len[k]);
        j[0] = root;
        for (size_t k = 1; k <= n; ++k) place(k, j[k - 1], len[k - 1]);
        err = glm::length(j[n] - target);
        bool outside = true;
        for (size_t k = 1; k < n; ++k)
            outside &= glm::dot(j[k], vec3(planes[k])) >= planes[k].w - tolerance_m;
        if (err <= tolerance_m && outside) break;
    }
    if (n < nc) {
        j[nc] = target_ws;
        err = glm::length(j[n] - target);
    }
    if (frames)
        for (size_t i = 0; i < nc; ++i) {
            const vec3 d = safeNormalize(j[i + 1] - j[i], dir_old[i]);
            chain.frames_ws[i] =
                glm::normalize(rotationBetween(dir_old[i], d) * chain.frames_ws[i]);
        }
    return err;
}

float liftLegAboveFloors(const ik::ChainView& chain, const vec3& target_ws, const vec3& up,
                         std::span<const float> floor_m, float tolerance_m, int iterations,
                         const vec3* last_dir) {
    constexpr size_t kMax = 8;
    const size_t nc = chain.boneCount();
    if (nc > kMax || floor_m.size() != nc + 1) return glm::length(chain.joints_ws[nc] - target_ws);
    vec4 planes[kMax + 1];
    for (size_t k = 0; k <= nc; ++k) planes[k] = vec4(up, floor_m[k]);
    return liftLegOutside(chain, target_ws, up, std::span<const vec4>(planes, nc + 1), tolerance_m,
                          iterations, last_dir);
}

}  // namespace tarsus::loco
