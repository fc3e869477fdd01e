// Stage 6, swing: each swinging foot follows its Bézier arc with smoothstep timing
// (ease-in, ease-out), and the IK target of every leg is set: the planted point, or the
// arc's point this frame. A swing is re-planned from where the foot is when its target
// can no longer be used: carried off by its moving platform, about to be run over by a
// forbidden moving obstacle, left out of reach by the body, or no longer walkable ground
// where it was (one ray; the rest of the arc is tested for clearance every 8th frame).
// The planner found the target and the arc clear of the static world: those rays are
// cast only when moving geometry could reach the swing, or static geometry was added.

#include <algorithm>

#include "frame.h"

namespace tarsus::loco {
namespace {

// A swing target on moving geometry carried farther than this many reaches from the hip
// is re-planned.
constexpr float kCarriedAwayReach = 1.2f;

// Could moving geometry reach the rest of leg i's swing before it ends? A bounding
// sphere of the curve's control points against each hazard's bounding sphere, moved at
// its speed there for the time left (and a frame). No rays.
bool movingGeometryNear(const Creature& c, const LegArrays& L, size_t i,
                        std::span<const world::MovingHazard> hazards, float left_s, float dt_s) {
    if (hazards.empty()) return false;
    const SwingCurve& k = L.curve[i];
    const vec3 c1 = k.start_ws + k.up_ws * k.lift1_m + k.detour_ws;
    const vec3 c2 = k.target_ws + k.up_ws * k.lift2_m + k.detour_ws;
    const vec3 centre = 0.25f * (k.start_ws + c1 + c2 + k.target_ws);
    const float radius = std::max({glm::length(k.start_ws - centre), glm::length(c1 - centre),
                                   glm::length(c2 - centre), glm::length(k.target_ws - centre)}) +
                         c.model->legs[i].foot_radius_m;
    for (const world::MovingHazard& h : hazards) {
        const float speed = glm::length(h.pointVelocity(centre));
        const float reach = speed * (left_s + dt_s) + h.radius_m + radius;
        if (!(glm::length(h.center_ws - centre) > reach)) return true;
    }
    return false;
}

// Can leg i's swing go on as planned?
bool swingStillUsable(const Creature& c, const LegArrays& L, size_t i, bool carried_away,
                      float target_ext, bool hazard_near, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    const LegModel& l = m.legs[i];
    const world::GroundQuery& g = *ctx.ground;
    const LodProfile& lod = lodProfile(c.lod);
    if (carried_away) return false;
    const std::span<const world::MovingHazard> hazards =
        hazard_near ? g.movingHazards() : std::span<const world::MovingHazard>{};
    const float left_s = swingTimeLeft(c, L, i);
    // Only moving geometry, or static geometry added since the plan, can make a target or
    // an arc that the planner found clear unusable: the ray checks run only then.
    const bool moving_near =
        (L.flags[i] & kLegTargetMoving) || movingGeometryNear(c, L, i, hazards, left_s, ctx.dt_s);
    const bool world_changed = L.plan_version[i] != uint32_t(g.staticVersion());
    if (moving_near) {
        // A target a forbidden moving obstacle will run over before this foot has stood
        // on it for half a stance is re-planned too.
        uint32_t r = 0;
        const bool run_over =
            hazardRunsOver(g, hazards, L.curve[i].target_ws, c.ctrl.up_ws, l.foot_radius_m,
                           left_s + 0.5f * c.duty / c.swing_tempo_hz, L.target_geom[i], &r, true);
        ctx.countRays(r);
        if (run_over) return false;
    }
    // (A leg held up off the ground has no target to re-check.)
    if (!lod.swing_recheck || L.swing_progress[i] >= 0.8f || L.target_geom[i] == world::kNoGeometry)
        return true;
    // A body that stopped short of where the step was planned for (it arrived, or a leg
    // held it) leaves the target out of reach: re-plan it. Walking, the hip is taken
    // where it will be at touch-down (a crab's leading foot, planned for a moving body,
    // touched down at 1.1 of its reach from a stopped one, and the body was pulled 22 mm
    // after it).
    const float td_ext = glm::length(L.curve[i].target_ws - hipAhead(c, L, l, left_s)) / l.reach_m;
    const bool reachable = c.walking ? td_ext <= 0.98f : target_ext <= 0.95f;
    if (!reachable) return false;
    if (!moving_near && !world_changed) return true;
    const bool test_path = lod.swing_path_test && ctx.settings->trajectory_tests &&
                           ((c.frame + uint32_t(i)) & 7u) == 0;
    uint32_t r = 0;
    const bool ok =
        swingStillValid(g, L.curve[i], smoothstep01(L.swing_progress[i]), L.target_geom[i],
                        l.clearance_radius_m, m.desc.limits.max_slope_rad, test_path, &r);
    ctx.countRays(r);
    // (The arc is re-tested only every 8th frame: the new geometry counts as seen once it
    // has been.)
    if (ok && world_changed && (test_path || !lod.swing_path_test))
        L.plan_version[i] = uint32_t(g.staticVersion());
    return ok;
}

void swingOf(Creature& c, const LegArrays& L, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    if (!lodProfile(c.lod).legs) return;
    // Moving geometry is looked at leg by leg only when it can reach the creature within a
    // swing and the half stance after it.
    const bool hazard_near = hazardNearCreature(c, L, ctx.ground->movingHazards(),
                                                (1.0f + c.duty) / c.swing_tempo_hz + ctx.dt_s);
    for (size_t i = 0; i < m.legs.size(); ++i) {
        uint32_t& f = L.flags[i];
        const bool planned_now = (f & kLegPlannedNow) != 0;
        f &= ~kLegPlannedNow;
        if ((f & kLegSwing) && !planned_now) {
            const LegModel& l = m.legs[i];
            const vec3 hip = hipOf(l, L);
            // A target carried off by its moving platform (one faster than the creature
            // walks), or left behind by a body riding one, is re-planned at any progress
            // and detail: the foot followed it for 0.4 m and touched down 7 reaches from
            // its hip. The bound leaves room for a front foot planned ahead of where the
            // hip is now.
            const float target_ext = glm::length(L.curve[i].target_ws - hip) / l.reach_m;
            const bool carried_away =
                ((f & kLegTargetMoving) || c.riding) && target_ext > kCarriedAwayReach;
            if (!swingStillUsable(c, L, i, carried_away, target_ext, hazard_near, ctx)) {
                const float remaining = std::max(0.3f * L.swing_cycles[i],
                                                 (1.0f - L.swing_progress[i]) * L.swing_cycles[i]);
                // From where the foot is on the arc, or where the leg holds it when that
                // point is out of reach.
                vec3 from = L.curve[i].at(smoothstep01(L.swing_progress[i]));
                if (glm::length(from - hip) > l.reach_m)
                    from = L.joints_ws[l.joint_begin + l.bone_count];
                Rng rng = legRng(c, i);
                if (ctx.metrics) ++ctx.metrics->replans;
                FootstepPlan p = planLeg(c, L, i, from, remaining, false, rng, ctx);
                if (carried_away) rescueLeg(c, L, i, from, remaining, target_ext, p, rng, ctx);
                if (p.outcome != PlanOutcome::kFailed)
                    acceptPlan(L, i, p, remaining, *ctx.ground);
                else
                    ctx.failure(c);
            }
        }
        L.ik_target_ws[i] =
            (f & kLegSwing) ? L.curve[i].at(smoothstep01(L.swing_progress[i])) : L.planted_ws[i];
    }
}

}  // namespace

void stageSwing(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) swingOf(t.creatures[k], b.legsOf(k), ctx);
}

}  // namespace tarsus::loco
