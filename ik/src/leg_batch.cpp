// The batch leg solve: eight legs per step, one leg per lane of an F8.
//
// Design note. LegGroup lays the parameters of its models out as structure of arrays,
// eight lanes per block (lane l of block b is model (8b + l) mod size, so a group of the
// eight legs of a spider is one block, and a group of six legs repeats every three
// blocks). solveLegs gathers eight legs' goals and warm starts into lane vectors, runs
// the same kernel as solveLeg on F8 (leg_kernel.h: selects instead of branches, loops
// until every lane is done), and scatters the poses back. This file is compiled without
// errno for sqrt so that square roots stay vector instructions. Lanes that the planar
// solve leaves outside a hip limit are finished one by one on the general path, as
// solveLeg does (unless the caller opts out: it has its own recovery).

#include <algorithm>
#include <numeric>

#include "fabrik_internal.h"
#include "leg_kernel.h"
#include "tarsus/ik/leg.h"

namespace tarsus::ik {

struct LegGroup::Block : detail::LegBlock {};

LegGroup::LegGroup() = default;
LegGroup::~LegGroup() = default;
LegGroup::LegGroup(const LegGroup&) = default;
LegGroup::LegGroup(LegGroup&&) noexcept = default;
LegGroup& LegGroup::operator=(const LegGroup&) = default;
LegGroup& LegGroup::operator=(LegGroup&&) noexcept = default;

namespace detail {
SolveResult solveLegGeneral(const LegModel& model, const FabrikSettings& settings,
                            const LegGoal& goal, std::span<vec3> joints, LegState& state,
                            std::span<quat> frames_ws);
}

namespace {

using detail::F8;
using detail::V3;

void setLane(V3<F8>& dst, int l, const vec3& v) {
    dst.x[l] = v.x;
    dst.y[l] = v.y;
    dst.z[l] = v.z;
}

void setLane(detail::Q4<F8>& dst, int l, const quat& q) {
    dst.w[l] = q.w;
    dst.x[l] = q.x;
    dst.y[l] = q.y;
    dst.z[l] = q.z;
}

void fillLane(detail::LegBlock& b, int l, const LegPlanarParams& p) {
    for (size_t k = 0; k < kMaxLegBones; ++k) {
        setLane(b.rest_dir_ps[k], l, p.rest_dir_ps[k]);
        setLane(b.hinge_axis_ps[k], l, p.hinge_axis_ps[k]);
        setLane(b.rest_local[k], l, p.rest_local[k]);
        b.len[k][l] = p.len[k];
        b.rel_cx[k][l] = p.rel_cx[k];
        b.rel_cy[k][l] = p.rel_cy[k];
        b.rel_cos_hw[k][l] = p.rel_cos_hw[k];
        b.rel_lox[k][l] = p.rel_lox[k];
        b.rel_loy[k][l] = p.rel_loy[k];
        b.rel_hix[k][l] = p.rel_hix[k];
        b.rel_hiy[k][l] = p.rel_hiy[k];
    }
    b.reach_m[l] = p.reach_m;
    setLane(b.base_c_rs, l, p.base_c_rs);
    setLane(b.base_lo_rs, l, p.base_lo_rs);
    setLane(b.base_hi_rs, l, p.base_hi_rs);
    b.base_cos_hw[l] = p.base_cos_hw;
    setLane(b.normal_rest_rs, l, p.normal_rest_rs);
    setLane(b.plane_axis_ls, l, p.plane_axis_ls);
    setLane(b.cone_axis_rs, l, p.cone_axis_rs);
    setLane(b.cone_ref_rs, l, p.cone_ref_rs);
    setLane(b.cone_ref2_rs, l, p.cone_ref2_rs);
    b.cone_ha[l] = p.cone_ha;
    b.cone_hb[l] = p.cone_hb;
    b.cone_cos_h[l] = p.cone_cos_h;
    b.twist_lo_c[l] = p.twist_lo_c;
    b.twist_lo_s[l] = p.twist_lo_s;
    b.twist_hi_c[l] = p.twist_hi_c;
    b.twist_hi_s[l] = p.twist_hi_s;
    setLane(b.yaw_u_rs, l, p.yaw_u_rs);
    setLane(b.yaw_m_par_rs, l, p.yaw_m_par_rs);
    setLane(b.yaw_m_perp_rs, l, p.yaw_m_perp_rs);
    setLane(b.yaw_w_rs, l, p.yaw_w_rs);
    setLane(b.yaw_coxa_rs, l, p.yaw_coxa_rs);
    b.yaw_k[l] = p.yaw_k;
    b.yaw_len[l] = p.yaw_len;
    b.yaw_cx[l] = p.yaw_cx;
    b.yaw_cy[l] = p.yaw_cy;
    b.yaw_cos_hw[l] = p.yaw_cos_hw;
    b.yaw_lox[l] = p.yaw_lox;
    b.yaw_loy[l] = p.yaw_loy;
    b.yaw_hix[l] = p.yaw_hix;
    b.yaw_hiy[l] = p.yaw_hiy;
    setLane(b.plane_axis_o_ls, l, p.plane_axis_o_ls);
}

}  // namespace

Result<LegGroup> LegGroup::build(std::span<const LegModel> models) {
    if (models.empty()) return Error{"leg group: no models"};
    const LegModel& first = models[0];
    for (size_t j = 0; j < models.size(); ++j) {
        const LegModel& m = models[j];
        const std::string where = "leg group: models[" + std::to_string(j) + "]";
        if (!m.isPlanar())
            return Error{where + ": a general leg (solve it with solveLeg and its frames)"};
        if (m.boneCount() != first.boneCount() || m.shape() != first.shape() ||
            m.planar().planar_bones != first.planar().planar_bones ||
            m.planar().cone != first.planar().cone ||
            m.planar().twist_limited != first.planar().twist_limited)
            return Error{where + ": not the shape of models[0] (" + toString(m.shape()) + ", " +
                         std::to_string(m.boneCount()) + " bones vs " + toString(first.shape()) +
                         ", " + std::to_string(first.boneCount()) + ")"};
    }
    LegGroup g;
    g.models_.assign(models.begin(), models.end());
    const size_t size = models.size();
    const size_t period = std::lcm(size, kLegLanes) / kLegLanes;
    g.blocks_.resize(period);
    for (size_t b = 0; b < period; ++b) {
        Block& blk = g.blocks_[b];
        blk.planar_bones = first.planar().planar_bones;
        blk.cone = first.planar().cone;
        blk.twist_limited = first.planar().twist_limited;
        for (size_t l = 0; l < kLegLanes; ++l)
            fillLane(blk, int(l), models[(b * kLegLanes + l) % size].planar());
    }
    return g;
}

namespace {

// The kernel on eight lanes, compiled twice on x86-64: for x86-64-v3 (AVX2 and FMA: one
// register per lane vector) and for the baseline (two SSE registers per lane vector); the loader
// picks the one the CPU runs. `flatten` inlines the whole kernel into each clone: a kernel
// function left out of line would be built for the baseline only (and an F8 passed to it
// by value would cross the two targets' calling conventions).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default"), flatten))
#endif
void solveBlock(const LegGroup::Block& blk, LegShape shape, const FabrikSettings& settings,
                detail::LegLanes<F8>& io) {
    detail::solvePlanar(blk, shape, settings, io);
}

// The frames' kernel, compiled as solveBlock is.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default"), flatten))
#endif
void framesBlock(const LegGroup::Block& blk, int n, const detail::Q4<F8>& root,
                 const V3<F8>& normal_rs, const V3<F8>* joints, detail::Q4<F8>* frames) {
    detail::planarFramesLanes(blk, n, root, normal_rs, joints, frames);
}

}  // namespace

void solveLegs(const LegGroup& group, const FabrikSettings& settings,
               std::span<const LegGoal> goals, std::span<vec3> joints_ws,
               std::span<LegState> states, std::span<SolveResult> results, bool general_fallback) {
    const size_t legs = goals.size();
    const size_t n = group.boneCount();
    const size_t stride = n + 1;
    const bool ok = group.size() > 0 && states.size() == legs && results.size() == legs &&
                    joints_ws.size() == legs * stride && detail::isValidSettings(settings);
    if (!ok) {
        for (SolveResult& r : results) r = {SolveStatus::kInvalidInput, 0, 0.0f};
        return;
    }
    const LegShape shape = group.model(0).shape();
    for (size_t c0 = 0; c0 < legs; c0 += kLegLanes) {
        const LegGroup::Block& blk = group.blocks_[(c0 / kLegLanes) % group.blocks_.size()];
        const size_t count = std::min(kLegLanes, legs - c0);
        bool valid[kLegLanes];
        size_t src[kLegLanes];  // the leg each lane computes (padding lanes repeat one)
        size_t any_valid = kLegLanes;
        for (size_t l = 0; l < kLegLanes; ++l) {
            valid[l] = l < count && detail::finiteGoalAndState(goals[c0 + l], states[c0 + l]);
            if (valid[l] && any_valid == kLegLanes) any_valid = l;
        }
        for (size_t l = 0; l < count; ++l)
            if (!valid[l]) results[c0 + l] = {SolveStatus::kInvalidInput, 0, 0.0f};
        if (any_valid == kLegLanes) continue;
        alignas(32) detail::LegLanes<F8> io;  // see LegBlock: read by the AVX2 kernel
        vec3 warm[kLegLanes][kMaxLegBones + 1];
        for (size_t l = 0; l < kLegLanes; ++l) {
            src[l] = c0 + (valid[l] ? l : any_valid);
            const LegGoal& g = goals[src[l]];
            vec3* j = joints_ws.data() + src[l] * stride;
            const vec3 shift = g.hip_ws - j[0];
            for (size_t k = 0; k <= n; ++k) {
                warm[l][k] = j[k] + shift;
                setLane(io.joints[k], int(l), warm[l][k]);
            }
            setLane(io.hip, int(l), g.hip_ws);
            setLane(io.target, int(l), g.target_ws);
            setLane(io.pole, int(l), g.pole_ws);
            io.root.w[l] = g.root_frame_ws.w;
            io.root.x[l] = g.root_frame_ws.x;
            io.root.y[l] = g.root_frame_ws.y;
            io.root.z[l] = g.root_frame_ws.z;
            setLane(io.normal_rs, int(l), states[src[l]].normal_rs);
        }
        solveBlock(blk, shape, settings, io);
        for (size_t l = 0; l < count; ++l) {
            if (!valid[l]) continue;
            const size_t leg = c0 + l;
            vec3* j = joints_ws.data() + leg * stride;
            if (io.fallback[l] && general_fallback) {
                std::copy(warm[l], warm[l] + stride, j);
                results[leg] = detail::solveLegGeneral(group.model(leg), settings, goals[leg],
                                                       std::span<vec3>(j, stride), states[leg], {});
                continue;
            }
            for (size_t k = 0; k <= n; ++k)
                j[k] = vec3(io.joints[k].x[l], io.joints[k].y[l], io.joints[k].z[l]);
            states[leg].normal_rs = vec3(io.normal_rs.x[l], io.normal_rs.y[l], io.normal_rs.z[l]);
            const float st = io.status[l];
            if (io.fallback[l]) {
                results[leg] = {SolveStatus::kIterationLimit, int(io.iterations[l]), io.error[l]};
                continue;
            }
            results[leg] = {st == 0.0f   ? SolveStatus::kReached
                            : st == 1.0f ? SolveStatus::kUnreachable
                                         : SolveStatus::kIterationLimit,
                            int(io.iterations[l]), io.error[l]};
        }
    }
}

bool legFrames(const LegGroup& group, std::span<const LegGoal> goals,
               std::span<const LegState> states, std::span<const vec3> joints_ws,
               std::span<quat> frames_ws) {
    const size_t legs = goals.size();
    const size_t n = group.boneCount();
    if (group.size() == 0 || states.size() != legs || joints_ws.size() != legs * (n + 1) ||
        frames_ws.size() != legs * n)
        return false;
    for (size_t c0 = 0; c0 < legs; c0 += kLegLanes) {
        const LegGroup::Block& blk = group.blocks_[(c0 / kLegLanes) % group.blocks_.size()];
        const size_t count = std::min(kLegLanes, legs - c0);
        alignas(32) detail::Q4<F8> root;  // see LegBlock: read by the AVX2 kernel
        alignas(32) V3<F8> normal_rs;
        alignas(32) V3<F8> joints[kMaxLegBones + 1];
        alignas(32) detail::Q4<F8> frames[kMaxLegBones];
        for (size_t l = 0; l < kLegLanes; ++l) {
            const size_t leg = c0 + (l < count ? l : 0);  // padding lanes repeat the first
            setLane(root, int(l), goals[leg].root_frame_ws);
            setLane(normal_rs, int(l), states[leg].normal_rs);
            for (size_t k = 0; k <= n; ++k)
                setLane(joints[k], int(l), joints_ws[leg * (n + 1) + k]);
        }
        framesBlock(blk, int(n), root, normal_rs, joints, frames);
        for (size_t l = 0; l < count; ++l)
            for (size_t k = 0; k < n; ++k) {
                const detail::Q4<F8>& q = frames[k];
                frames_ws[(c0 + l) * n + k] = quat(q.w[l], q.x[l], q.y[l], q.z[l]);
            }
    }
    return true;
}

}  // namespace tarsus::ik
