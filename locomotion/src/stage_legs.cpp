// Stage 8, legs: every leg's chain is moved with its hip and solved toward its IK target
// from last frame's pose (warm start), with the solver the LOD profile gives: FABRIK with
// the creature's joint limits at full detail, two-bone at coarse detail (FABRIK for legs
// of other shapes), solved every other frame there and interpolated between. A leg whose
// hip and target did not move and whose last solve converged is not solved again. The
// pose before the solve is kept for the recovery ladder (stage_recovery.cpp), which runs
// for the legs this solve left off their target.
//
// A leg whose constrained solve stalled recently retries the limits only every 8th frame
// (the fallback would win anyway), backing off to every 64th while the retries keep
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

void legsOf(Creature& c, const LegArrays& L, LegPose* warm, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    ++c.frame;
    const LodProfile& lod = lodProfile(c.lod);
    if (!lod.legs) return;
    const CrowdSettings& s = *ctx.settings;
    ik::FabrikSettings fs = legFabrikSettings(c, s);
    const LegSolve kind = primaryLegSolve(c, s);
    const bool interpolate_frame = (c.frame + c.id) % lod.solve_period != 0;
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
        const bool moved = !solved_before || glm::length(dhip) > 1e-7f ||
                           glm::length(target - L.prev_target_ws[i]) > 1e-7f;
        if (interpolate_frame && solved_before) {
            const vec3 dt = target - L.prev_target_ws[i];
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
            ik::SolveResult r;
            if (leg_kind == LegSolve::kConstrained && m.ik_legs[i].isPlanar()) {
                ik::LegGoal goal;
                goal.hip_ws = hip;
                goal.root_frame_ws = ch.root_frame_ws;
                goal.target_ws = target;
                goal.pole_ws = ch.pole_ws;
                // (A hip limit the plane cannot keep goes to the recovery ladder, not to the
                // general constrained solve: it rarely does better, at ten times the cost.)
                r = ik::solveLeg(m.ik_legs[i], leg_fs, goal, ch.joints_ws, L.bend[i], ch.frames_ws,
                                 false);
            } else {
                r = solveLegOnce(leg_kind, leg_fs, ch, target);
            }
            f |= kLegSolveDue;
            if (leg_kind == LegSolve::kConstrained)
                f |= kLegTriedLimits;
            else
                f &= ~kLegTriedLimits;
            if (r.status == ik::SolveStatus::kReached) {
                f |= kLegReached;
                if (leg_kind == LegSolve::kConstrained) {
                    f &= ~kLegLimitsStalled;
                    L.stall_level[i] = 0;
                }
            }
            L.solve_error_m[i] = r.error_m;
        }
        L.prev_target_ws[i] = target;
        f |= kLegSolved;
    }
}

}  // namespace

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
        legsOf(t.creatures[k], t.legs(t.creatures[k]),
               scratch.warm.data() + scratch.warm_begin[k - b.begin], ctx);
}

}  // namespace tarsus::loco
