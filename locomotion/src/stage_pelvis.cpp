// Stage 7, pelvis: the body's height and tilt from the ground under it (rays along the
// body's axis) and the plane of the planted feet, spring-damped with a bounded vertical
// acceleration (pelvis.cpp), held above a floor (no hip below the ground under its leg's
// first joint) that it rises to at that bound; then the legs bound the body: no hip of
// the front segment farther from its planted foot than the leg can reach.

#include <algorithm>
#include <cmath>
#include <limits>

#include "frame.h"

namespace tarsus::loco {
namespace {

// A planted foot stays within this fraction of its leg's reach from the hip: FABRIK
// converges slowly on a nearly straight leg (at 0.998 of the reach a foot slid 0.15 mm).
constexpr float kReachBound = 0.985f;
// The body rises to keep each hip above the ground under its leg's first joint, less
// this fraction of the first segment's length (that segment can tilt up from the hip)...
constexpr float kHipFloorLift = 0.5f;
// ... but never so high that a planted foot ends farther than this fraction of its reach.
constexpr float kHipRaiseReach = 0.97f;

void pelvisOf(Creature& c, const LegArrays& L, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    const LodProfile& lod = lodProfile(c.lod);
    const world::GroundQuery& g = *ctx.ground;
    const vec3 up = c.ctrl.up_ws;
    const vec3 fwd = headingDirection(c.ctrl, c.ctrl.heading_rad);
    float heights[3];
    size_t nh = 0;
    vec3 normal(0.0f);
    const float probe = std::max(std::min(0.5f, 20.0f * m.desc.body.standing_height_m),
                                 3.0f * m.desc.body.standing_height_m);
    uint64_t rays = 0;
    const int samples = std::clamp(lod.body_samples, 1, 3);
    if (c.frame % lod.body_ray_period == 0) {
        // The ground under the body's axis (the centre, and half the front segment's
        // length ahead and behind): lod.body_rays of the samples are cast this frame, in
        // turn, and the others kept from the frames before (the body moves a few mm a
        // frame; the pelvis's spring smooths far more than that).
        const float offs[3] = {0.0f, m.half_length_m, -m.half_length_m};
        const vec3 base = c.ctrl.root_ws + up * c.pelvis.height_m;
        for (int r = 0; r < std::min(lod.body_rays, samples); ++r) {
            const int k = c.body_ground_next % samples;
            c.body_ground_next = uint8_t((k + 1) % samples);
            world::Ray ray;
            ray.origin_ws = base + fwd * offs[k] + up * (probe * 0.5f);
            ray.direction_ws = -up;
            ray.t_max_m = probe * 0.5f + probe + c.pelvis.height_m;
            const world::RayHit h = g.raycast(ray);
            ++rays;
            if (h.hit && h.tag == world::SurfaceTag::kWalkable && isFinite(h.point_ws)) {
                c.body_ground_h[k] = glm::dot(h.point_ws, up);
                c.body_ground_n[k] = h.normal_ws;
                c.body_ground_valid |= uint8_t(1u << k);
            } else {
                c.body_ground_valid &= uint8_t(~(1u << k));
            }
        }
        const float root_h = glm::dot(c.ctrl.root_ws, up);
        for (int k = 0; k < samples; ++k) {
            if (!(c.body_ground_valid & (1u << k))) continue;
            heights[nh++] = c.body_ground_h[k] - root_h;
            normal += c.body_ground_n[k];
        }
    }
    std::vector<vec3>& feet = ctx.scratch->feet3;
    feet.clear();
    size_t swing = 0;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        if (L.flags[i] & kLegSwing) {
            ++swing;
            continue;
        }
        if (m.legs[i].body_segment < 2 && lod.stance_feet_plane) feet.push_back(L.planted_ws[i]);
    }
    PelvisInput in;
    in.root_ws = c.ctrl.root_ws;
    in.up_ws = up;
    in.forward_ws = fwd;
    in.ground_heights_m = std::span<const float>(heights, nh);
    in.have_ground = nh > 0;
    in.ground_normal_ws = nh > 0 ? safeNormalize(normal, up) : up;
    in.stance_feet_ws = feet;
    in.speed_mps = glm::length(c.ctrl.velocity_ws);
    in.yaw_rate_radps = c.ctrl.yaw_rate_radps;
    in.swing_fraction = float(swing) / float(std::max<size_t>(1, m.legs.size()));
    PelvisSettings ps = m.pelvis;
    if (!lod.legs && nh == 0) {
        // Keep the height when no ray was cast this frame.
        in.ground_heights_m = {};
        in.have_ground = false;
    }
    if (lod.legs) {
        // No hip below the ground under its leg's first joint (a boulder under one side
        // of a low, wide body): the rays under the body's axis miss it, and with the hip
        // under that ground no leg solve can lift the joint out. That ground is a floor
        // for the pelvis's height, from the floors of the last ground-aware solve and
        // last frame's tilt (the tilt moves little in a frame); the pelvis rises to it at
        // its bounded acceleration, not at once (a hip's floor appears in one frame: at
        // once, the body jumped up to 12 cm in a frame, 44 g).
        const quat q_prev = L.body[0].orientation_ws;
        const float root_h = glm::dot(c.ctrl.root_ws, up);
        float floor_h = -std::numeric_limits<float>::max();
        for (size_t i = 0; i < m.legs.size(); ++i) {
            const LegModel& l = m.legs[i];
            if (l.body_segment != 0 || !(L.flags[i] & kLegHasHipFloor)) continue;
            const float lift = kHipFloorLift * m.lengths_m[l.bone_begin];
            floor_h = std::max(floor_h,
                               L.hip_floor_m[i] - lift - root_h - glm::dot(q_prev * l.hip_bs, up));
        }
        // No higher than keeps every planted foot within reach (a stretched leg would
        // drag its foot): a hip still short of its floor makes its leg step early. A
        // floor the feet forbid stops at the present height, or at the highest the feet
        // allow above it.
        const float now_h = c.pelvis.height_m;
        for (size_t i = 0; i < m.legs.size() && floor_h > now_h; ++i) {
            const LegModel& l = m.legs[i];
            if ((L.flags[i] & kLegSwing) || l.body_segment != 0) continue;
            const vec3 d = c.ctrl.root_ws + up * now_h + q_prev * l.hip_bs - L.planted_ws[i];
            const float r = kHipRaiseReach * l.reach_m, b = glm::dot(d, up);
            const float disc = b * b - glm::dot(d, d) + r * r;
            floor_h = std::min(floor_h,
                               now_h + (disc > 0.0f ? std::max(0.0f, -b + std::sqrt(disc)) : 0.0f));
        }
        if (floor_h > -std::numeric_limits<float>::max() && std::isfinite(floor_h)) {
            in.floor_m = floor_h;
            in.have_floor = true;
        }
    }
    // Where the body's height may end this frame: its acceleration within the pelvis's
    // bound, from the height and rate it entered with (the pins' move below keeps to it).
    const float dt = std::isfinite(ctx.dt_s) ? std::clamp(ctx.dt_s, 0.0f, 0.1f) : 0.0f;
    const float coast_h = c.pelvis.height_m + c.pelvis.height_rate_mps * dt;
    const float slack_h = std::max(0.0f, ps.max_accel_mps2) * dt * dt;
    const quat q = updatePelvis(ps, in, ctx.dt_s, c.pelvis);
    const float filtered_h = c.pelvis.height_m;
    if (lod.legs) {
        // Planted feet bound the body: no hip of the front segment ends up farther from
        // its planted foot than kReachBound of the leg's reach (a leg held for support
        // while the body creeps on at the lowest speed scale, or rises up a ramp, went
        // straight and its foot slid). Each offending leg pulls the body back toward its
        // foot, in turn, twice over. Feet on moving geometry are left out: they lift when
        // carried out of reach. A body riding a platform is not pulled back toward feet
        // on the ground beside it either: those lift (the pull made a beetle on the
        // playground's platform jump 5 cm back in a frame, out of its riding feet's reach).
        // A leg pinned by its knee on the ground (pinLeg) holds its hip where it was, when
        // that is close; the reach bound below still applies. Its height only within the
        // bounded acceleration (pins of alternate frames shook a beetle's body by 9 mm
        // a frame, 4.5 g); the planar part in full.
        for (size_t i = 0; i < m.legs.size() && !c.riding; ++i) {
            const LegModel& l = m.legs[i];
            if ((L.flags[i] & (kLegSwing | kLegPlantedMoving)) || l.body_segment != 0 ||
                !(L.flags[i] & kLegPinned))
                continue;
            const vec3 hip = c.ctrl.root_ws + up * c.pelvis.height_m + q * l.hip_bs;
            const vec3 back = L.pin_hip_ws[i] - hip;
            if (!isFinite(back) || glm::length(back) > 0.1f * l.reach_m) continue;
            c.ctrl.root_ws += projectOnPlane(back, up);
            c.pelvis.height_m = std::clamp(c.pelvis.height_m + glm::dot(back, up),
                                           std::min(filtered_h, coast_h - slack_h),
                                           std::max(filtered_h, coast_h + slack_h));
        }
        const float pinned_h = c.pelvis.height_m;
        for (int pass = 0; pass < 2 && !c.riding; ++pass)
            for (size_t i = 0; i < m.legs.size(); ++i) {
                const LegModel& l = m.legs[i];
                if ((L.flags[i] & (kLegSwing | kLegPlantedMoving)) || l.body_segment != 0) continue;
                const vec3 hip = c.ctrl.root_ws + up * c.pelvis.height_m + q * l.hip_bs;
                const vec3 d = L.planted_ws[i] - hip;
                const float len = glm::length(d), bound = kReachBound * l.reach_m;
                if (!(len > bound) || !std::isfinite(len)) continue;
                const vec3 pull = d * ((len - bound) / len);
                c.ctrl.root_ws += projectOnPlane(pull, up);
                c.pelvis.height_m += glm::dot(pull, up);
            }
        // The pins' move is motion: the rate carries it, so the next frame's acceleration
        // is bounded from it, as the second difference measures it. The reach bound's
        // pull is not carried (a body carried on by its own pull drew its feet on, 0.8 mm
        // of slide on the obstacle course): it is a correction, its height moves small.
        if (dt > 0.0f) c.pelvis.height_rate_mps += (pinned_h - filtered_h) / dt;
    }
    updateBody(c, L, q);
    ctx.countRays(rays);
}

}  // namespace

void stagePelvis(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) pelvisOf(t.creatures[k], b.legsOf(k), ctx);
}

}  // namespace tarsus::loco
