// Stage 12, debug draw (serial steps with a DebugDraw sink only): support polygons,
// fitted planes, planned footprints and swing trajectories, LOD colours. And the pose
// hash of a creature (body transforms, joints, leg states), for determinism checks.

#include "frame.h"

namespace tarsus::loco {

void stageDebugDraw(const Block& b, const StageContext& ctx) {
    if (!ctx.draw) return;
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) {
        const Creature& c = t.creatures[k];
        drawCreature(c, b.legsOf(k), *ctx.draw);
    }
}

void drawCreature(const Creature& c, const LegArrays& L, DebugDraw& draw,
                  const DebugDrawOptions& o) {
    const CreatureModel& m = *c.model;
    static const Color kLod[4] = {rgba(60, 220, 60), rgba(240, 220, 40), rgba(240, 140, 40),
                                  rgba(120, 120, 120)};
    const Color lod = kLod[int(c.lod) & 3];
    if (o.lod) draw.sphere(L.body[0].position_ws, 0.5f * m.half_length_m, lod);
    // Support polygon: planted feet in leg order around the body.
    vec3 prev(0.0f), first(0.0f);
    bool have = false;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        if (L.flags[i] & kLegSwing) {
            if (!o.planned) continue;
            vec3 p0 = L.curve[i].at(0.0f);
            for (int k = 1; k <= 10; ++k) {
                const vec3 p1 = L.curve[i].at(float(k) / 10.0f);
                draw.line(p0, p1, rgba(80, 160, 255));
                p0 = p1;
            }
            draw.sphere(L.curve[i].target_ws, m.legs[i].foot_radius_m, rgba(255, 255, 255));
            continue;
        }
        if (have && o.support)
            draw.line(prev, L.planted_ws[i], rgba(255, 200, 0));
        else
            first = L.planted_ws[i];
        prev = L.planted_ws[i];
        have = true;
    }
    if (o.support) {
        if (have) draw.line(prev, first, rgba(255, 200, 0));
        // Fitted plane: its normal, and a square in it around the body.
        const vec3 p = L.body[0].position_ws, n = c.pelvis.normal_ws;
        draw.line(p, p + n * m.leg_span_m, rgba(200, 80, 255));
        const vec3 a = anyPerpendicular(safeNormalize(n, c.ctrl.up_ws)) * m.leg_span_m;
        const vec3 b = glm::cross(safeNormalize(n, c.ctrl.up_ws), a);
        const float drop = glm::dot(p - L.planted_ws[0], n);
        const vec3 q = p - n * (have ? drop : 0.0f);
        draw.line(q + a + b, q - a + b, rgba(200, 80, 255));
        draw.line(q - a + b, q - a - b, rgba(200, 80, 255));
        draw.line(q - a - b, q + a - b, rgba(200, 80, 255));
        draw.line(q + a - b, q + a + b, rgba(200, 80, 255));
    }
    if (o.lod) draw.text(L.body[0].position_ws + c.ctrl.up_ws * m.leg_span_m, lodName(c.lod), lod);
}

void hashCreature(const Creature& c, const LegArrays& L, Hasher& h) {
    const CreatureModel& m = *c.model;
    h.value(c.id);
    for (uint32_t k = 0; k < m.segment_count; ++k) {
        h.value(L.body[k].position_ws);
        h.value(L.body[k].orientation_ws);
    }
    for (uint32_t j = 0; j < m.joint_count; ++j) h.value(L.joints_ws[j]);
    for (uint32_t b = 0; b < m.bone_count; ++b) h.value(L.frames_ws[b]);
    for (size_t i = 0; i < m.legs.size(); ++i) {
        h.value(uint8_t(L.flags[i] & kLegSwing));
        h.value(L.planted_ws[i]);
    }
}

}  // namespace tarsus::loco
