// Stage 8, legs: every leg's chain is moved with its hip and solved toward its IK target
// from last frame's pose (warm start), with the solver the LOD profile gives: FABRIK with
// the creature's joint limits at full detail, two-bone at coarse detail (FABRIK for legs
// of other shapes), solved every other frame there and interpolated between. A creature
// whose legs all have one planar shape has them solved eight at a time, within the
// limits (the leg solver's batch, vectorised across legs). Otherwise a leg whose
// hip and target did not move and whose last solve converged is not solved again. The
// pose before the solve is kept for the recovery ladder (stage_recovery.cpp), which runs
// for the legs this solve left off their target.
//
// Solved one by one, a leg whose constrained solve stalled recently retries the limits only every
// 8th frame (the fallback would win anyway), backing off to every 64th while the retries keep
// stalling (a failed retry costs a full constrained solve plus the fallback).

#include <algorithm>

#include "frame.h"

namespace tarsus::loco {
namespace {

LegSolve legSolveKind(IkSolverKind k) {
    switch (k) {
        case IkSolverKind::kConstrainedFabrik: return LegSolve::kConstrained;
        case IkSolverKind::kUnconstrainedFabrik: return LegSolve::kUnconstrained;
        case IkSolverKind::kTwoBone: return LegSolve::kTwoBone;
    }
    return LegSolve::kConstrained;
}

// A leg's result: flags and the error the recovery ladder starts from.
void recordSolve(uint32_t& f, uint8_t& stall_level, float& error, LegSolve kind,
                 const ik::SolveResult& r) {
    f |= kLegSolveDue;
    if (kind == LegSolve::kConstrained)
        f |= kLegTriedLimits;
    else
        f &= ~kLegTriedLimits;
    if (r.status == ik::SolveStatus::kReached) {
        f |= kLegReached;
        if (kind == LegSolve::kConstrained) {
            f &= ~kLegLimitsStalled;
            stall_level = 0;
        }
    }
    error = r.error_m;
}

// Every leg of a creature whose legs form one batch group, eight at a time, within the
// limits (lanes the limits hold go to the recovery ladder, as in the one-leg solve). The
// whole creature is solved when any leg is due: a lane costs less than the bookkeeping
// that would skip it, and a converged leg's warm start gives its pose back. Stalled legs
// try their limits every frame here: the lane is computed anyway.
void solveBatch(const Creature& c, const LegArrays& L, const ik::FabrikSettings& fs,
                FrameScratch& scratch) {
    const CreatureModel& m = *c.model;
    const size_t legs = m.legs.size();
    const size_t stride = m.legs[0].bone_count + 1;
    std::span<const ik::LegGoal> goals(scratch.leg_goals.data(), legs);
    std::span<ik::SolveResult> results(scratch.leg_results.data(), legs);
    const std::span<vec3> joints(L.joints_ws + m.legs[0].joint_begin, legs * stride);
    const std::span<ik::LegState> states(L.bend, legs);
    ik::solveLegs(*m.leg_group, fs, goals, joints, states, results, false);
    // The legs' frames, eight at a time too (the legs of a creature are contiguous rows).
    (void)ik::legFrames(*m.leg_group, goals, states, joints,
                        std::span<quat>(L.frames_ws + m.legs[0].bone_begin, legs * (stride - 1)));
    for (size_t i = 0; i < legs; ++i)
        recordSolve(L.flags[i], L.stall_level[i], L.solve_error_m[i], LegSolve::kConstrained,
                    results[i]);
}

void legsOf(Creature& c, const LegArrays& L, LegPose* warm, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    ++c.frame;
    const LodProfile& lod = lodProfile(c.lod);
    if (!lod.legs) return;
    const CrowdSettings& s = *ctx.settings;
    ik::FabrikSettings fs = legFabrikSettings(c, s);
    const LegSolve kind = primaryLegSolve(c, s);
    const bool interpolate_frame = (c.frame + c.id) % lod.solve_period != 0;
    const bool batch =
        kind == LegSolve::kConstrained && m.leg_group.has_value() && !interpolate_frame;
    FrameScratch& scratch = *ctx.scratch;
    if (batch && scratch.leg_goals.size() < m.legs.size()) {
        scratch.leg_goals.resize(m.legs.size());
        scratch.leg_results.resize(m.legs.size());
    }
    bool batch_due = false;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        const LegModel& l = m.legs[i];
        uint32_t& f = L.flags[i];
        f &= ~(kLegSolveDue | kLegReached);
        if (!lod.ground_contact) f &= ~(kLegHasHipFloor | kLegHasClearHip | kLegPinned);
        const ik::ChainView ch = legChain(c, L, i);
        const vec3 hip = hipOf(l, L);
        const vec3 target = L.ik_target_ws[i];
        const vec3 dhip = hip - ch.joints_ws[0];
        const size_t nb = l.bone_count;
        for (size_t k = 0; k <= nb; ++k) ch.joints_ws[k] += dhip;
        const bool solved_before = (f & kLegSolved) != 0;
        const vec3 prev_target = L.prev_target_ws[i];
        const bool moved = !solved_before || glm::length(dhip) > 1e-7f ||
                           glm::length(target - prev_target) > 1e-7f;
        L.prev_target_ws[i] = target;
        f |= kLegSolved;
        if (batch) {
            // The pose before the solve (the ladder's warm start) and the goal, for every
            // leg: the batch solves them all when one is due.
            warm[i].save(ch);
            scratch.leg_goals[i] = ik::LegGoal{hip, ch.root_frame_ws, target, ch.pole_ws};
            batch_due = batch_due || moved || !(f & kLegIkConverged);
            continue;
        }
        if (interpolate_frame && solved_before) {
            const vec3 dt = target - prev_target;
            for (size_t k = 1; k <= nb; ++k) ch.joints_ws[k] += dt * (float(k) / float(nb));
        } else if (moved || !(f & kLegIkConverged)) {
            LegSolve leg_kind = kind;
            const bool stalled = (f & kLegLimitsStalled) != 0;
            const uint32_t retry_mask = (8u << L.stall_level[i]) - 1u;
            if (kind == LegSolve::kConstrained && stalled &&
                ((c.frame + uint32_t(i)) & retry_mask) != 0)
                leg_kind = LegSolve::kUnconstrained;
            ik::FabrikSettings leg_fs = fs;
            if (f & kLegSwing) leg_fs.tolerance_m *= 10.0f;
            warm[i].save(ch);
            // Legs of the shape creatures have (a hip, then parallel hinges) are solved in
            // their bend plane, within their limits; other legs by the general FABRIK.
            const ik::SolveResult r =
                leg_kind == LegSolve::kConstrained
                    ? solveWithinLimits(m, i, leg_fs, ch, target, hip, &L.bend[i])
                    : solveLegOnce(leg_kind, leg_fs, ch, target);
            recordSolve(f, L.stall_level[i], L.solve_error_m[i], leg_kind, r);
        }
    }
    if (batch_due) solveBatch(c, L, fs, scratch);
}

}  // namespace

ik::SolveResult solveWithinLimits(const CreatureModel& m, size_t leg, const ik::FabrikSettings& fs,
                                  const ik::ChainView& ch, const vec3& target_ws,
                                  const vec3& hip_ws, ik::LegState* bend) {
    if (!m.ik_legs[leg].isPlanar()) return solveLegOnce(LegSolve::kConstrained, fs, ch, target_ws);
    ik::LegGoal goal;
    goal.hip_ws = hip_ws;
    goal.root_frame_ws = ch.root_frame_ws;
    goal.target_ws = target_ws;
    goal.pole_ws = ch.pole_ws;
    // (A hip limit the plane cannot keep goes to the recovery ladder, not to the general
    // constrained solve: it rarely does better, at ten times the cost.)
    ik::LegState fresh = m.ik_legs[leg].restState();
    return ik::solveLeg(m.ik_legs[leg], fs, goal, ch.joints_ws, bend ? *bend : fresh, ch.frames_ws,
                        false);
}

LegSolve primaryLegSolve(const Creature& c, const CrowdSettings& s) {
    const LegSolve kind = legSolveKind(s.ik_solver);
    return lodProfile(c.lod).two_bone && kind == LegSolve::kConstrained ? LegSolve::kTwoBone : kind;
}

ik::FabrikSettings legFabrikSettings(const Creature& c, const CrowdSettings& s) {
    const LodProfile& lod = lodProfile(c.lod);
    ik::FabrikSettings fs;
    fs.max_iterations = std::max(1, s.ik_iterations);
    if (lod.ik_iteration_divisor > 1)
        fs.max_iterations = std::max(2, fs.max_iterations / lod.ik_iteration_divisor);
    fs.tolerance_m = kIkTolerance;
    return fs;
}

void stageLegs(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    if (b.begin >= b.end) return;
    FrameScratch& scratch = *ctx.scratch;
    // Each creature's warm starts in turn (a block's rows need not be in creature order).
    size_t rows = 0;
    scratch.warm_begin.resize(b.end - b.begin);
    for (uint32_t k = b.begin; k < b.end; ++k) {
        scratch.warm_begin[k - b.begin] = uint32_t(rows);
        rows += t.creatures[k].legCount();
    }
    scratch.warm_first = b.begin;
    if (scratch.warm.size() < rows) scratch.warm.resize(rows);
    for (uint32_t k = b.begin; k < b.end; ++k)
        legsOf(t.creatures[k], b.legsOf(k), scratch.warm.data() + scratch.warm_begin[k - b.begin],
               ctx);
}

}  // namespace tarsus::loco
