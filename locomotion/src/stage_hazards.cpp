// Stage 4, hazards: moving geometry. A planted foot that a moving obstacle is about to
// run over lifts now (whatever the support or a failed plan's wait); planted feet and
// swing targets on moving geometry are carried with it; when most planted feet ride a
// moving platform the body rides along, and the feet off it that the ride takes out of
// reach lift.

#include <algorithm>

#include "frame.h"

namespace tarsus::loco {
namespace {

// A planted foot lifts when a moving obstacle will reach it (or its last segment) within
// this many of its swing durations: it rises slowly at first (ease-in), so a foot that
// lifted with 0.6 of a swing to spare still had its shin hit.
constexpr float kHazardLead = 1.0f;
// A foot off the platform a riding body carries away lifts beyond this fraction of its
// reach (the pelvis keeps other planted feet within 0.985 of it).
constexpr float kRideLiftReach = 0.98f;

void liftNow(const Creature& c, const LegArrays& L, size_t i) {
    L.flags[i] |= kLegLiftRequest;
    L.swing_cycles[i] = urgentSwingCycles(c.duty);
    L.retry_cycles[i] = 0.0f;
}

void hazardsOf(Creature& c, const LegArrays& L, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    const size_t n = m.legs.size();
    const world::GroundQuery& g = *ctx.ground;
    const vec3 up = c.ctrl.up_ws;
    c.riding = false;
    if (!lodProfile(c.lod).legs) return;
    vec3 carried(0.0f);
    int on_moving = 0, planted = 0;
    // Only a hazard that can reach some foot of this creature within the lead time is
    // looked at leg by leg.
    const float horizon =
        kHazardLead * urgentSwingCycles(c.duty) / c.swing_tempo_hz + 2.0f * ctx.dt_s;
    const bool hazard_near = hazardNearCreature(c, L, g.movingHazards(), horizon);
    for (size_t i = 0; i < n; ++i) {
        if (hazard_near && !(L.flags[i] & (kLegSwing | kLegLiftRequest)) &&
            legThreatened(c, L, i, ctx))
            liftNow(c, L, i);
        if (!(L.flags[i] & kLegSwing)) ++planted;
        if ((L.flags[i] & kLegPlantedMoving) && !(L.flags[i] & kLegSwing)) {
            const vec3 now =
                transformPoint(g.geometryTransform(L.planted_geom[i]), L.planted_ls[i]);
            carried += now - L.planted_ws[i];
            ++on_moving;
            L.planted_ws[i] = now;
            // Carried out of reach: the foot lifts this frame (the gait stage would lift
            // it next frame, after a frame of dragging), whatever a failed plan's wait.
            if (!(L.flags[i] & kLegLiftRequest) &&
                glm::length(now - hipOf(m.legs[i], L)) > m.legs[i].reach_m)
                liftNow(c, L, i);
        }
        if ((L.flags[i] & kLegTargetMoving) && (L.flags[i] & kLegSwing))
            L.curve[i].target_ws =
                transformPoint(g.geometryTransform(L.target_geom[i]), L.target_ls[i]);
    }
    if (on_moving == 0 || 2 * on_moving < planted) return;
    const vec3 d = projectOnPlane(carried / float(on_moving), up);
    if (isFinite(d)) {
        c.ctrl.root_ws += d;
        for (uint32_t k = 0; k < m.segment_count; ++k) L.body[k].position_ws += d;
        for (uint32_t k = 0; k < c.trail_count; ++k) L.trail_ws[k] += d;
        c.riding = glm::dot(d, d) > 0.0f;
    }
    // Feet off the platform that the ride took (nearly) out of reach lift now: the pelvis
    // does not pull a riding body back toward them, so a foot beyond its reach bound
    // would slide (a crab's foot left at 1.015 of its reach slid 2.5 mm).
    for (size_t i = 0; i < n && c.riding; ++i) {
        const LegModel& l = m.legs[i];
        if ((L.flags[i] & (kLegSwing | kLegLiftRequest | kLegPlantedMoving)) ||
            glm::length(L.planted_ws[i] - hipOf(l, L)) <= kRideLiftReach * l.reach_m)
            continue;
        liftNow(c, L, i);
    }
}

}  // namespace

bool hazardNearCreature(const Creature& c, const LegArrays& L,
                        std::span<const world::MovingHazard> hazards, float horizon_s) {
    const CreatureModel& m = *c.model;
    // The creature's extent: its farthest rest foot plus a leg, and the body behind.
    float extent = m.radius_m;
    for (const LegModel& l : m.legs) extent = std::max(extent, m.radius_m + l.reach_m);
    extent += float(m.segment_count - 1) * m.desc.body.segment_spacing_m;
    const vec3 centre = L.body[0].position_ws;
    for (const world::MovingHazard& h : hazards) {
        const float reach = glm::length(h.pointVelocity(centre)) * horizon_s + h.radius_m + extent;
        if (!(glm::length(h.center_ws - centre) > reach)) return true;
    }
    return false;
}

bool legThreatened(const Creature& c, const LegArrays& L, size_t i, const StageContext& ctx) {
    const world::GroundQuery& g = *ctx.ground;
    const std::span<const world::MovingHazard> hazards = g.movingHazards();
    if (hazards.empty()) return false;
    const LegModel& l = c.model->legs[i];
    const vec3 up = c.ctrl.up_ws;
    const float swing_s = urgentSwingCycles(c.duty) / c.swing_tempo_hz;
    const float horizon = kHazardLead * swing_s + 2.0f * ctx.dt_s;
    const vec3 ankle = L.joints_ws[l.joint_begin + l.bone_count - 1];
    const vec3 foot = L.planted_ws[i];
    // The foot and its last segment are tested (a slanted shin crosses the path of a
    // roller that passes beside the foot): the foot, and a quarter, half and three
    // quarters of the way up the segment.
    uint32_t r = 0;
    bool hit =
        hazardRunsOver(g, hazards, foot, up, l.foot_radius_m, horizon, L.planted_geom[i], &r);
    for (float t = 0.25f; t < 1.0f && !hit; t += 0.25f)
        hit = hazardRunsOver(g, hazards, foot + (ankle - foot) * t, up, l.clearance_radius_m,
                             horizon, L.planted_geom[i], &r);
    ctx.countRays(r);
    return hit;
}

void stageHazards(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) hazardsOf(t.creatures[k], b.legsOf(k), ctx);
}

}  // namespace tarsus::loco
