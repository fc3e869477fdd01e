// Stage 11, metrics: the quality metrics of every leg after its final pose this frame
// (IK error, overextension, stance slide) and a deterministic sample of penetration
// probes: the joints of one leg in kPenetrationStride each frame, legs staggered, so that
// every joint of a creature at full or reduced detail is probed every kPenetrationStride
// frames (about 4 Hz at 60 Hz: a joint that stays inside for a quarter of a second is
// seen). A probe finds the surface straight above a joint; a joint under it that is not
// under an overhang counts its shortest way out. A joint the ground's broad phase finds
// nothing above needs no probe.

#include "frame.h"

namespace tarsus::loco {
namespace {

constexpr uint32_t kPenetrationStride = 16;
// Depths up to this are recorded as measured straight down, without looking for a shorter
// way out or an overhang. unit: meter
constexpr float kPenetrationResolution_m = 1e-4f;

void metricsOf(const Creature& c, const LegArrays& L, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    const LodProfile& lod = lodProfile(c.lod);
    if (!lod.legs || !ctx.metrics || !ctx.settings->quality_metrics) return;
    MetricsBlock& mb = *ctx.metrics;
    FrameScratch& s = *ctx.scratch;
    const vec3 up = c.ctrl.up_ws;
    s.rays.clear();
    s.above.clear();
    for (size_t i = 0; i < m.legs.size(); ++i) {
        const LegModel& l = m.legs[i];
        const vec3* joints = L.joints_ws + l.joint_begin;
        const size_t nb = l.bone_count;
        const vec3 target = L.ik_target_ws[i];
        mb.ikError(double(glm::length(joints[nb] - target)) * 1e3);
        if (glm::length(target - hipOf(l, L)) > l.reach_m) ++mb.overextension;
        if (!(L.flags[i] & kLegSwing)) {
            mb.stanceSlide(double(glm::length(joints[nb] - L.planted_ws[i])) * 1e3);
        }
        if (!lod.quality_probes || (c.frame + uint32_t(i)) % kPenetrationStride != 0) continue;
        const float above = probeAbove(l);
        for (size_t k = 1; k <= nb; ++k) {
            // Nothing above a joint in a box the ground knows to be empty: no ray.
            if (ctx.ground->capsuleBoxClear(joints[k], joints[k] + up * above, 0.0f)) continue;
            world::Ray r;
            r.origin_ws = joints[k] + up * above;
            r.direction_ws = -up;
            r.t_max_m = above;
            s.rays.push_back(r);
            s.above.push_back(above);
        }
    }
    if (s.rays.empty()) return;
    const world::GroundQuery& g = *ctx.ground;
    s.hits.resize(s.rays.size());
    g.raycastBatch(s.rays, s.hits);
    uint64_t rays = s.rays.size();
    for (size_t k = 0; k < s.rays.size(); ++k) {
        if (!s.hits[k].hit || !(s.hits[k].distance_m < s.above[k])) continue;
        const float depth = s.above[k] - s.hits[k].distance_m;
        // Within the metric's resolution (a foot on the ground finds it a rounding above
        // or below): the depth as it is, with no ray; the way out cannot be longer.
        if (depth <= kPenetrationResolution_m) {
            mb.penetration(double(depth) * 1e3, double(depth) * 1e3);
            continue;
        }
        const vec3 joint = s.rays[k].origin_ws - up * s.above[k];
        if (!underOverhang(g, joint, up, depth, &rays))
            mb.penetration(double(depthInside(g, joint, up, depth, &rays)) * 1e3,
                           double(depth) * 1e3);
    }
    ctx.countRays(rays);
}

}  // namespace

void stageMetrics(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) metricsOf(t.creatures[k], b.legsOf(k), ctx);
}

}  // namespace tarsus::loco
