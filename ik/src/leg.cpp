// The leg handle: validation and classification once, the per-leg solve, frames on demand.
//
// Design note. buildLegModel checks the description once (lengths, constraint
// parameters, rest rotations) and decides whether the leg is planar: every bone after
// the first a hinge, the hinges' axes parallel in the rest pose (bone i's axis, carried
// through bone i-1's rest rotation, is bone i-1's axis), and the coxa in the bend plane
// for ball hips. It then precomputes what the planar solve needs as directions and
// cosines: each knee's range as an arc of relative angles in the plane (measured
// numerically on the rest pose, so the hinge's zero direction and the axis' sign are
// folded in), the hip's absolute arc, cone and twist limits as (cos, sin). Frames are
// not part of the per-frame solve: legFrames rebuilds them from the joints, the bend
// plane's normal and the rest pose (each knee by the shortest rotation about its hinge
// from its rest direction, which is what rotation recovery gives for a hinge).

#include "tarsus/ik/leg.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "chain_internal.h"
#include "fabrik_internal.h"
#include "leg_kernel.h"

namespace tarsus::ik {

const char* toString(LegShape shape) {
    switch (shape) {
        case LegShape::kBallHip: return "ball_hip";
        case LegShape::kYawHip: return "yaw_hip";
        case LegShape::kPitchHip: return "pitch_hip";
        case LegShape::kGeneral: return "general";
    }
    return "general";
}

namespace {

constexpr float kParallel = 0.9999f;  // |cos| between hinge axes that count as parallel

std::string bone(size_t i) { return "bones[" + std::to_string(i) + "]"; }

/// The arc of a hinge range [lo, hi] as seen through `dirAt` (the direction the bone
/// takes at hinge angle a), about `normal`, relative to `parent` (or absolute when
/// `absolute`): centre and ends.
template <class DirAt>
void hingeArc(float lo, float hi, float sigma, const vec3& parent, const vec3& normal, DirAt dirAt,
              float& cx, float& cy, float& cos_hw, float& lox, float& loy, float& hix, float& hiy) {
    const auto planeAngle = [&](float a) { return signedAngle(parent, dirAt(a), normal); };
    const float c = planeAngle(0.5f * (lo + hi));
    float l = planeAngle(lo), h = planeAngle(hi);
    if (sigma < 0.0f) std::swap(l, h);
    cx = std::cos(c);
    cy = std::sin(c);
    const float hw = 0.5f * (hi - lo);
    cos_hw = hw >= kPi - 1e-6f ? -2.0f : std::cos(hw);
    lox = std::cos(l);
    loy = std::sin(l);
    hix = std::cos(h);
    hiy = std::sin(h);
}

quat hingeAt(const JointConstraint& c, const quat& rest_local, float angle) {
    const float rest = signedAngle(c.ref_ps, rest_local * kBoneAxis_ls, c.axis_ps);
    return glm::normalize(glm::angleAxis(angle - rest, c.axis_ps) * rest_local);
}

}  // namespace

Result<LegModel> buildLegModel(const LegModelDesc& desc) {
    const size_t n = desc.lengths_m.size();
    if (n < 1 || n > kMaxLegBones)
        return Error{"lengths_m: 1 to " + std::to_string(kMaxLegBones) + " bones, got " +
                     std::to_string(n)};
    if (!desc.constraints.empty() && desc.constraints.size() != n)
        return Error{"constraints: one per bone (" + std::to_string(n) + ") or none, got " +
                     std::to_string(desc.constraints.size())};
    if (!desc.rest_local_ls.empty() && desc.rest_local_ls.size() != n)
        return Error{"rest_local_ls: one per bone (" + std::to_string(n) + ") or none, got " +
                     std::to_string(desc.rest_local_ls.size())};
    LegModel lm;
    lm.bone_count_ = n;
    lm.has_constraints_ = !desc.constraints.empty();
    for (size_t i = 0; i < n; ++i) {
        const float l = desc.lengths_m[i];
        if (!(l > 0.0f) || !isFinite(l))
            return Error{bone(i) + ".length_m: must be > 0 and finite, got " + std::to_string(l)};
        lm.lengths_[i] = l;
        lm.reach_m_ += l;
        const quat q = desc.rest_local_ls.empty() ? quat(1, 0, 0, 0) : desc.rest_local_ls[i];
        if (!isFinite(q) || std::abs(glm::dot(q, q) - 1.0f) > 2e-3f)
            return Error{bone(i) + ".rest_local_ls: must be a unit quaternion"};
        lm.rest_local_[i] = glm::normalize(q);
        if (lm.has_constraints_) {
            // One bone's chain checks the constraint's parameters with isValid's rules.
            vec3 jcopy[2] = {vec3(0), vec3(0, l, 0)};
            quat fcopy[1] = {quat(1, 0, 0, 0)};
            ChainView one;
            one.joints_ws = jcopy;
            one.lengths_m = std::span<const float>(&lm.lengths_[i], 1);
            one.constraints = desc.constraints.subspan(i, 1);
            one.frames_ws = fcopy;
            if (!isValid(one))
                return Error{bone(i) +
                             ".constraint: invalid (axes must be unit and the reference "
                             "perpendicular to the axis, angles finite within [-pi, pi], "
                             "min <= max)"};
            lm.constraints_[i] = desc.constraints[i];
        }
    }

    // ---- Classification ----
    LegPlanarParams& p = lm.planar_;
    lm.shape_ = LegShape::kGeneral;
    if (!lm.has_constraints_ || n < 2) return lm;
    const auto& cs = lm.constraints_;
    auto& rest = lm.rest_local_;
    // A hinge's bone lies normal to its axis: a rest pose off that plane (a coxa raised
    // along a yaw axis) is snapped onto it, as the general solver's projection would.
    for (size_t i = 0; i < n; ++i) {
        if (cs[i].type != ConstraintType::kHinge) continue;
        const vec3 d = rest[i] * kBoneAxis_ls;
        const vec3 in_plane = projectOnPlane(d, cs[i].axis_ps);
        if (glm::length(in_plane) < 0.2f) return lm;  // along its own axis: general path
        rest[i] = glm::normalize(detail::shortestArc(d, glm::normalize(in_plane)) * rest[i]);
    }
    for (size_t i = 1; i < n; ++i)
        if (cs[i].type != ConstraintType::kHinge) return lm;
    for (size_t i = 2; i < n; ++i)
        if (std::abs(glm::dot(rest[i - 1] * cs[i].axis_ps, cs[i - 1].axis_ps)) < kParallel)
            return lm;
    // Rest frames in root space.
    std::array<quat, kMaxLegBones> fr{};
    for (size_t i = 0; i < n; ++i) fr[i] = i == 0 ? rest[0] : glm::normalize(fr[i - 1] * rest[i]);
    const vec3 a0 = cs[1].axis_ps;
    const vec3 normal = glm::normalize(rest[0] * a0);
    const float y_dot_a0 = glm::dot(kBoneAxis_ls, a0);
    LegShape shape;
    if (cs[0].type == ConstraintType::kHinge) {
        shape = std::abs(glm::dot(cs[0].axis_ps, normal)) >= kParallel ? LegShape::kPitchHip
                                                                       : LegShape::kYawHip;
        if (shape == LegShape::kYawHip && std::abs(y_dot_a0) > 0.9f) return lm;
    } else {
        if (std::abs(y_dot_a0) > 1e-3f) return lm;  // the coxa must lie in the bend plane
        shape = LegShape::kBallHip;
    }
    p.normal_rest_rs = normal;
    p.plane_axis_ls = a0;
    p.plane_axis_o_ls =
        detail::normalizeOr(a0 - kBoneAxis_ls * glm::dot(kBoneAxis_ls, a0), vec3(0, 0, 1));
    for (size_t i = 0; i < n; ++i) {
        p.rest_dir_ps[i] = rest[i] * kBoneAxis_ls;
        p.hinge_axis_ps[i] = cs[i].axis_ps;
        p.rest_local[i] = rest[i];
    }
    const size_t first = shape == LegShape::kYawHip ? 1 : 0;
    p.planar_bones = uint8_t(n - first);
    for (size_t k = 0; k < p.planar_bones; ++k) {
        p.len[k] = lm.lengths_[first + k];
        p.reach_m += p.len[k];
    }
    // Knees: planar bone k >= 1 is bone i = first + k, relative to bone i-1.
    for (size_t k = 1; k < p.planar_bones; ++k) {
        const size_t i = first + k;
        const JointConstraint& h = cs[i];
        const quat parent = fr[i - 1];
        const float sigma = glm::dot(parent * h.axis_ps, normal) >= 0.0f ? 1.0f : -1.0f;
        hingeArc(
            h.min_rad, h.max_rad, sigma, parent * kBoneAxis_ls, normal,
            [&](float a) { return parent * (hingeAt(h, rest[i], a) * kBoneAxis_ls); }, p.rel_cx[k],
            p.rel_cy[k], p.rel_cos_hw[k], p.rel_lox[k], p.rel_loy[k], p.rel_hix[k], p.rel_hiy[k]);
    }
    // Absolute arc of planar bone 0, as root-space directions.
    const auto baseArc = [&](const JointConstraint& h, const quat& parent, const quat& rest_local,
                             float sigma) {
        const auto dirAt = [&](float a) {
            return parent * (hingeAt(h, rest_local, a) * kBoneAxis_ls);
        };
        float lo = h.min_rad, hi = h.max_rad;
        p.base_c_rs = dirAt(0.5f * (lo + hi));
        p.base_lo_rs = dirAt(sigma < 0.0f ? hi : lo);
        p.base_hi_rs = dirAt(sigma < 0.0f ? lo : hi);
        const float hw = 0.5f * (hi - lo);
        p.base_cos_hw = hw >= kPi - 1e-6f ? -2.0f : std::cos(hw);
    };
    if (shape == LegShape::kPitchHip) {
        const float sigma = glm::dot(cs[0].axis_ps, normal) >= 0.0f ? 1.0f : -1.0f;
        baseArc(cs[0], quat(1, 0, 0, 0), rest[0], sigma);
    } else if (shape == LegShape::kYawHip) {
        const JointConstraint& h = cs[0];
        const float sigma = glm::dot(fr[0] * cs[1].axis_ps, normal) >= 0.0f ? 1.0f : -1.0f;
        baseArc(cs[1], fr[0], rest[1], sigma);
        const vec3 u = h.axis_ps;
        p.yaw_u_rs = u;
        p.yaw_m_par_rs = u * glm::dot(u, normal);
        p.yaw_m_perp_rs = normal - p.yaw_m_par_rs;
        p.yaw_w_rs = glm::cross(u, p.yaw_m_perp_rs);
        p.yaw_coxa_rs = rest[0] * kBoneAxis_ls;
        p.yaw_len = lm.lengths_[0];
        p.yaw_k = lm.lengths_[0] * y_dot_a0;
        const float r = signedAngle(h.ref_ps, rest[0] * kBoneAxis_ls, u);
        const float lo = h.min_rad - r, hi = h.max_rad - r, mid = 0.5f * (lo + hi);
        p.yaw_cx = std::cos(mid);
        p.yaw_cy = std::sin(mid);
        const float hw = 0.5f * (hi - lo);
        p.yaw_cos_hw = hw >= kPi - 1e-6f ? -2.0f : std::cos(hw);
        p.yaw_lox = std::cos(lo);
        p.yaw_loy = std::sin(lo);
        p.yaw_hix = std::cos(hi);
        p.yaw_hiy = std::sin(hi);
    } else {
        const JointConstraint& c = cs[0];
        p.cone = 0;
        if (c.type == ConstraintType::kCone && c.half_angle_rad < kPi - 1e-6f) {
            p.cone = 1;
        } else if (c.type == ConstraintType::kEllipticalCone &&
                   std::min(c.half_angle_rad, c.half_angle_b_rad) < kPi - 1e-6f) {
            p.cone = std::abs(c.half_angle_rad - c.half_angle_b_rad) < 1e-6f ? 1 : 2;
        }
        p.cone_axis_rs = c.axis_ps;
        p.cone_ref_rs = c.ref_ps;
        p.cone_ref2_rs = glm::cross(c.axis_ps, c.ref_ps);
        p.cone_ha = std::max(c.half_angle_rad, 1e-6f);
        p.cone_hb = std::max(
            c.type == ConstraintType::kCone ? c.half_angle_rad : c.half_angle_b_rad, 1e-6f);
        p.cone_cos_h = std::cos(std::min(p.cone_ha, p.cone_hb));
        p.twist_limited = detail::hasTwistLimit(c);
        p.twist_lo_c = std::cos(0.5f * c.twist_min_rad);
        p.twist_lo_s = std::sin(0.5f * c.twist_min_rad);
        p.twist_hi_c = std::cos(0.5f * c.twist_max_rad);
        p.twist_hi_s = std::sin(0.5f * c.twist_max_rad);
    }
    lm.shape_ = shape;
    return lm;
}

void LegModel::restPose(const LegGoal& goal, std::span<vec3> joints_ws) const {
    if (joints_ws.size() != bone_count_ + 1) return;
    quat f = goal.root_frame_ws;
    joints_ws[0] = goal.hip_ws;
    for (size_t i = 0; i < bone_count_; ++i) {
        f = glm::normalize(f * rest_local_[i]);
        joints_ws[i + 1] = joints_ws[i] + (f * kBoneAxis_ls) * lengths_[i];
    }
}

namespace {

detail::V3<float> v3(const vec3& v) { return {v.x, v.y, v.z}; }
vec3 g3(const detail::V3<float>& v) { return {v.x, v.y, v.z}; }

/// Frames of a planar leg (see legFrames), into `frames` (N): the frames' kernel on one
/// lane (leg_kernel.h; the group's legFrames runs it on eight), from the directions and
/// rotations the model keeps. Built for x86-64-v3 too, as the solve is (see
/// solvePlanarOne below).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default"), flatten))
#elif defined(__GNUC__)
__attribute__((flatten))
#endif
void planarFrames(const LegModel& model, const quat& root, const LegState& state, const vec3* j,
                  quat* frames) {
    const size_t n = model.boneCount();
    detail::V3<float> joints[kMaxLegBones + 1];
    for (size_t k = 0; k <= n; ++k) joints[k] = v3(j[k]);
    detail::Q4<float> out[kMaxLegBones];
    detail::planarFramesLanes(model.planar(), int(n),
                              detail::Q4<float>{root.w, root.x, root.y, root.z},
                              v3(state.normal_rs), joints, out);
    for (size_t k = 0; k < n; ++k) frames[k] = quat(out[k].w, out[k].x, out[k].y, out[k].z);
}

// The planar solve of one leg, from the goal and the warm start to the pose: the kernel
// works on its own copy of the warm start, shifted to the hip, and `joints` and `state`
// are written only when the pose is kept; returns false, with both untouched, when a hip
// limit is left violated and `general_fallback` asks for the general path.
//
// Compiled twice on x86-64 as solveLegs' kernel is (see leg_batch.cpp): for x86-64-v3
// (three-operand AVX forms: no register copies around each scalar operation) and for the
// baseline; the loader picks the one the CPU runs. `flatten` inlines the kernel, its
// helpers and passes into each clone, so that their points, and the copy they work on,
// stay in registers. Rounding is the same in both clones: the file's options keep
// contraction off.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default"), flatten))
#elif defined(__GNUC__)
__attribute__((flatten))
#endif
bool solvePlanarOne(const LegModel& model, const FabrikSettings& settings, const LegGoal& goal,
                    vec3* joints, LegState& state, bool general_fallback, SolveResult& result) {
    const size_t n = model.boneCount();
    const vec3 shift = goal.hip_ws - joints[0];
    detail::LegLanes<float> io;
    io.hip = v3(goal.hip_ws);
    io.target = v3(goal.target_ws);
    io.pole = v3(goal.pole_ws);
    const quat& r = goal.root_frame_ws;
    io.root = {r.w, r.x, r.y, r.z};
    for (size_t k = 0; k <= n; ++k) io.joints[k] = v3(joints[k] + shift);
    io.normal_rs = v3(state.normal_rs);
    detail::solvePlanar(model.planar(), model.shape(), settings, io);
    if (io.fallback && general_fallback) return false;
    for (size_t k = 0; k <= n; ++k) joints[k] = g3(io.joints[k]);
    state.normal_rs = g3(io.normal_rs);
    const SolveStatus st = io.fallback         ? SolveStatus::kIterationLimit
                           : io.status == 0.0f ? SolveStatus::kReached
                           : io.status == 1.0f ? SolveStatus::kUnreachable
                                               : SolveStatus::kIterationLimit;
    result = {st, int(io.iterations), io.error};
    return true;
}

}  // namespace

namespace detail {

/// The general path: constrained FABRIK from the warm start, with frames rebuilt for a
/// planar model (or the caller's for a general one).
SolveResult solveLegGeneral(const LegModel& model, const FabrikSettings& settings,
                            const LegGoal& goal, std::span<vec3> joints, LegState& state,
                            std::span<quat> frames_ws) {
    const size_t n = model.boneCount();
    quat local_frames[kMaxLegBones];
    std::span<quat> frames = frames_ws;
    if (model.isPlanar()) {
        planarFrames(model, goal.root_frame_ws, state, joints.data(), local_frames);
        frames = std::span<quat>(local_frames, n);
    }
    ChainView ch;
    ch.joints_ws = joints;
    ch.lengths_m = model.lengths();
    ch.constraints = model.constraints();
    ch.frames_ws = frames.size() == n ? frames : std::span<quat>{};
    if (!model.constraints().empty() && ch.frames_ws.empty())
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    ch.root_frame_ws = goal.root_frame_ws;
    ch.pole_ws = goal.pole_ws;
    ch.use_pole = true;
    const SolveResult r = solveFabrikUnchecked(settings, ch, goal.target_ws);
    if (model.isPlanar()) {
        const vec3 nrm = frames[0] * model.planar().plane_axis_ls;
        state.normal_rs = glm::normalize(glm::conjugate(goal.root_frame_ws) * nrm);
        if (frames_ws.size() == n) std::copy(frames.begin(), frames.end(), frames_ws.begin());
    }
    return r;
}

}  // namespace detail

SolveResult solveLeg(const LegModel& model, const FabrikSettings& settings, const LegGoal& goal,
                     std::span<vec3> joints_ws, LegState& state, std::span<quat> frames_ws,
                     bool general_fallback) {
    const size_t n = model.boneCount();
    if (n == 0 || joints_ws.size() != n + 1 || !detail::finiteGoalAndState(goal, state) ||
        !detail::isValidSettings(settings) || (!frames_ws.empty() && frames_ws.size() != n))
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    // The warm start follows the hip (the body moved since the last frame).
    const vec3 shift = goal.hip_ws - joints_ws[0];
    if (!model.isPlanar()) {
        if (!model.constraints().empty() && frames_ws.size() != n)
            return {SolveStatus::kInvalidInput, 0, 0.0f};
        for (vec3& p : joints_ws) p += shift;
        return detail::solveLegGeneral(model, settings, goal, joints_ws, state, frames_ws);
    }
    SolveResult result;
    if (!solvePlanarOne(model, settings, goal, joints_ws.data(), state, general_fallback, result)) {
        for (vec3& p : joints_ws) p += shift;
        return detail::solveLegGeneral(model, settings, goal, joints_ws, state, frames_ws);
    }
    if (!frames_ws.empty())
        planarFrames(model, goal.root_frame_ws, state, joints_ws.data(), frames_ws.data());
    return result;
}

bool legFrames(const LegModel& model, const quat& root_frame_ws, const LegState& state,
               std::span<const vec3> joints_ws, std::span<quat> frames_ws) {
    const size_t n = model.boneCount();
    if (!model.isPlanar() || joints_ws.size() != n + 1 || frames_ws.size() != n) return false;
    planarFrames(model, root_frame_ws, state, joints_ws.data(), frames_ws.data());
    return true;
}

}  // namespace tarsus::ik
