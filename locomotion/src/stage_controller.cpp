// Stage 1, the controller: obstacle avoidance (feelers), then the character controller
// (desired velocity and heading → the body's planar trajectory, within the gait's top
// speed), then the crowd's separation limit (no body closes on another's faster than
// their gap allows), then the guard that keeps the body on the ground.

#include <algorithm>
#include <cmath>

#include "frame.h"

namespace tarsus::loco {
namespace {

// The body never walks off the world: a move that leaves no ground under the body's
// centre (within the creature's climb height of the ground level under it), and none
// either side of a gap there (one body radius ahead and behind), is undone and the
// velocity stopped when it takes the body farther from where it last had ground. That is
// the terrain's edge, a crevasse wider than the body, a cliff: crowd separation or a goal
// beyond it pushed creatures over the edge in the 2,000-creature soak. The rule keeps
// holding once the body is past the edge (other stages move it by small amounts too, such
// as a pinned hip held where it was: a spider's, 0.1 mm past a cliff's edge, let it walk
// on into the void when only moves from solid ground were checked); a body with no ground
// yet (spawned over a hole) moves freely, and one past an edge may come back. Gaps
// narrower than the body stay crossable; stairs and ramps within the climb height pass.
// One ray a frame while moving on solid ground, at every level of detail (off-screen
// creatures move too).
void keepOnGround(const world::GroundQuery& ground, const CreatureModel& m, const vec3& before,
                  float ground_offset_m, Creature& c, uint64_t* rays) {
    ControllerState& s = c.ctrl;
    const vec3 step = s.root_ws - before;
    if (!(glm::dot(step, step) > 0.0f) || !isFinite(step) || !std::isfinite(ground_offset_m))
        return;
    const vec3 up = s.up_ws;
    // Probes around the level of the ground under the body (the root plus the pelvis's
    // rise over its standing height), from the climb height above it to as far below.
    const float above = m.avoidance.climb_m + ground_offset_m;
    const float below = m.avoidance.climb_m - ground_offset_m;
    const vec3 dir = safeNormalize(step, vec3(0.0f));
    const float r = m.avoidance.radius_m;
    uint32_t cast = 0;
    const auto hit = [&](const vec3& p) {
        ++cast;
        return ground.groundBelow(p, up, above, below).hit;
    };
    // Ground under the centre, or on both sides of a gap under it.
    if (hit(s.root_ws) || (hit(s.root_ws + dir * r) && hit(s.root_ws - dir * r))) {
        c.support_ws = s.root_ws;
        c.have_support = true;
    } else if (c.have_support) {
        const vec3 away = projectOnPlane(s.root_ws - c.support_ws, up);
        const vec3 was = projectOnPlane(before - c.support_ws, up);
        if (glm::dot(away, away) > glm::dot(was, was)) {
            s.root_ws = before;
            s.velocity_ws = vec3(0.0f);
        }
    }
    if (rays) *rays += cast;
}

}  // namespace

void stageController(const Block& b, const StageContext& ctx) {
    for (uint32_t k = b.begin; k < b.end; ++k) {
        Creature& c = b.tables->creatures[k];
        const LodProfile& lod = lodProfile(c.lod);
        const CreatureModel& m = *c.model;
        ControllerLimits lim = m.controller;
        const GaitParams& g = c.gait;
        // The legs cannot carry the body faster than one stride per cycle at top tempo.
        lim.max_speed_mps = std::min(lim.max_speed_mps, 0.95f * g.stride_m * g.tempo_max_hz);
        const vec3 before = c.ctrl.root_ws;
        AvoidanceSettings av = m.avoidance;
        // Feelers at the step height (never above the body), fewer at lower detail, none
        // off screen.
        av.probe_height_m = std::clamp(g.step_height_m, 0.25f * av.climb_m, 0.6f * av.climb_m);
        av.feelers = (c.frame + c.id) % lod.feeler_period == 0 ? lod.feelers : 0;
        const vec3 ground_ws =
            c.ctrl.root_ws + c.ctrl.up_ws * (c.pelvis.height_m - m.desc.body.standing_height_m);
        const uint32_t rays =
            updateAvoidance(*ctx.ground, av, c.path_ws, ground_ws, ctx.dt_s, c.ctrl, c.avoid);
        if (ctx.rays) *ctx.rays += rays;
        const float heading_before = c.ctrl.heading_rad;
        updateController(lim, c.path_ws, c.steering_ws, ctx.dt_s, c.ctrl, m.segment_count > 1);
        // Steering alone lets a goal press bodies into each other: the separation limit
        // has the last word on the velocity.
        if (ctx.separation)
            limitSeparation(*ctx.separation, k, m, before, heading_before, ctx.dt_s, c.ctrl);
        keepOnGround(*ctx.ground, m, before, c.pelvis.height_m - m.desc.body.standing_height_m, c,
                     ctx.rays);
        if (ctx.metrics)
            ctx.metrics->distance_um +=
                uint64_t(std::llround(double(glm::length(c.ctrl.root_ws - before)) * 1e6));
    }
}

}  // namespace tarsus::loco
