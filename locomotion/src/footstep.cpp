// Footstep requests: what the planner is asked for one leg (the body predicted at
// touch-down, mid-stance and the stance's end by the controller), the rescue step of a
// leg that must step with nowhere valid to go, and taking a plan.

#include <algorithm>
#include <cmath>

#include "frame.h"

namespace tarsus::loco {

FootstepPlan planLeg(Creature& c, const LegArrays& L, size_t i, const vec3& start,
                     float swing_cycles, bool relaxed, Rng& rng, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    const size_t n = m.legs.size();
    const LegModel& l = m.legs[i];
    const world::GroundQuery& g = *ctx.ground;
    const vec3 up = c.ctrl.up_ws;
    const GaitParams& gp = c.gait;
    const LodProfile& lod = lodProfile(c.lod);
    PlannerEffort effort = lod.planner;
    if (!ctx.settings->trajectory_tests) effort.trajectory_tests = false;
    const float t_sw = swing_cycles / c.swing_tempo_hz;
    const float t_st = c.walking ? c.duty / c.swing_tempo_hz : 0.0f;
    const BodyTransform& now = L.body[l.body_segment];
    auto predict = [&](float ahead) { return predictSegment(c, L, l.body_segment, ahead); };
    const BodyTransform td = predict(t_sw);
    const BodyTransform mid = predict(t_sw + 0.5f * t_st);
    const BodyTransform end = predict(t_sw + t_st);
    std::vector<OtherFoot>& others = ctx.scratch->others;
    others.clear();
    for (size_t j = 0; j < n; ++j) {
        if (j == i) continue;
        OtherFoot o;
        o.position_ws = (L.flags[j] & kLegSwing) ? L.curve[j].target_ws : L.planted_ws[j];
        o.radius_m = m.legs[j].foot_radius_m;
        // Legs on this leg's segment and the ones beside it can cross it: their hips
        // where they will be at its touch-down.
        const LegModel& lj = m.legs[j];
        if (lj.body_segment == l.body_segment) {
            o.hip_ws = bodyPoint(td, lj.hip_bs);
            o.has_hip = true;
        } else if (lj.body_segment + 1 == l.body_segment || lj.body_segment == l.body_segment + 1) {
            o.hip_ws = hipAhead(c, L, lj, t_sw);
            o.has_hip = true;
        }
        others.push_back(o);
    }
    FootstepRequest r;
    r.up_ws = up;
    r.start_ws = start;
    r.nominal_ws = restFoot(l, mid, gp.feet_spacing);
    r.hip_touchdown_ws = bodyPoint(td, l.hip_bs);
    r.hip_liftoff_ws = bodyPoint(now, l.hip_bs);
    r.has_hip_liftoff = true;
    r.hip_stance_end_ws = bodyPoint(end, l.hip_bs);
    r.body_center_ws = td.position_ws;
    r.body_right_ws = td.orientation_ws * vec3(1, 0, 0);
    r.side = l.side;
    r.reach_m = l.reach_m;
    r.span_m = m.leg_span_m;
    r.max_slope_rad = m.desc.limits.max_slope_rad;
    r.foot_radius_m = l.foot_radius_m;
    r.clearance_radius_m = l.clearance_radius_m;
    r.step_height_m = gp.step_height_m;
    r.shin_length_m = m.lengths_m[l.bone_begin + l.bone_count - 1];
    r.shin_radius_m = l.clearance_radius_m;
    const uint32_t foot = l.joint_begin + l.bone_count;
    r.shin_rest_dir_ws = safeNormalize(
        td.orientation_ws * (m.rest_joints_bs[foot - 1] - m.rest_joints_bs[foot]), vec3(0.0f));
    r.other_feet = others;
    r.hazards = g.movingHazards();
    r.hazard_horizon_s = t_sw + t_st;
    r.effort = effort;
    if (relaxed) {
        r.effort = plannerEffortFull();
        r.effort.trajectory_tests = effort.trajectory_tests;
        r.other_feet = {};
        r.max_reach_fraction = 0.96f;
    }
    r.sector_phase = rng.uniform();
    FootstepPlan p = planFootstep(g, r, ctx.draw);
    if (p.outcome == PlanOutcome::kFailed && lod.planner_retry) {
        // Coarse creatures fall back to the reduced search before giving up.
        r.effort = plannerEffortReduced();
        r.effort.trajectory_tests = false;
        const FootstepPlan first = p;
        p = planFootstep(g, r, ctx.draw);
        p.rays += first.rays;
        p.relief_lo_ws = glm::min(p.relief_lo_ws, first.relief_lo_ws);
        p.relief_hi_ws = glm::max(p.relief_hi_ws, first.relief_hi_ws);
    }
    L.rejected[i] = p.rejected;
    L.relief[i] = ReliefBox{p.relief_lo_ws, p.relief_hi_ws};
    ctx.countRays(p.rays);
    if (ctx.metrics) {
        ++ctx.metrics->plans;
        ctx.metrics->plan_rays += p.rays;
    }
    return p;
}

void rescueLeg(Creature& c, const LegArrays& L, size_t i, const vec3& start, float swing_cycles,
               float extension, FootstepPlan& p, Rng& rng, const StageContext& ctx,
               bool only_clear) {
    const CreatureModel& m = *c.model;
    const LegModel& l = m.legs[i];
    const world::GroundQuery& g = *ctx.ground;
    const vec3 up = c.ctrl.up_ws;
    const GaitParams& gp = c.gait;
    if (p.outcome == PlanOutcome::kFailed && extension > 0.93f) {
        p = planLeg(c, L, i, start, swing_cycles, true, rng, ctx);
        if (p.outcome != PlanOutcome::kFailed) ctx.failure(c);
    }
    if (p.outcome != PlanOutcome::kFailed || extension <= 1.0f) return;
    const BodyTransform& t = L.body[l.body_segment];
    const vec3 rest = restFoot(l, t, gp.feet_spacing);
    const world::RayHit h = g.groundBelow(rest, up, l.reach_m, l.reach_m);
    ctx.countRays(1);
    p.outcome = PlanOutcome::kWidened;
    if (h.hit && isFinite(h.point_ws) && h.tag != world::SurfaceTag::kForbidden) {
        // Over whatever lies between (a stair's riser just in front of the foot): the
        // lowest arc of one, two or three step heights that clears, else the highest.
        bool clear = false;
        for (float k : {1.0f, 2.0f, 3.0f}) {
            p.curve = makeSwingCurve(start, h.point_ws, up, k * gp.step_height_m, vec3(0.0f));
            uint32_t r = 0;
            clear = swingStillValid(g, p.curve, 0.0f, h.geometry_id, l.clearance_radius_m, kPi,
                                    true, &r);
            ctx.countRays(r);
            if (clear) break;
        }
        p.footprint_ws = h.point_ws;
        p.normal_ws = h.normal_ws;
        p.geometry_id = h.geometry_id;
        if (!clear && only_clear) {
            // Up off the ground instead, two step heights over its rest foot, if nothing
            // is there (beetles' front knees stayed in a stair's riser, every arc onto the
            // step blocked by the riser they were against).
            const vec3 held = rest + up * (2.0f * gp.step_height_m);
            world::Ray above_held;
            above_held.origin_ws = held + up * l.reach_m;
            above_held.direction_ws = -up;
            above_held.t_max_m = l.reach_m;
            ctx.countRays(1);
            if (g.raycast(above_held).hit) {
                p.outcome = PlanOutcome::kFailed;
                return;
            }
            p.curve = makeSwingCurve(start, held, up, gp.step_height_m, vec3(0.0f));
            p.footprint_ws = held;
            p.normal_ws = up;
            p.geometry_id = world::kNoGeometry;
        }
    } else if (only_clear) {
        p.outcome = PlanOutcome::kFailed;
        return;
    } else {
        // No walkable ground there either (a forbidden crate under the rest foot): the leg
        // is held up over its rest foot, off the ground, rather than left stretched toward
        // a foothold it lost (a centipede beside the playground's red crate kept a foot 8
        // reaches away for a minute, retrying).
        const vec3 held = rest + up * gp.step_height_m;
        p.curve = makeSwingCurve(start, held, up, gp.step_height_m, vec3(0.0f));
        p.footprint_ws = held;
        p.normal_ws = up;
        p.geometry_id = world::kNoGeometry;
    }
    ctx.failure(c);
}

void acceptPlan(const LegArrays& L, size_t i, const FootstepPlan& p, float swing_cycles,
                const world::GroundQuery& g) {
    L.curve[i] = p.curve;
    L.target_geom[i] = p.geometry_id;
    L.flags[i] |= kLegSwing;
    L.flags[i] &= ~kLegTargetMoving;
    if (p.geometry_id != world::kNoGeometry && g.geometryMoves(p.geometry_id)) {
        L.flags[i] |= kLegTargetMoving;
        L.target_ls[i] =
            transformPoint(glm::inverse(g.geometryTransform(p.geometry_id)), p.footprint_ws);
    }
    L.swing_progress[i] = 0.0f;
    L.swing_cycles[i] = swing_cycles;
    L.plan_version[i] = uint32_t(g.staticVersion());
}

}  // namespace tarsus::loco
