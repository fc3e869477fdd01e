// Stage 5, planner requests: every leg granted a lift-off this frame gets a footstep plan
// (planner.cpp) from where its foot is. A leg that must step anyway (out of reach, about
// to be run over, blocked or pinned) takes a rescue step when the plan fails; a failed
// plan otherwise keeps the foot planted, slows the body and retries shortly after.
// The LOD profile bounds the plans a creature makes in one frame.

#include <algorithm>

#include "frame.h"

namespace tarsus::loco {
namespace {

void plansOf(Creature& c, const LegArrays& L, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    if (!lodProfile(c.lod).legs) return;
    // At most the LOD's plans a frame: a leg over the budget lifts next frame instead (the
    // gait asks again), which spreads the plans of a tripod's lift-off over two frames.
    int budget = lodProfile(c.lod).plans_per_frame;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        uint32_t& f = L.flags[i];
        if (!(f & kLegLiftRequest)) continue;
        f &= ~kLegLiftRequest;
        const LegModel& l = m.legs[i];
        const float extension = glm::length(L.planted_ws[i] - hipOf(l, L)) / l.reach_m;
        // (A leg near the end of its reach, out of it, blocked or pinned never waits: a
        // planted foot the body pulls away slides.)
        const bool pressing = extension > 0.9f || (f & (kLegUrgentLift | kLegBlocked | kLegPinned));
        if (!pressing && budget <= 0) {
            if (ctx.metrics) ++ctx.metrics->plans_deferred;
            continue;
        }
        --budget;
        // A foot planted out of reach (carried off, or left behind by a ride) lifts from
        // where the leg really holds it, not from the point it could not reach.
        const vec3 start =
            extension > 1.0f ? L.joints_ws[l.joint_begin + l.bone_count] : L.planted_ws[i];
        Rng rng = legRng(c, i);
        FootstepPlan p = planLeg(c, L, i, start, L.swing_cycles[i], false, rng, ctx);
        // A foot about to be run over takes any step it can, as one out of reach does. So
        // does a blocked or pinned one (a joint in the ground it stands on, or on it with
        // no room left, with the body held for it): an ant's front knee stayed 22 mm
        // inside a stair's riser for four cycles while every plan for it failed.
        const bool run_over = p.outcome == PlanOutcome::kFailed && legThreatened(c, L, i, ctx);
        const bool blocked =
            p.outcome == PlanOutcome::kFailed && (f & (kLegBlocked | kLegPinned)) != 0;
        rescueLeg(c, L, i, start, L.swing_cycles[i],
                  run_over || blocked ? std::max(extension, 1.01f) : extension, p, rng, ctx,
                  blocked && !run_over && extension <= 1.0f);
        if (p.outcome == PlanOutcome::kFailed) {
            ctx.failure(c);
            L.retry_cycles[i] = 0.15f;
            c.ctrl.speed_scale = 0.1f;
        } else {
            acceptPlan(L, i, p, L.swing_cycles[i], *ctx.ground);
            f |= kLegPlannedNow;
        }
    }
}

}  // namespace

void stagePlanner(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) plansOf(t.creatures[k], b.legsOf(k), ctx);
}

}  // namespace tarsus::loco
