// Stage 9, recovery: the solve rungs of the recovery ladder, for the legs the legs stage
// left off their target. The ladder is data (kSolveRungs): an ordered list of named rungs,
// each with the condition under which it runs and its own function; every rung starts
// from the pose the previous ones kept, and one rule keeps its result: a finite pose
// closer to the target (a rung that does no better is undone). Each rung that runs is
// counted (Metrics::recovery). CrowdSettings bounds how many run per leg and per creature
// in one frame. The ground rungs (joints lifted out of the ground) follow in the ground
// contact stage, which needs the probes.
//
//   cold_restart   the constrained solve stalled more than kLimitsSlackTolerances off in
//                  a fold of its warm start, or far off: a solve within the limits from
//                  the rest pose, moved with the body, before the limits are given up
//   free_fallback  still that far off: the unconstrained solve from the same warm start,
//                  so that a planted foot never slides
//   long_stance    a planted foot still off its target: a longer unconstrained solve

#include <algorithm>

#include "frame.h"

namespace tarsus::loco {
namespace {

struct LegSolveState {
    Creature& c;
    const LegArrays& L;
    size_t leg;
    ik::ChainView chain;
    vec3 target_ws;
    vec3 hip_ws;
    ik::FabrikSettings settings;  ///< the leg's settings this frame (swing tolerance applied)
    const LegPose* warm = nullptr;
    LegSolve kind = LegSolve::kConstrained;  ///< the solver of the primary solve
    ik::SolveResult result;                  ///< the kept result so far
};

struct SolveRung {
    Rung id;
    bool (*applies)(const LegSolveState&);
    ik::SolveResult (*run)(LegSolveState&);
    /// A result exactly as close as the kept one wins too (the rung leaves a better
    /// configuration to warm-start from: away from the limits, or out of a fold).
    bool ties_win;
};

// The limits win over precision: a constrained pose within this many solve tolerances of
// its target is kept (a few hundredths of a millimetre, far below what a planted foot may
// slide), and only a leg the limits hold farther off gives them up.
constexpr float kLimitsSlackTolerances = 2.0f;

float reachOf(const LegSolveState& s) { return s.c.model->legs[s.leg].reach_m; }
bool tooFar(const LegSolveState& s, float tolerances) {
    return s.result.status != ik::SolveStatus::kReached &&
           s.result.error_m > tolerances * s.settings.tolerance_m;
}

bool freeFallbackApplies(const LegSolveState& s) {
    return s.kind == LegSolve::kConstrained && !s.chain.constraints.empty() &&
           tooFar(s, kLimitsSlackTolerances);
}
ik::SolveResult freeFallback(LegSolveState& s) {
    s.warm->restore(s.chain);
    ik::FabrikSettings more = s.settings;
    more.max_iterations = std::max(30, s.settings.max_iterations);
    return solveLegOnce(LegSolve::kUnconstrained, more, s.chain, s.target_ws);
}

// A leg folded against its bend: a joint past the first lies on the far side of the
// hip-target line from the bend hint (knees pointing down, or a leg turned inside out).
bool folded(const LegSolveState& s) {
    const vec3 line = s.target_ws - s.hip_ws;
    const float len2 = glm::dot(line, line);
    if (len2 < 1e-12f) return false;
    const vec3 pole = s.chain.pole_ws - s.hip_ws;
    const vec3 h = pole - line * (glm::dot(pole, line) / len2);
    const float hl = glm::length(h);
    if (hl < 1e-6f) return false;
    const vec3 side = h / hl;
    const float margin = 0.02f * reachOf(s);
    const size_t n = s.chain.boneCount();
    for (size_t k = n >= 3 ? 2 : 1; k < n; ++k)
        if (glm::dot(s.chain.joints_ws[k] - s.hip_ws, side) < -margin) return true;
    return false;
}

bool coldRestartApplies(const LegSolveState& s) {
    if (glm::length(s.target_ws - s.hip_ws) >= 0.98f * reachOf(s)) return false;
    // Within the limits, only a folded leg starts again from the rest pose: the rest arch
    // knows nothing of the obstacles a leg's warm pose has been lifted around.
    if (s.kind == LegSolve::kConstrained)
        return tooFar(s, kLimitsSlackTolerances) && (folded(s) || tooFar(s, 10.0f));
    return tooFar(s, 10.0f);
}
ik::SolveResult coldRestart(LegSolveState& s) {
    const CreatureModel& m = *s.c.model;
    const LegModel& l = m.legs[s.leg];
    const BodyTransform& t = s.L.body[l.body_segment];
    for (size_t k = 0; k <= l.bone_count; ++k)
        s.chain.joints_ws[k] = bodyPoint(t, m.rest_joints_bs[l.joint_begin + k]);
    for (size_t k = 0; k < l.bone_count; ++k)
        s.chain.frames_ws[k] =
            glm::normalize(t.orientation_ws * m.rest_frames_bs[l.bone_begin + k]);
    ik::FabrikSettings cold = s.settings;
    cold.max_iterations = std::max(30, s.settings.max_iterations);
    if (s.kind == LegSolve::kConstrained) {
        ik::LegState& bend = s.L.bend[s.leg];
        bend = m.ik_legs[s.leg].restState();
        return solveWithinLimits(m, s.leg, cold, s.chain, s.target_ws, s.hip_ws, &bend);
    }
    return solveLegOnce(s.kind, cold, s.chain, s.target_ws);
}

bool longStanceApplies(const LegSolveState& s) {
    return !(s.L.flags[s.leg] & kLegSwing) && tooFar(s, 5.0f) &&
           glm::length(s.target_ws - s.hip_ws) < reachOf(s);
}
ik::SolveResult longStance(LegSolveState& s) {
    ik::FabrikSettings more = s.settings;
    more.max_iterations = std::max(60, s.settings.max_iterations);
    more.min_progress_fraction = 0.0f;
    return solveLegOnce(LegSolve::kUnconstrained, more, s.chain, s.target_ws);
}

constexpr SolveRung kSolveRungs[] = {
    {Rung::kColdRestart, coldRestartApplies, coldRestart, true},
    {Rung::kFreeFallback, freeFallbackApplies, freeFallback, true},
    {Rung::kLongStance, longStanceApplies, longStance, false},
};

bool finitePose(const ik::ChainView& ch) {
    for (const vec3& j : ch.joints_ws)
        if (!isFinite(j)) return false;
    return true;
}

void recoverOf(Creature& c, const LegArrays& L, const LegPose* warm, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    if (!lodProfile(c.lod).legs) return;
    const CrowdSettings& settings = *ctx.settings;
    const ik::FabrikSettings fs = legFabrikSettings(c, settings);
    int creature_budget = std::max(0, settings.recovery_rungs_per_creature);
    for (size_t i = 0; i < m.legs.size(); ++i) {
        uint32_t& f = L.flags[i];
        if ((f & (kLegSolveDue | kLegReached)) != kLegSolveDue) continue;
        LegSolveState s{c,
                        L,
                        i,
                        legChain(c, L, i),
                        L.ik_target_ws[i],
                        hipOf(m.legs[i], L),
                        fs,
                        &warm[i],
                        LegSolve::kConstrained,
                        ik::SolveResult{}};
        if (f & kLegSwing) s.settings.tolerance_m *= 10.0f;
        s.kind = primaryLegSolve(c, settings);
        if (s.kind == LegSolve::kConstrained && !(f & kLegTriedLimits))
            s.kind = LegSolve::kUnconstrained;  // a stalled leg's frame without limits
        s.result.error_m = L.solve_error_m[i];
        s.result.status = ik::SolveStatus::kIterationLimit;
        if (f & kLegTriedLimits) {
            // The limits kept the foot off its target this frame: retried less often.
            if (f & kLegLimitsStalled)
                L.stall_level[i] = uint8_t(std::min(3, L.stall_level[i] + 1));
            f |= kLegLimitsStalled;
        }
        int leg_budget = std::max(0, settings.recovery_rungs_per_leg);
        for (const SolveRung& rung : kSolveRungs) {
            if (leg_budget == 0 || creature_budget == 0) break;
            if (!rung.applies(s)) continue;
            --leg_budget;
            --creature_budget;
            ctx.count(rung.id);
            LegPose kept;
            kept.save(s.chain);
            const ik::LegState kept_bend = L.bend[i];
            const ik::SolveResult r = rung.run(s);
            // One rule: a finite pose closer to the target.
            const bool better =
                finitePose(s.chain) &&
                (r.error_m < s.result.error_m || (rung.ties_win && r.error_m == s.result.error_m));
            if (better) {
                s.result = r;
                ctx.win(rung.id);
            } else {
                kept.restore(s.chain);
                L.bend[i] = kept_bend;
            }
        }
        L.solve_error_m[i] = s.result.error_m;
        if (s.result.status == ik::SolveStatus::kReached) f |= kLegReached;
    }
}

}  // namespace

void stageRecovery(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    const FrameScratch& s = *ctx.scratch;
    for (uint32_t k = b.begin; k < b.end; ++k)
        recoverOf(t.creatures[k], b.legsOf(k), s.warm.data() + s.warm_begin[k - s.warm_first], ctx);
}

}  // namespace tarsus::loco
