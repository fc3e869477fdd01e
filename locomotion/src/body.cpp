// Creatures outside the frame: spawning at rest, the segmented body's trail, level of
// detail changes and blended gait changes.

#include <algorithm>
#include <cmath>

#include "frame.h"

namespace tarsus::loco {
namespace {

// Body segments k >= 1 follow the front segment's path, sampled into a ring (the trail).
void updateSegments(Creature& c, const LegArrays& L) {
    const CreatureModel& m = *c.model;
    if (m.segment_count <= 1) return;
    const vec3 head = L.body[0].position_ws;
    // Record a sample when the head moved far enough from the newest one.
    const uint32_t cap = m.trail_capacity;
    auto sample = [&](uint32_t back) -> uint32_t { return (c.trail_head + cap - back) % cap; };
    if (c.trail_count == 0 || glm::length(head - L.trail_ws[c.trail_head]) >= m.trail_spacing_m) {
        c.trail_head = (c.trail_head + 1) % cap;
        L.trail_ws[c.trail_head] = head;
        L.trail_up_ws[c.trail_head] = L.body[0].orientation_ws * vec3(0, 1, 0);
        c.trail_count = std::min(cap, c.trail_count + 1);
    }
    const float spacing = m.desc.body.segment_spacing_m;
    vec3 prev_pos = head;
    for (uint32_t k = 1; k < m.segment_count; ++k) {
        const float want = float(k) * spacing;
        // Walk back along head → samples.
        float acc = 0.0f;
        vec3 a = head, up_a = L.body[0].orientation_ws * vec3(0, 1, 0);
        vec3 pos = a, up = up_a;
        bool found = false;
        for (uint32_t s = 0; s < c.trail_count; ++s) {
            const vec3 b = L.trail_ws[sample(s)];
            const vec3 up_b = L.trail_up_ws[sample(s)];
            const float seg = glm::length(b - a);
            if (acc + seg >= want && seg > 1e-9f) {
                const float t = (want - acc) / seg;
                pos = a + (b - a) * t;
                up = safeNormalize(up_a + (up_b - up_a) * t, up_a);
                found = true;
                break;
            }
            acc += seg;
            a = b;
            up_a = up_b;
        }
        if (!found) {
            // Trail shorter than needed: extend straight behind the last point.
            const vec3 back = -(L.body[0].orientation_ws * vec3(0, 0, 1));
            pos = a + back * (want - acc);
            up = up_a;
        }
        const vec3 fwd =
            safeNormalize(prev_pos - pos, L.body[k - 1].orientation_ws * vec3(0, 0, 1));
        L.body[k].position_ws = pos;
        L.body[k].orientation_ws = glm::normalize(glm::quat_cast(frameFromUpForward(up, fwd)));
        prev_pos = pos;
    }
}

void resetLegsToRest(Creature& c, const LegArrays& L, const world::GroundQuery& g) {
    const CreatureModel& m = *c.model;
    const float spacing = c.gait_to.feet_spacing;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        const LegModel& l = m.legs[i];
        const BodyTransform& t = L.body[l.body_segment];
        vec3 foot = restFoot(l, t, spacing);
        // The rest foot goes onto the ground under it, if the leg reaches that ground from
        // its hip. Ground out of reach (a foot over a ledge's drop) would leave the leg
        // stretched through the ledge toward it, a foot no arc can leave; such a foot
        // stays at rest, in the air, and finds ground with its first step.
        world::RayHit h = g.groundBelow(foot, c.ctrl.up_ws, l.reach_m, l.reach_m);
        if (h.hit && !(glm::length(h.point_ws - bodyPoint(t, l.hip_bs)) <= l.reach_m))
            h = world::RayHit{};
        if (h.hit && isFinite(h.point_ws)) foot = h.point_ws;
        L.flags[i] = 0;
        L.stall_level[i] = 0;
        L.stance_cycles[i] = 1.0f;
        L.swing_progress[i] = 0.0f;
        L.swing_cycles[i] = 0.3f;
        L.retry_cycles[i] = 0.0f;
        L.hip_floor_m[i] = 0.0f;
        L.clear_hip_ws[i] = L.pin_hip_ws[i] = vec3(0.0f);
        L.planted_ws[i] = foot;
        L.planted_geom[i] = h.hit ? h.geometry_id : world::kNoGeometry;
        L.target_geom[i] = L.planted_geom[i];
        if (h.hit && g.geometryMoves(h.geometry_id)) {
            L.flags[i] |= kLegPlantedMoving;
            L.planted_ls[i] =
                transformPoint(glm::inverse(g.geometryTransform(h.geometry_id)), foot);
        }
        L.curve[i] = makeSwingCurve(foot, foot, c.ctrl.up_ws, 0.0f, vec3(0.0f));
        L.ik_target_ws[i] = foot;
        for (uint32_t k = 0; k <= l.bone_count; ++k)
            L.joints_ws[l.joint_begin + k] = bodyPoint(t, m.rest_joints_bs[l.joint_begin + k]);
        for (uint32_t k = 0; k < l.bone_count; ++k)
            L.frames_ws[l.bone_begin + k] =
                glm::normalize(t.orientation_ws * m.rest_frames_bs[l.bone_begin + k]);
        L.prev_target_ws[i] = vec3(0.0f);
        L.bend[i] = m.ik_legs[i].restState();
        L.solve_error_m[i] = 0.0f;
    }
}

}  // namespace

// The pose on the front segment's path `behind_m` behind the head (negative: ahead of
// it, extrapolated along the current velocity).
BodyTransform trailPose(const Creature& c, const LegArrays& L, float behind_m) {
    const CreatureModel& m = *c.model;
    const vec3 head = L.body[0].position_ws;
    const vec3 head_up = L.body[0].orientation_ws * vec3(0, 1, 0);
    const vec3 head_fwd = L.body[0].orientation_ws * vec3(0, 0, 1);
    BodyTransform t = L.body[0];
    if (behind_m <= 0.0f) {
        const vec3 dir = safeNormalize(c.ctrl.velocity_ws, head_fwd);
        t.position_ws = head - dir * behind_m;
        return t;
    }
    const uint32_t cap = std::max(1u, m.trail_capacity);
    float acc = 0.0f;
    vec3 a = head, up_a = head_up;
    for (uint32_t s = 0; s < c.trail_count; ++s) {
        const uint32_t idx = (c.trail_head + cap - s) % cap;
        const vec3 b = L.trail_ws[idx];
        const float seg = glm::length(b - a);
        if (acc + seg >= behind_m && seg > 1e-9f) {
            const float u = (behind_m - acc) / seg;
            const vec3 up = safeNormalize(up_a + (L.trail_up_ws[idx] - up_a) * u, head_up);
            t.position_ws = a + (b - a) * u;
            t.orientation_ws = glm::normalize(
                glm::quat_cast(frameFromUpForward(up, safeNormalize(a - b, head_fwd))));
            return t;
        }
        acc += seg;
        a = b;
        up_a = L.trail_up_ws[idx];
    }
    t.position_ws = a - head_fwd * (behind_m - acc);
    return t;
}

BodyTransform predictSegment(const Creature& c, const LegArrays& L, uint32_t segment,
                             float ahead_s) {
    const PredictedPose p = predictPose(c.ctrl, ahead_s);
    const BodyTransform& now = L.body[0];
    BodyTransform head = now;
    head.position_ws = now.position_ws + (p.root_ws - c.ctrl.root_ws);
    head.orientation_ws = glm::normalize(
        glm::angleAxis(p.heading_rad - c.ctrl.heading_rad, c.ctrl.up_ws) * now.orientation_ws);
    if (segment == 0) return head;
    // After the head has moved d, segment k is where its path was k * spacing - d behind
    // the head, facing the segment ahead of it (as updateSegments places it: a hip beside
    // the axis moves with the segment's heading, and the path's own tangent is off by the
    // bend between two segments).
    const float d = glm::length(p.root_ws - c.ctrl.root_ws);
    const float spacing = c.model->desc.body.segment_spacing_m;
    BodyTransform t = trailPose(c, L, float(segment) * spacing - d);
    const vec3 ahead = segment == 1 ? head.position_ws
                                    : trailPose(c, L, float(segment - 1) * spacing - d).position_ws;
    const vec3 fwd = t.orientation_ws * vec3(0, 0, 1);
    t.orientation_ws = glm::normalize(glm::quat_cast(frameFromUpForward(
        t.orientation_ws * vec3(0, 1, 0), safeNormalize(ahead - t.position_ws, fwd))));
    return t;
}

// Body (front segment) transform from the controller and pelvis.
void updateBody(Creature& c, const LegArrays& L, const quat& orientation) {
    L.body[0].position_ws = c.ctrl.root_ws + c.ctrl.up_ws * c.pelvis.height_m;
    L.body[0].orientation_ws = orientation;
    updateSegments(c, L);
    // (Levels that solve no leg read no chain: they are derived again on waking.)
    if (lodProfile(c.lod).legs) updateLegRoots(c, L);
}

void initCreature(Creature& c, const LegArrays& L, const GaitDesc& gait, const SpawnDesc& at,
                  const world::GroundQuery& g) {
    const CreatureModel& m = *c.model;
    ControllerState& s = c.ctrl;
    s.up_ws = safeNormalize(at.up_ws, vec3(0, 1, 0));
    s.ref_forward_ws = referenceForward(s.up_ws);
    s.root_ws = isFinite(at.position_ws) ? at.position_ws : vec3(0.0f);
    s.heading_rad = std::isfinite(at.heading_rad) ? wrapAngle(at.heading_rad) : 0.0f;
    s.desired_heading_rad = s.heading_rad;
    s.mode = DriveMode::kStand;
    c.gait_from = c.gait_to = c.gait = gaitParams(gait, m.leg_span_m);
    c.gait_blend = 1.0f;
    std::vector<float> offsets(m.legs.size());
    gaitPhaseOffsets(gait.pattern, m.desc.legs, gait.phase_offsets, offsets);
    for (size_t i = 0; i < m.legs.size(); ++i) L.offset_from[i] = L.offset_to[i] = offsets[i];
    c.phase = Rng(c.seed).uniform();
    c.duty = c.gait_to.duty_slow;
    c.tempo_hz = c.gait_to.tempo_min_hz;
    // Pelvis on the ground under the spawn point.
    // Probe lengths scale with the body (a cap for big creatures, so that a mite does not
    // probe from a meter above).
    const float probe = std::max(std::min(1.0f, 40.0f * m.desc.body.standing_height_m),
                                 4.0f * m.desc.body.standing_height_m);
    const world::RayHit h = g.groundBelow(s.root_ws, s.up_ws, probe, probe);
    const float ground_h = h.hit ? glm::dot(h.point_ws - s.root_ws, s.up_ws) : 0.0f;
    c.pelvis.height_m = ground_h + m.desc.body.standing_height_m;
    c.pelvis.height_rate_mps = 0.0f;
    c.pelvis.normal_ws = s.up_ws;
    const quat q = glm::normalize(
        glm::quat_cast(frameFromUpForward(s.up_ws, headingDirection(s, s.heading_rad))));
    L.body[0].position_ws = s.root_ws + s.up_ws * c.pelvis.height_m;
    L.body[0].orientation_ws = q;
    if (m.segment_count > 1) {
        // A straight trail behind the head, on the ground.
        const vec3 back = -(q * vec3(0, 0, 1));
        c.trail_count = 0;
        c.trail_head = m.trail_capacity - 1;
        for (uint32_t k = m.trail_capacity; k-- > 0;) {
            vec3 p = L.body[0].position_ws + back * (float(k) * m.trail_spacing_m);
            const world::RayHit th = g.groundBelow(p, s.up_ws, probe, probe);
            if (th.hit) p = th.point_ws + s.up_ws * m.desc.body.standing_height_m;
            c.trail_head = (c.trail_head + 1) % m.trail_capacity;
            L.trail_ws[c.trail_head] = p;
            L.trail_up_ws[c.trail_head] = s.up_ws;
            ++c.trail_count;
        }
    }
    updateBody(c, L, q);
    resetLegsToRest(c, L, g);
    // Fit the legs onto their planted feet, as a frame would (limits first, the
    // unconstrained fallback when they stall): 50 constrained iterations that stall cost
    // more than the rest of a 100,000-creature spawn.
    ik::FabrikSettings fs;
    fs.max_iterations = 10;
    fs.tolerance_m = kIkTolerance;
    updateLegRoots(c, L);
    for (size_t i = 0; i < m.legs.size(); ++i) {
        const ik::ChainView ch = legChain(c, L, i);
        bool fell_back = false;
        (void)solveLeg(LegSolve::kConstrained, fs, ch, L.planted_ws[i], &fell_back);
        if (fell_back) L.flags[i] |= kLegLimitsStalled;
    }
}

void setCreatureLod(Creature& c, const LegArrays& L, LodLevel level, const world::GroundQuery& g) {
    if (level == c.lod) return;
    const bool wake = c.lod == LodLevel::kOffscreen;
    c.lod = level;
    if (level >= LodLevel::kCoarse)  // no ground-aware solve there: no pins
        for (size_t i = 0; i < c.model->legs.size(); ++i)
            L.flags[i] &= ~(kLegHasClearHip | kLegPinned);
    if (wake) {
        updateBody(c, L, L.body[0].orientation_ws);
        resetLegsToRest(c, L, g);
    }
}

void changeGait(Creature& c, const LegArrays& L, const GaitDesc& gait) {
    const CreatureModel& m = *c.model;
    const float t = smoothstep01(c.gait_blend);
    const GaitParams current = blendGaitParams(c.gait_from, c.gait_to, t);
    std::vector<float> offsets(m.legs.size());
    gaitPhaseOffsets(gait.pattern, m.desc.legs, gait.phase_offsets, offsets);
    for (size_t i = 0; i < m.legs.size(); ++i) {
        L.offset_from[i] = blendPhase(L.offset_from[i], L.offset_to[i], t);
        L.offset_to[i] = offsets[i];
    }
    c.gait_from = c.gait = current;
    c.gait_to = gaitParams(gait, m.leg_span_m);
    c.gait_blend = 0.0f;
}

const LodProfile& lodProfile(LodLevel level) {
    static const std::array<LodProfile, 4> kProfiles = [] {
        std::array<LodProfile, 4> p;
        LodProfile& full = p[size_t(LodLevel::kFull)];
        full.planner = plannerEffortFull();
        LodProfile& reduced = p[size_t(LodLevel::kReduced)];
        reduced.planner = plannerEffortReduced();
        reduced.feeler_period = 2;
        reduced.plans_per_frame = 2;
        reduced.ground_probe_travel = 0.3f;
        reduced.swing_path_test = false;
        LodProfile& coarse = p[size_t(LodLevel::kCoarse)];
        coarse.planner = plannerEffortCoarse();
        coarse.planner_retry = true;
        coarse.plans_per_frame = 1;
        coarse.feeler_period = 4;
        coarse.body_samples = 1;
        coarse.two_bone = true;
        coarse.ik_iteration_divisor = 2;
        coarse.solve_period = 2;
        coarse.ground_contact = false;
        coarse.swing_recheck = false;
        coarse.swing_path_test = false;
        coarse.quality_probes = false;
        LodProfile& off = p[size_t(LodLevel::kOffscreen)];
        off = coarse;
        off.legs = false;
        off.feelers = 0;
        off.body_ray_period = 8;
        off.stance_feet_plane = false;
        return p;
    }();
    return kProfiles[size_t(level) & 3];
}

}  // namespace tarsus::loco
