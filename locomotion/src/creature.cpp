// One creature through the frame: controller → gait → planner → pelvis → IK.
//
// Design note. This file is the per-creature state machine of Abdul Karim et al. 2013:
// the gait (gait.cpp) says when a leg should lift; lift-off is granted only when the
// remaining planted feet keep the body statically supported (or when no order would be
// safer), and at least a tripod stays down for 6 legs or more. A granted lift-off calls
// the footstep planner (planner.cpp) with the hip predicted at touch-down by the
// controller (controller.cpp); a failed plan keeps the foot planted, slows the body and
// retries shortly after. During the swing the foot follows the chosen Bézier arc with
// smoothstep (ease-in / ease-out) timing; the target and the rest of the arc are
// re-checked against the world (one ray, and a clearance test every few frames) and the
// step is re-planned from the foot's current position when a moving obstacle has
// invalidated it. At touch-down the foot snaps exactly onto the chosen point, and from
// then on the IK target is that planted point, carried by its geometry's transform when
// it stands on a moving platform: nothing makes a planted foot slide. Legs are solved by
// FABRIK (ik/) from the last frame's pose, shifted with the hip, every frame as the level
// of detail allows; coarse creatures solve every other frame and interpolate between.

#include "creature.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tarsus::loco {
namespace {

constexpr float kIkTolerance = 1e-5f;  // 0.01 mm. unit: meter
// Quality metrics probe the joints of one leg in kPenetrationStride per frame (legs
// staggered), so every joint is probed every kPenetrationStride frames (15 Hz at 60 Hz).
constexpr uint32_t kPenetrationStride = 4;
// A planted foot stays within this fraction of its leg's reach from the hip: FABRIK
// converges slowly on a nearly straight leg (at 0.998 of the reach a foot slid 0.15 mm).
constexpr float kReachBound = 0.985f;
// The body rises to keep each hip above the ground under its leg's first joint, less
// this fraction of the first segment's length (that segment can tilt up from the hip)...
constexpr float kHipFloorLift = 0.5f;
// ... but never so high that a planted foot ends farther than this fraction of its reach.
constexpr float kHipRaiseReach = 0.97f;
// A swinging leg whose joints cannot clear the ground with the foot on the arc keeps the
// cleared pose if its foot stays within this fraction of the reach from the arc.
constexpr float kSwingLiftSlack = 0.25f;
// A swing target on moving geometry carried farther than this many reaches from the hip
// is re-planned.
constexpr float kCarriedAwayReach = 1.2f;
// A planted foot lifts when a moving obstacle will reach it (or its last segment) within
// this many of its swing durations: it rises slowly at first (ease-in), so a foot that
// lifted with 0.6 of a swing to spare still had its shin hit.
constexpr float kHazardLead = 1.0f;
// Gait cycles after which a leg held down for static support lifts anyway.
constexpr float kMaxHeldCycles = 1.5f;
// A joint of a planted leg pressed against the ground (within 1% of the reach of its
// floor) whose two sub-chains, hip to joint and joint to foot, span more than this
// fraction of the reach has no room left to rise: the body stops carrying the hip away
// from the foot (an ant's knee on a boulder's shoulder, pushed out each frame until the
// leg ran out of bend, then left 17 mm inside).
constexpr float kPinRoom = 0.97f;

vec3 transformPoint(const mat4& m, const vec3& p) { return vec3(m * vec4(p, 1.0f)); }

vec3 bodyPoint(const BodyTransform& t, const vec3& p_bs) {
    return t.position_ws + t.orientation_ws * p_bs;
}

// 2D coordinates in the plane perpendicular to up.
struct PlaneBasis {
    vec3 e1, e2;
    explicit PlaneBasis(const vec3& up) : e1(anyPerpendicular(up)), e2(glm::cross(up, e1)) {}
    vec2 operator()(const vec3& p) const { return vec2(glm::dot(p, e1), glm::dot(p, e2)); }
};

float settleTempo(const GaitParams& g) { return std::clamp(2.0f, g.tempo_min_hz, g.tempo_max_hz); }

LegSolve legSolveKind(IkSolverKind k) {
    switch (k) {
        case IkSolverKind::kConstrainedFabrik: return LegSolve::kConstrained;
        case IkSolverKind::kUnconstrainedFabrik: return LegSolve::kUnconstrained;
        case IkSolverKind::kTwoBone: return LegSolve::kTwoBone;
    }
    return LegSolve::kConstrained;
}

// Rest foot of leg i in world space for a body transform, spacing applied.
vec3 restFoot(const LegModel& l, const BodyTransform& t, float spacing) {
    const vec3 d = l.rest_foot_bs - l.hip_bs;
    return bodyPoint(t, l.hip_bs + vec3(d.x * spacing, d.y, d.z * spacing));
}

}  // namespace

size_t CreatureModel::bytes() const {
    size_t b = sizeof(CreatureModel) + legs.capacity() * sizeof(LegModel) +
               lengths_m.capacity() * sizeof(float) + radii_m.capacity() * sizeof(float) +
               constraints.capacity() * sizeof(ik::JointConstraint) +
               rest_joints_bs.capacity() * sizeof(vec3) + rest_frames_bs.capacity() * sizeof(quat);
    for (const LegDesc& l : desc.legs)
        b += sizeof(LegDesc) + l.segments.capacity() * sizeof(SegmentDesc);
    b += desc.body.parts.capacity() * sizeof(BodyPartDesc);
    return b;
}

Result<std::shared_ptr<const CreatureModel>> buildCreatureModel(const CreatureDesc& desc) {
    if (Status s = validateCreature(desc); !s) return Error{s.error()};
    auto m = std::make_shared<CreatureModel>();
    m->desc = desc;
    m->segment_count = desc.body.segment_count;
    uint32_t bones = 0, joints = 0;
    for (const LegDesc& l : desc.legs) {
        LegModel lm;
        lm.body_segment = l.body_segment;
        lm.side = l.side == Side::kLeft ? -1.0f : l.side == Side::kRight ? 1.0f : 0.0f;
        lm.hip_bs = l.hip_bs;
        lm.rest_foot_bs = l.rest_foot_bs;
        lm.bend_hint_bs = safeNormalize(l.bend_hint_bs, vec3(0, 1, 0));
        lm.leg_frame_bs = legFrame(l);
        lm.reach_m = legReach(l);
        lm.foot_radius_m = l.foot_radius_m;
        lm.clearance_radius_m = l.segments.back().radius_m;
        lm.bone_begin = bones;
        lm.bone_count = uint32_t(l.segments.size());
        lm.joint_begin = joints;
        bones += lm.bone_count;
        joints += lm.bone_count + 1;
        m->legs.push_back(lm);
    }
    m->bone_count = bones;
    m->joint_count = joints;
    m->lengths_m.resize(bones);
    m->radii_m.resize(bones);
    m->constraints.resize(bones);
    m->rest_joints_bs.resize(joints);
    m->rest_frames_bs.resize(bones);
    double turn = 0.0, radius = 0.0;
    for (size_t i = 0; i < desc.legs.size(); ++i) {
        const LegDesc& l = desc.legs[i];
        const LegModel& lm = m->legs[i];
        for (uint32_t k = 0; k < lm.bone_count; ++k) {
            m->lengths_m[lm.bone_begin + k] = l.segments[k].length_m;
            m->radii_m[lm.bone_begin + k] = l.segments[k].radius_m;
        }
        std::span<vec3> rj(m->rest_joints_bs.data() + lm.joint_begin, lm.bone_count + 1);
        std::span<quat> rf(m->rest_frames_bs.data() + lm.bone_begin, lm.bone_count);
        legRestPose(l, rj, rf);
        legConstraints(
            l, rf,
            std::span<ik::JointConstraint>(m->constraints.data() + lm.bone_begin, lm.bone_count));
        // Rest feet are in their own segment's body space: the radius is one segment's
        // footprint, whatever the body's length (subtracting the segment's offset along
        // the body made a 17-segment centipede's 0.49 m).
        const vec3 f = l.rest_foot_bs;
        const double across = std::sqrt(double(f.x) * f.x + double(f.z) * f.z);
        turn += across;
        radius = std::max(radius, across);
    }
    m->leg_span_m = legSpan(desc);
    m->turn_radius_m = std::max(0.01f, float(turn / double(desc.legs.size())));
    m->radius_m = std::max(0.01f, float(radius));
    float half = 0.0f;
    for (const BodyPartDesc& p : desc.body.parts)
        if (p.body_segment == 0) half = std::max(half, std::abs(p.center_bs.z) + p.radii_m.z);
    m->half_length_m = std::max(half, 0.25f * m->leg_span_m);
    if (m->segment_count > 1) {
        m->trail_spacing_m = 0.5f * desc.body.segment_spacing_m;
        m->trail_capacity = 2 * (m->segment_count - 1) + 4;
    }
    const MotionLimits& lim = desc.limits;
    m->controller.max_speed_mps = lim.max_speed_mps;
    m->controller.max_accel_mps2 = lim.max_accel_mps2;
    m->controller.max_turn_rate_radps = lim.max_turn_rate_radps;
    const vec3 pd = lim.preferred_direction_bs;
    m->controller.preferred_angle_rad = std::atan2(pd.x, pd.z);
    m->controller.arrive_radius_m =
        std::max(std::min(0.02f, 2.0f * m->leg_span_m), 0.25f * m->leg_span_m);
    // Avoidance: the corridor covers the rest feet and a margin; the creature walks onto
    // ledges a foot reaches from the standing hip (0.6 of a leg above it) and
    // looks ahead about a second and a quarter at top speed.
    // (Rest feet are in their own segment's body space: the corridor is as wide as the
    // widest segment's feet, whatever the body's length.)
    float mean_reach = 0.0f, corridor = 0.0f;
    for (const LegModel& l : m->legs) {
        mean_reach += l.reach_m;
        corridor = std::max(corridor, glm::length(vec2(l.rest_foot_bs.x, l.rest_foot_bs.z)));
    }
    mean_reach /= float(std::max<size_t>(1, m->legs.size()));
    m->avoidance.radius_m = 1.15f * std::max(corridor, 0.25f * m->leg_span_m);
    m->avoidance.climb_m = desc.body.standing_height_m + 0.6f * mean_reach;
    m->avoidance.lookahead_m =
        std::max(3.0f * m->avoidance.radius_m, m->avoidance.radius_m + 1.25f * lim.max_speed_mps);
    m->avoidance.max_slope_rad = lim.max_slope_rad;
    m->avoidance.max_turn_rate_radps = lim.max_turn_rate_radps;
    m->pelvis.standing_height_m = desc.body.standing_height_m;
    m->pelvis.bob_m = 0.04f * desc.body.standing_height_m;
    m->pelvis.max_tilt_rad = std::min(0.7f, lim.max_slope_rad + 0.1f);
    return std::shared_ptr<const CreatureModel>(std::move(m));
}

void LegArrays::allocate(const CreatureModel& m) {
    const size_t n = m.legs.size(), nj = m.joint_count, nb = m.bone_count;
    const size_t ns = m.segment_count, nt = m.trail_capacity;
    size_t offset = 0;
    std::byte* base = nullptr;
    auto carve = [&](auto*& ptr, size_t count) {
        using T = std::remove_pointer_t<std::remove_reference_t<decltype(ptr)>>;
        offset = (offset + alignof(T) - 1) / alignof(T) * alignof(T);
        ptr = base ? reinterpret_cast<T*>(base + offset) : nullptr;
        offset += sizeof(T) * count;
    };
    auto layout = [&] {
        offset = 0;
        carve(joints_ws, nj);
        carve(frames_ws, nb);
        carve(body, ns);
        carve(curve, n);
        carve(planted_ws, n);
        carve(planted_ls, n);
        carve(target_ls, n);
        carve(ik_target_ws, n);
        carve(prev_hip_ws, n);
        carve(prev_target_ws, n);
        carve(clear_hip_ws, n);
        carve(pin_hip_ws, n);
        carve(trail_ws, nt);
        carve(trail_up_ws, nt);
        carve(offset_from, n);
        carve(offset_to, n);
        carve(stance_cycles, n);
        carve(swing_progress, n);
        carve(swing_cycles, n);
        carve(retry_cycles, n);
        carve(hip_floor_m, n);
        carve(planted_geom, n);
        carve(target_geom, n);
        carve(flags, n);
        carve(stall_level, n);
    };
    layout();
    bytes = offset;
    storage = std::make_unique<std::byte[]>(bytes + 16);
    base = storage.get();
    layout();
    for (size_t i = 0; i < ns; ++i) new (&body[i]) BodyTransform();
    for (size_t i = 0; i < n; ++i) new (&curve[i]) SwingCurve();
    for (size_t i = 0; i < nb; ++i) frames_ws[i] = quat(1, 0, 0, 0);
}

ik::ChainView Creature::chain(size_t leg) const {
    const LegModel& l = model->legs[leg];
    ik::ChainView v;
    v.joints_ws = std::span<vec3>(legs.joints_ws + l.joint_begin, l.bone_count + 1);
    v.lengths_m = std::span<const float>(model->lengths_m.data() + l.bone_begin, l.bone_count);
    v.constraints = std::span<const ik::JointConstraint>(model->constraints.data() + l.bone_begin,
                                                         l.bone_count);
    v.frames_ws = std::span<quat>(legs.frames_ws + l.bone_begin, l.bone_count);
    const BodyTransform& t = legs.body[l.body_segment];
    v.root_frame_ws = glm::normalize(t.orientation_ws * l.leg_frame_bs);
    v.pole_ws = bodyPoint(t, l.hip_bs + l.bend_hint_bs * l.reach_m);
    v.use_pole = true;
    return v;
}

namespace {

// The pose on the front segment's path `behind_m` behind the head (negative: ahead of
// it, extrapolated along the current velocity).
BodyTransform trailPose(const Creature& c, float behind_m) {
    const CreatureModel& m = *c.model;
    const LegArrays& L = c.legs;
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

// Body segments k >= 1 from the trail of the front segment.
void updateSegments(Creature& c) {
    const CreatureModel& m = *c.model;
    if (m.segment_count <= 1) return;
    LegArrays& L = c.legs;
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

// Body (front segment) transform from the controller and pelvis.
void updateBody(Creature& c, const quat& orientation) {
    c.legs.body[0].position_ws = c.ctrl.root_ws + c.ctrl.up_ws * c.pelvis.height_m;
    c.legs.body[0].orientation_ws = orientation;
    updateSegments(c);
}

void resetLegsToRest(Creature& c, const world::GroundQuery& g) {
    const CreatureModel& m = *c.model;
    LegArrays& L = c.legs;
    const float spacing = c.gait_to.feet_spacing;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        const LegModel& l = m.legs[i];
        const BodyTransform& t = L.body[l.body_segment];
        vec3 foot = restFoot(l, t, spacing);
        const world::RayHit h = g.groundBelow(foot, c.ctrl.up_ws, l.reach_m, l.reach_m);
        if (h.hit && isFinite(h.point_ws)) foot = h.point_ws;
        L.flags[i] = 0;
        L.stall_level[i] = 0;
        L.stance_cycles[i] = 1.0f;
        L.swing_progress[i] = 0.0f;
        L.swing_cycles[i] = 0.3f;
        L.retry_cycles[i] = 0.0f;
        L.hip_floor_m[i] = -1e30f;
        L.clear_hip_ws[i] = L.pin_hip_ws[i] = vec3(1e30f);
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
        L.prev_hip_ws[i] = vec3(1e30f);
        L.prev_target_ws[i] = vec3(1e30f);
    }
}

}  // namespace

void initCreature(Creature& c, const GaitDesc& gait, const SpawnDesc& at,
                  const world::GroundQuery& g) {
    const CreatureModel& m = *c.model;
    c.legs.allocate(m);
    ControllerState& s = c.ctrl;
    s.up_ws = safeNormalize(at.up_ws, vec3(0, 1, 0));
    s.ref_forward_ws = referenceForward(s.up_ws);
    s.root_ws = isFinite(at.position_ws) ? at.position_ws : vec3(0.0f);
    s.heading_rad = std::isfinite(at.heading_rad) ? wrapAngle(at.heading_rad) : 0.0f;
    s.desired_heading_rad = s.heading_rad;
    s.mode = DriveMode::kStand;
    c.gait_from = c.gait_to = gaitParams(gait, m.leg_span_m);
    c.gait_blend = 1.0f;
    std::vector<float> offsets(m.legs.size());
    gaitPhaseOffsets(gait.pattern, m.desc.legs, gait.phase_offsets, offsets);
    for (size_t i = 0; i < m.legs.size(); ++i)
        c.legs.offset_from[i] = c.legs.offset_to[i] = offsets[i];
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
    c.legs.body[0].position_ws = s.root_ws + s.up_ws * c.pelvis.height_m;
    c.legs.body[0].orientation_ws = q;
    if (m.segment_count > 1) {
        // A straight trail behind the head, on the ground.
        const vec3 back = -(q * vec3(0, 0, 1));
        c.trail_count = 0;
        c.trail_head = m.trail_capacity - 1;
        for (uint32_t k = m.trail_capacity; k-- > 0;) {
            vec3 p = c.legs.body[0].position_ws + back * (float(k) * m.trail_spacing_m);
            const world::RayHit th = g.groundBelow(p, s.up_ws, probe, probe);
            if (th.hit) p = th.point_ws + s.up_ws * m.desc.body.standing_height_m;
            c.trail_head = (c.trail_head + 1) % m.trail_capacity;
            c.legs.trail_ws[c.trail_head] = p;
            c.legs.trail_up_ws[c.trail_head] = s.up_ws;
            ++c.trail_count;
        }
    }
    updateBody(c, q);
    resetLegsToRest(c, g);
    // Fit the legs onto their planted feet, as a frame would (limits first, the
    // unconstrained fallback when they stall): 50 constrained iterations that stall cost
    // more than the rest of a 100,000-creature spawn.
    ik::FabrikSettings fs;
    fs.max_iterations = 10;
    fs.tolerance_m = kIkTolerance;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        const ik::ChainView ch = c.chain(i);
        bool fell_back = false;
        (void)solveLeg(LegSolve::kConstrained, fs, ch, c.legs.planted_ws[i], &fell_back);
        if (fell_back) c.legs.flags[i] |= kLegLimitsStalled;
    }
}

void setCreatureLod(Creature& c, LodLevel level, const world::GroundQuery& g) {
    if (level == c.lod) return;
    const bool wake = c.lod == LodLevel::kOffscreen;
    c.lod = level;
    if (level >= LodLevel::kCoarse)  // no ground-aware solve there: no pins
        for (size_t i = 0; i < c.model->legs.size(); ++i)
            c.legs.clear_hip_ws[i] = c.legs.pin_hip_ws[i] = vec3(1e30f);
    if (wake) {
        updateBody(c, c.legs.body[0].orientation_ws);
        resetLegsToRest(c, g);
    }
}

void changeGait(Creature& c, const GaitDesc& gait) {
    const CreatureModel& m = *c.model;
    const float t = smoothstep01(c.gait_blend);
    const GaitParams current = blendGaitParams(c.gait_from, c.gait_to, t);
    std::vector<float> offsets(m.legs.size());
    gaitPhaseOffsets(gait.pattern, m.desc.legs, gait.phase_offsets, offsets);
    for (size_t i = 0; i < m.legs.size(); ++i) {
        c.legs.offset_from[i] = blendPhase(c.legs.offset_from[i], c.legs.offset_to[i], t);
        c.legs.offset_to[i] = offsets[i];
    }
    c.gait_from = current;
    c.gait_to = gaitParams(gait, m.leg_span_m);
    c.gait_blend = 0.0f;
}

namespace {

// The body never walks off the world: a move that leaves no ground under the body's
// centre (within the creature's climb height of the ground level under it), and none
// either side of a gap there (one body radius ahead and behind), from a place that had
// it, is undone and the velocity stopped. That is the terrain's edge, a crevasse wider
// than the body, a cliff: crowd separation or a goal beyond it pushed creatures over the
// edge in the 2,000-creature soak. Gaps narrower than the body stay crossable; stairs
// and ramps within the climb height pass. One ray a frame while moving on solid ground,
// at every level of detail (off-screen creatures move too).
void keepOnGround(const world::GroundQuery& ground, const CreatureModel& m, const vec3& before,
                  float ground_offset_m, ControllerState& s, uint64_t* rays) {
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
    const auto supported = [&](const vec3& at) {
        return hit(at) || (hit(at + dir * r) && hit(at - dir * r));
    };
    if (!supported(s.root_ws) && supported(before)) {
        s.root_ws = before;
        s.velocity_ws = vec3(0.0f);
    }
    if (rays) *rays += cast;
}

}  // namespace

void stageController(Creature& c, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    ControllerLimits lim = m.controller;
    const GaitParams g = blendGaitParams(c.gait_from, c.gait_to, smoothstep01(c.gait_blend));
    // The legs cannot carry the body faster than one stride per cycle at top tempo.
    lim.max_speed_mps = std::min(lim.max_speed_mps, 0.95f * g.stride_m * g.tempo_max_hz);
    const vec3 before = c.ctrl.root_ws;
    AvoidanceSettings av = m.avoidance;
    // Feelers at the step height (never above the body), fewer at lower detail, none
    // off screen.
    av.probe_height_m = std::clamp(g.step_height_m, 0.25f * av.climb_m, 0.6f * av.climb_m);
    av.feelers = c.lod == LodLevel::kFull      ? 3
                 : c.lod == LodLevel::kReduced ? 2
                 : c.lod == LodLevel::kCoarse  ? int((c.frame + c.id) & 1u)
                                               : 0;
    const vec3 ground_ws =
        c.ctrl.root_ws + c.ctrl.up_ws * (c.pelvis.height_m - m.desc.body.standing_height_m);
    const uint32_t rays =
        updateAvoidance(*ctx.ground, av, c.path_ws, ground_ws, ctx.dt_s, c.ctrl, c.avoid);
    if (ctx.rays) *ctx.rays += rays;
    updateController(lim, c.path_ws, c.steering_ws, ctx.dt_s, c.ctrl);
    keepOnGround(*ctx.ground, m, before, c.pelvis.height_m - m.desc.body.standing_height_m, c.ctrl,
                 ctx.rays);
    if (ctx.metrics)
        ctx.metrics->distance_um +=
            uint64_t(std::llround(double(glm::length(c.ctrl.root_ws - before)) * 1e6));
}

void stageGait(Creature& c, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    LegArrays& L = c.legs;
    const size_t n = m.legs.size();
    const float dt = ctx.dt_s;
    if (c.gait_blend < 1.0f)
        c.gait_blend =
            std::min(1.0f, c.gait_blend + dt * std::max(c.tempo_hz, c.gait_to.tempo_min_hz));
    const float blend = smoothstep01(c.gait_blend);
    const GaitParams g = blendGaitParams(c.gait_from, c.gait_to, blend);
    const float speed = glm::length(c.ctrl.velocity_ws);
    const float eff_speed = std::max(speed, std::abs(c.ctrl.yaw_rate_radps) * m.turn_radius_m);
    const float top = std::min(m.controller.max_speed_mps, g.stride_m * g.tempo_max_hz);
    // The gait's stand speed is in m/s: scaled down for creatures too small (too slow)
    // to ever exceed it (a 2 mm mite tops out at 5 mm/s), or they never walk.
    const float stand_speed = std::min(g.stand_speed_mps, 0.1f * m.controller.max_speed_mps);
    c.walking =
        eff_speed >= std::max(std::min(1e-4f, 0.01f * m.controller.max_speed_mps), stand_speed) ||
        (glm::length(c.ctrl.desired_velocity_ws) > stand_speed &&
         c.ctrl.mode == DriveMode::kVelocity);
    c.tempo_hz = c.walking ? gaitTempo(g, eff_speed) : settleTempo(g);
    c.duty = gaitDutyFactor(g, eff_speed, top);
    if (c.walking) c.phase = wrap01(c.phase + c.tempo_hz * dt);
    const float cycles = c.tempo_hz * dt;
    if (c.lod == LodLevel::kOffscreen) return;

    // Support polygon bookkeeping.
    const vec3 up = c.ctrl.up_ws;
    const PlaneBasis basis(up);
    vec2 com(0.0f);
    for (uint32_t k = 0; k < m.segment_count; ++k) com += basis(L.body[k].position_ws);
    com /= float(m.segment_count);
    int stance = 0, swinging = 0;
    for (size_t i = 0; i < n; ++i) (L.flags[i] & kLegSwing) ? ++swinging : ++stance;

    vec2 feet_buf[64];
    auto supportedWithout = [&](size_t skip, bool* supported_now) {
        // Uses up to 64 planted feet (the hull test's own limit).
        size_t k = 0;
        vec2 all[64];
        size_t ka = 0;
        for (size_t j = 0; j < n; ++j) {
            if (L.flags[j] & (kLegSwing | kLegLiftRequest)) continue;
            const vec2 p = basis(L.planted_ws[j]);
            if (ka < 64) all[ka++] = p;
            if (j != skip && k < 64) feet_buf[k++] = p;
        }
        *supported_now = staticallySupported(std::span<const vec2>(all, ka), com, 0.0f);
        return staticallySupported(std::span<const vec2>(feet_buf, k), com, 0.0f);
    };

    // Legs near the end of their reach slow the body down before they overextend.
    float max_ext = 0.0f;
    for (size_t i = 0; i < n; ++i) {
        if (L.flags[i] & kLegSwing) continue;
        const LegModel& l = m.legs[i];
        const vec3 hip = bodyPoint(L.body[l.body_segment], l.hip_bs);
        max_ext = std::max(max_ext, glm::length(L.planted_ws[i] - hip) / l.reach_m);
    }
    if (max_ext > 0.85f)
        c.ctrl.speed_scale =
            std::min(c.ctrl.speed_scale, std::clamp((0.97f - max_ext) / 0.12f, 0.1f, 1.0f));
    // So do swing targets the body would leave behind nearly out of reach at touch-down,
    // at its present velocity: it was planned for the body's velocity at lift-off, and a
    // body that sped up again after a stop left a crab's foot at 0.98 of its reach, its
    // knee inside the boulder it stepped on. (Only targets behind the hip's path: slowing
    // down takes a target ahead farther away; the planner re-plans those.)
    float max_td = 0.0f;
    for (size_t i = 0; i < n; ++i) {
        if (!(L.flags[i] & kLegSwing) || L.curve[i].target_ws.x > 1e29f) continue;
        const LegModel& l = m.legs[i];
        const float left_s =
            (1.0f - L.swing_progress[i]) * L.swing_cycles[i] / std::max(c.tempo_hz, g.tempo_min_hz);
        const vec3 hip = bodyPoint(L.body[l.body_segment], l.hip_bs) + c.ctrl.velocity_ws * left_s;
        if (glm::dot(hip - L.curve[i].target_ws, c.ctrl.velocity_ws) <= 0.0f) continue;
        max_td = std::max(max_td, glm::length(L.curve[i].target_ws - hip) / l.reach_m);
    }
    if (max_td > 0.93f && std::isfinite(max_td))
        c.ctrl.speed_scale =
            std::min(c.ctrl.speed_scale, std::clamp((0.99f - max_td) / 0.06f, 0.1f, 1.0f));

    const int max_settle = std::max(1, int(n) / 3);
    for (size_t i = 0; i < n; ++i) {
        uint8_t& f = L.flags[i];
        f &= uint8_t(~(kLegLiftRequest | kLegHeld));
        if (f & kLegSwing) {
            const float rate = std::max(c.tempo_hz, g.tempo_min_hz) * dt;
            L.swing_progress[i] += rate / std::max(1e-3f, L.swing_cycles[i]);
            if (L.swing_progress[i] >= 1.0f) {
                // Touch-down: exactly on the chosen point.
                L.swing_progress[i] = 0.0f;
                L.planted_ws[i] = L.curve[i].target_ws;
                L.planted_geom[i] = L.target_geom[i];
                f &= uint8_t(~kLegSwing);
                if (f & kLegTargetMoving) {
                    f |= kLegPlantedMoving;
                    L.planted_ls[i] = L.target_ls[i];
                } else {
                    f &= uint8_t(~kLegPlantedMoving);
                }
                f &= uint8_t(~kLegTargetMoving);
                L.stance_cycles[i] = 0.0f;
                ++c.steps;
                if (ctx.metrics) ++ctx.metrics->steps;
                --swinging;
                ++stance;
            }
            continue;
        }
        L.stance_cycles[i] += std::max(cycles, g.tempo_min_hz * dt);
        const LegModel& l = m.legs[i];
        const vec3 hip = bodyPoint(L.body[l.body_segment], l.hip_bs);
        const float extension = glm::length(L.planted_ws[i] - hip) / l.reach_m;
        if (L.retry_cycles[i] > 0.0f) {
            L.retry_cycles[i] -= std::max(cycles, g.tempo_min_hz * dt);
            continue;
        }
        if (extension > 1.0f) {
            // Out of reach (carried off by a moving platform, or pulled away by the body
            // riding one): the foot supports nothing and only drags. It lifts now, with no
            // support check (after the short wait of a failed plan, if one just failed).
            f |= kLegLiftRequest;
            L.swing_cycles[i] = std::max(0.05f, 0.8f * (1.0f - c.duty));
            --stance;
            ++swinging;
            continue;
        }
        bool want = false;
        float swing_cycles = 1.0f - c.duty;
        // Blocked, or pinned (a knee on the ground with no room left: the body waits for it).
        const bool stuck = (f & kLegBlocked) || L.pin_hip_ws[i].x < 1e29f;
        if (c.walking) {
            const float offset = blendPhase(L.offset_from[i], L.offset_to[i], blend);
            const float phi = wrap01(c.phase + offset);
            const bool due = phi >= c.duty && L.stance_cycles[i] >= 0.6f * c.duty;
            // (A blocked leg steps without waiting out the stance minimum: one that
            // touched down blocked steps again at once.)
            const bool urgent = (extension > 0.9f || stuck) &&
                                (L.stance_cycles[i] >= 0.25f * c.duty || (f & kLegBlocked));
            want = due || urgent;
            if (due)
                swing_cycles = std::clamp(1.0f - phi, 0.6f * (1.0f - c.duty), 1.0f - c.duty);
            else
                swing_cycles = 0.8f * (1.0f - c.duty);
        } else {
            const vec3 rest = restFoot(l, L.body[l.body_segment], g.feet_spacing);
            const float err = glm::length(projectOnPlane(L.planted_ws[i] - rest, up));
            // A leg planted out of reach (the body stopped short of where the step was
            // planned for) re-steps at once.
            want = (err > 0.12f * m.leg_span_m || extension > 0.9f || stuck) &&
                   (L.stance_cycles[i] >= 0.3f || extension > 0.97f) && swinging < max_settle;
            swing_cycles = 1.0f - g.duty_slow;
        }
        if (!want) continue;
        // Static support: a tripod at least with 6 legs or more; otherwise the COM must
        // stay inside the remaining support polygon unless it is not inside it now either.
        // A blocked leg (its knee held against the ground it cannot clear), or one held
        // down for kMaxHeldCycles already, skips the polygon test: a knee driven into a
        // boulder, or a creature stalled for good, is worse than a moment of dynamic
        // balance, and the tripod rule still holds. (An ant up a ramp kept its last rear
        // foot at the bottom for 3 cycles: lifting it would have left the centre of mass
        // outside the other five, and that foot held the body back.)
        bool allowed = true;
        if (n >= 6 && stance - 1 < 3) allowed = false;
        if (allowed && n >= 3 && !(f & kLegBlocked) && L.stance_cycles[i] < kMaxHeldCycles) {
            bool now = false;
            const bool after = supportedWithout(i, &now);
            if (now && !after) allowed = false;
        }
        if (!allowed) {
            f |= kLegHeld;
            // A held leg whose knee is already against the ground (blocked or pinned)
            // stops the body while another leg is in the air to take over; otherwise it
            // creeps.
            c.ctrl.speed_scale = stuck && swinging > 0 ? 0.0f
                                 : extension > 0.93f
                                     ? 0.1f
                                     : std::max(0.3f, c.ctrl.speed_scale - 3.0f * dt);
            continue;
        }
        f |= kLegLiftRequest;
        L.swing_cycles[i] = std::max(0.05f, swing_cycles);
        --stance;
        ++swinging;
    }
}

void stagePlanner(Creature& c, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    LegArrays& L = c.legs;
    const size_t n = m.legs.size();
    const world::GroundQuery& g = *ctx.ground;
    const vec3 up = c.ctrl.up_ws;
    uint64_t rays = 0;
    if (c.lod == LodLevel::kOffscreen) return;

    // Carry planted feet and moving targets with their geometry; when most planted feet
    // ride a moving platform, the body rides along.
    const std::span<const world::MovingHazard> hazards = g.movingHazards();
    const float tempo_now = std::max(c.tempo_hz, c.gait_to.tempo_min_hz);
    vec3 carried(0.0f);
    int on_moving = 0, planted = 0;
    // About to be run over (a roller, a sweeping bar, a platform's edge coming in from the
    // side): within the first part of a swing from now, when the foot could not get up in
    // time otherwise.
    // The foot and its last segment are tested (a slanted shin crosses the path of a
    // roller that passes beside the foot): the foot, and a quarter, half and three
    // quarters of the way up the segment.
    auto threatened = [&](size_t i) {
        if (hazards.empty()) return false;
        const LegModel& l = m.legs[i];
        const float swing_s = std::max(0.05f, 0.8f * (1.0f - c.duty)) / tempo_now;
        const float horizon = kHazardLead * swing_s + 2.0f * ctx.dt_s;
        const vec3 ankle = L.joints_ws[l.joint_begin + l.bone_count - 1];
        const vec3 foot = L.planted_ws[i];
        uint32_t r = 0;
        bool hit =
            hazardRunsOver(g, hazards, foot, up, l.foot_radius_m, horizon, L.planted_geom[i], &r);
        for (float t = 0.25f; t < 1.0f && !hit; t += 0.25f)
            hit = hazardRunsOver(g, hazards, foot + (ankle - foot) * t, up, l.clearance_radius_m,
                                 horizon, L.planted_geom[i], &r);
        rays += r;
        return hit;
    };
    for (size_t i = 0; i < n; ++i) {
        if (!(L.flags[i] & (kLegSwing | kLegLiftRequest)) && threatened(i)) {
            // The foot lifts now, whatever the support or a failed plan's wait.
            L.flags[i] |= kLegLiftRequest;
            L.swing_cycles[i] = std::max(0.05f, 0.8f * (1.0f - c.duty));
            L.retry_cycles[i] = 0.0f;
        }
        if (!(L.flags[i] & kLegSwing)) ++planted;
        if ((L.flags[i] & kLegPlantedMoving) && !(L.flags[i] & kLegSwing)) {
            const vec3 now =
                transformPoint(g.geometryTransform(L.planted_geom[i]), L.planted_ls[i]);
            carried += now - L.planted_ws[i];
            ++on_moving;
            L.planted_ws[i] = now;
            // Carried out of reach: the foot lifts this frame (the gait stage would lift
            // it next frame, after a frame of dragging), whatever a failed plan's wait.
            const LegModel& l = m.legs[i];
            if (!(L.flags[i] & kLegLiftRequest) &&
                glm::length(now - bodyPoint(L.body[l.body_segment], l.hip_bs)) > l.reach_m) {
                L.flags[i] |= kLegLiftRequest;
                L.swing_cycles[i] = std::max(0.05f, 0.8f * (1.0f - c.duty));
                L.retry_cycles[i] = 0.0f;
            }
        }
        if ((L.flags[i] & kLegTargetMoving) && (L.flags[i] & kLegSwing))
            L.curve[i].target_ws =
                transformPoint(g.geometryTransform(L.target_geom[i]), L.target_ls[i]);
    }
    c.riding = false;
    if (on_moving > 0 && 2 * on_moving >= planted) {
        const vec3 d = projectOnPlane(carried / float(on_moving), up);
        if (isFinite(d)) {
            c.ctrl.root_ws += d;
            for (uint32_t k = 0; k < m.segment_count; ++k) L.body[k].position_ws += d;
            for (uint32_t k = 0; k < c.trail_count; ++k) L.trail_ws[k] += d;
            c.riding = glm::dot(d, d) > 0.0f;
        }
        // Feet off the platform that the ride took out of reach lift now.
        for (size_t i = 0; i < n && c.riding; ++i) {
            const LegModel& l = m.legs[i];
            if ((L.flags[i] & (kLegSwing | kLegLiftRequest | kLegPlantedMoving)) ||
                glm::length(L.planted_ws[i] - bodyPoint(L.body[l.body_segment], l.hip_bs)) <=
                    l.reach_m)
                continue;
            L.flags[i] |= kLegLiftRequest;
            L.swing_cycles[i] = std::max(0.05f, 0.8f * (1.0f - c.duty));
            L.retry_cycles[i] = 0.0f;
        }
    }

    const GaitParams gp = blendGaitParams(c.gait_from, c.gait_to, smoothstep01(c.gait_blend));
    PlannerEffort effort = c.lod == LodLevel::kFull      ? plannerEffortFull()
                           : c.lod == LodLevel::kReduced ? plannerEffortReduced()
                                                         : plannerEffortCoarse();
    if (!ctx.settings->trajectory_tests) effort.trajectory_tests = false;

    thread_local std::vector<OtherFoot> others;
    // Each leg's random choices come from its own stream for this frame, so that they
    // do not depend on the order in which legs and stages draw them.
    Rng leg_rng(0);
    size_t rng_leg = ~size_t(0);
    auto plan = [&](size_t i, const vec3& start, float swing_cycles, bool relaxed) -> FootstepPlan {
        const LegModel& l = m.legs[i];
        const float tempo = std::max(c.tempo_hz, gp.tempo_min_hz);
        const float t_sw = swing_cycles / tempo;
        const float t_st = c.walking ? c.duty / tempo : 0.0f;
        const BodyTransform& now = L.body[l.body_segment];
        auto predict = [&](float ahead) {
            const PredictedPose p = predictPose(c.ctrl, ahead);
            BodyTransform t;
            t.position_ws = now.position_ws + (p.root_ws - c.ctrl.root_ws);
            t.orientation_ws = glm::normalize(
                glm::angleAxis(p.heading_rad - c.ctrl.heading_rad, up) * now.orientation_ws);
            // Segments behind the head follow its path: after the head has moved d, segment
            // k is where the path was k * spacing - d behind the head.
            if (l.body_segment > 0) {
                const float d = glm::length(p.root_ws - c.ctrl.root_ws);
                t = trailPose(c, float(l.body_segment) * m.desc.body.segment_spacing_m - d);
            }
            return t;
        };
        const BodyTransform td = predict(t_sw);
        const BodyTransform mid = predict(t_sw + 0.5f * t_st);
        const BodyTransform end = predict(t_sw + t_st);
        others.resize(n);
        size_t k = 0;
        for (size_t j = 0; j < n; ++j) {
            if (j == i) continue;
            others[k].position_ws =
                (L.flags[j] & kLegSwing) ? L.curve[j].target_ws : L.planted_ws[j];
            others[k].radius_m = m.legs[j].foot_radius_m;
            ++k;
        }
        FootstepRequest r;
        r.up_ws = up;
        r.start_ws = start;
        r.nominal_ws = restFoot(l, mid, gp.feet_spacing);
        r.hip_touchdown_ws = bodyPoint(td, l.hip_bs);
        r.hip_liftoff_ws = bodyPoint(now, l.hip_bs);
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
        {
            const uint32_t foot = l.joint_begin + l.bone_count;
            r.shin_rest_dir_ws = safeNormalize(
                td.orientation_ws * (m.rest_joints_bs[foot - 1] - m.rest_joints_bs[foot]),
                vec3(0.0f));
        }
        r.other_feet = std::span<const OtherFoot>(others.data(), k);
        r.hazards = hazards;
        r.hazard_horizon_s = t_sw + t_st;
        r.effort = effort;
        if (relaxed) {
            r.effort = plannerEffortFull();
            r.effort.trajectory_tests = effort.trajectory_tests;
            r.other_feet = {};
            r.max_reach_fraction = 0.96f;
        }
        if (rng_leg != i) {
            leg_rng = Rng(c.seed + uint64_t(c.frame) * 0xA24BAED4963EE407ull +
                          uint64_t(i) * 0x9FB21C651E98DF25ull);
            rng_leg = i;
        }
        r.sector_phase = leg_rng.uniform();
        FootstepPlan p = planFootstep(g, r, ctx.draw);
        if (p.outcome == PlanOutcome::kFailed && c.lod == LodLevel::kCoarse) {
            // Coarse creatures fall back to the reduced search before giving up.
            r.effort = plannerEffortReduced();
            r.effort.trajectory_tests = false;
            const uint32_t first = p.rays;
            p = planFootstep(g, r, ctx.draw);
            p.rays += first;
        }
        rays += p.rays;
        return p;
    };
    auto accept = [&](size_t i, const FootstepPlan& p, float swing_cycles) {
        L.curve[i] = p.curve;
        L.target_geom[i] = p.geometry_id;
        L.flags[i] |= kLegSwing;
        L.flags[i] &= uint8_t(~kLegTargetMoving);
        if (p.geometry_id != world::kNoGeometry && g.geometryMoves(p.geometry_id)) {
            L.flags[i] |= kLegTargetMoving;
            L.target_ls[i] =
                transformPoint(glm::inverse(g.geometryTransform(p.geometry_id)), p.footprint_ws);
        }
        L.swing_progress[i] = 0.0f;
        L.swing_cycles[i] = swing_cycles;
    };

    // A plan that failed for a leg about to overextend (extension of its planted foot or
    // swing target over its reach): a relaxed plan (full search, no foot circles, a little
    // more reach) is better than a dragged foot; out of reach with nowhere valid to step,
    // the foot swings to the ground below its rest foot. Either counts as a failure.
    // `only_clear`: a leg that could stay (blocked or pinned, not out of reach nor about to
    // be run over) takes the rescue step only over an arc that clears; otherwise it waits
    // (an arc through a boulder put a harvestman's foot 0.23 m inside it).
    auto rescue = [&](size_t i, const vec3& start, float swing_cycles, float extension,
                      FootstepPlan& p, bool only_clear = false) {
        const LegModel& l = m.legs[i];
        if (p.outcome == PlanOutcome::kFailed && extension > 0.93f) {
            p = plan(i, start, swing_cycles, true);
            if (p.outcome != PlanOutcome::kFailed) {
                ++c.failures;
                if (ctx.metrics) ++ctx.metrics->failures;
            }
        }
        if (p.outcome == PlanOutcome::kFailed && extension > 1.0f) {
            const BodyTransform& t = L.body[l.body_segment];
            const vec3 rest = restFoot(l, t, gp.feet_spacing);
            const world::RayHit h = g.groundBelow(rest, up, l.reach_m, l.reach_m);
            ++rays;
            p.outcome = PlanOutcome::kWidened;
            if (h.hit && isFinite(h.point_ws) && h.tag != world::SurfaceTag::kForbidden) {
                // Over whatever lies between (a stair's riser just in front of the foot):
                // the lowest arc of one, two or three step heights that clears, else the
                // highest.
                bool clear = false;
                for (float k : {1.0f, 2.0f, 3.0f}) {
                    p.curve =
                        makeSwingCurve(start, h.point_ws, up, k * gp.step_height_m, vec3(0.0f));
                    uint32_t r = 0;
                    clear = swingStillValid(g, p.curve, 0.0f, h.geometry_id, l.clearance_radius_m,
                                            kPi, true, &r);
                    rays += r;
                    if (clear) break;
                }
                p.footprint_ws = h.point_ws;
                p.normal_ws = h.normal_ws;
                p.geometry_id = h.geometry_id;
                if (!clear && only_clear) {
                    // Up off the ground instead, two step heights over its rest foot, if
                    // nothing is there (beetles' front knees stayed in a stair's riser,
                    // every arc onto the step blocked by the riser they were against).
                    const vec3 held = rest + up * (2.0f * gp.step_height_m);
                    world::Ray above_held;
                    above_held.origin_ws = held + up * l.reach_m;
                    above_held.direction_ws = -up;
                    above_held.t_max_m = l.reach_m;
                    ++rays;
                    clear = !g.raycast(above_held).hit;
                    if (clear) {
                        p.curve = makeSwingCurve(start, held, up, gp.step_height_m, vec3(0.0f));
                        p.footprint_ws = held;
                        p.normal_ws = up;
                        p.geometry_id = world::kNoGeometry;
                    }
                    if (!clear) {
                        p.outcome = PlanOutcome::kFailed;
                        return;
                    }
                }
            } else if (only_clear) {
                p.outcome = PlanOutcome::kFailed;
                return;
            } else {
                // No walkable ground there either (a forbidden crate under the rest foot):
                // the leg is held up over its rest foot, off the ground, rather than left
                // stretched toward a foothold it lost (a centipede beside the playground's
                // red crate kept a foot 8 reaches away for a minute, retrying).
                const vec3 held = rest + up * gp.step_height_m;
                p.curve = makeSwingCurve(start, held, up, gp.step_height_m, vec3(0.0f));
                p.footprint_ws = held;
                p.normal_ws = up;
                p.geometry_id = world::kNoGeometry;
            }
            ++c.failures;
            if (ctx.metrics) ++ctx.metrics->failures;
        }
    };

    for (size_t i = 0; i < n; ++i) {
        uint8_t& f = L.flags[i];
        const LegModel& l = m.legs[i];
        const vec3 hip = bodyPoint(L.body[l.body_segment], l.hip_bs);
        if (f & kLegLiftRequest) {
            f &= uint8_t(~kLegLiftRequest);
            // A foot planted out of reach (carried off, or left behind by a ride) lifts
            // from where the leg really holds it, not from the point it could not reach.
            const float extension = glm::length(L.planted_ws[i] - hip) / l.reach_m;
            const vec3 start =
                extension > 1.0f ? L.joints_ws[l.joint_begin + l.bone_count] : L.planted_ws[i];
            FootstepPlan p = plan(i, start, L.swing_cycles[i], false);
            // A foot about to be run over takes any step it can, as one out of reach does.
            // So does a blocked or pinned one (a joint in the ground it stands on, or on it
            // with no room left, with the body held for it): an ant's front knee stayed
            // 22 mm inside a stair's riser for four cycles while every plan for it failed.
            const bool run_over = p.outcome == PlanOutcome::kFailed && threatened(i);
            const bool blocked = p.outcome == PlanOutcome::kFailed &&
                                 ((f & kLegBlocked) || L.pin_hip_ws[i].x < 1e29f);
            rescue(i, start, L.swing_cycles[i],
                   run_over || blocked ? std::max(extension, 1.01f) : extension, p,
                   blocked && !run_over && extension <= 1.0f);
            if (p.outcome == PlanOutcome::kFailed) {
                ++c.failures;
                if (ctx.metrics) ++ctx.metrics->failures;
                L.retry_cycles[i] = 0.15f;
                c.ctrl.speed_scale = 0.1f;
            } else {
                accept(i, p, L.swing_cycles[i]);
            }
        } else if (f & kLegSwing) {
            // A target carried off by its moving platform (one faster than the creature
            // walks), or left behind by a body riding one, is re-planned at any progress
            // and detail: the foot followed it for 0.4 m and touched down 7 reaches from
            // its hip. The bound leaves room for a front foot planned ahead of where the
            // hip is now.
            const float target_ext = glm::length(L.curve[i].target_ws - hip) / l.reach_m;
            const bool carried_away =
                ((f & kLegTargetMoving) || c.riding) && target_ext > kCarriedAwayReach;
            const float u = smoothstep01(L.swing_progress[i]);
            bool ok = !carried_away;
            if (ok && !hazards.empty()) {
                // A target a forbidden moving obstacle will run over before this foot has
                // stood on it for half a stance is re-planned too.
                const float left_s = (1.0f - L.swing_progress[i]) * L.swing_cycles[i] / tempo_now;
                uint32_t r = 0;
                ok =
                    !hazardRunsOver(g, hazards, L.curve[i].target_ws, up, l.foot_radius_m,
                                    left_s + 0.5f * c.duty / tempo_now, L.target_geom[i], &r, true);
                rays += r;
            }
            // (A leg held up off the ground has no target to re-check.)
            if (ok && c.lod <= LodLevel::kReduced && L.swing_progress[i] < 0.8f &&
                L.target_geom[i] != world::kNoGeometry) {
                const bool test_path = c.lod == LodLevel::kFull && ctx.settings->trajectory_tests &&
                                       ((c.frame + uint32_t(i)) & 7u) == 0;
                uint32_t r = 0;
                // A body that stopped short of where the step was planned for (it arrived,
                // or a leg held it) leaves the target out of reach: re-plan it. Walking, the
                // hip is taken where it will be at touch-down at the present velocity (a
                // crab's leading foot, planned for a moving body, touched down at 1.1 of
                // its reach from a stopped one, and the body was pulled 22 mm after it).
                const float left_s = (1.0f - L.swing_progress[i]) * L.swing_cycles[i] / tempo_now;
                const float td_ext =
                    glm::length(L.curve[i].target_ws - (hip + c.ctrl.velocity_ws * left_s)) /
                    l.reach_m;
                const bool reachable = c.walking ? td_ext <= 0.98f : target_ext <= 0.95f;
                ok = reachable &&
                     swingStillValid(g, L.curve[i], u, L.target_geom[i], l.clearance_radius_m,
                                     m.desc.limits.max_slope_rad, test_path, &r);
                rays += r;
            }
            if (!ok) {
                const float remaining = std::max(0.3f * L.swing_cycles[i],
                                                 (1.0f - L.swing_progress[i]) * L.swing_cycles[i]);
                // From where the foot is on the arc, or where the leg holds it when that
                // point is out of reach.
                vec3 from = L.curve[i].at(u);
                if (glm::length(from - hip) > l.reach_m)
                    from = L.joints_ws[l.joint_begin + l.bone_count];
                FootstepPlan p = plan(i, from, remaining, false);
                if (carried_away) rescue(i, from, remaining, target_ext, p);
                if (p.outcome != PlanOutcome::kFailed) {
                    accept(i, p, remaining);
                } else {
                    ++c.failures;
                    if (ctx.metrics) ++ctx.metrics->failures;
                }
            }
        }
        L.ik_target_ws[i] =
            (f & kLegSwing) ? L.curve[i].at(smoothstep01(L.swing_progress[i])) : L.planted_ws[i];
    }
    if (ctx.rays) *ctx.rays += rays;
}

void stagePelvis(Creature& c, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    LegArrays& L = c.legs;
    const world::GroundQuery& g = *ctx.ground;
    const vec3 up = c.ctrl.up_ws;
    const vec3 fwd = headingDirection(c.ctrl, c.ctrl.heading_rad);
    float heights[3];
    size_t nh = 0;
    vec3 normal(0.0f);
    const bool offscreen = c.lod == LodLevel::kOffscreen;
    const float probe = std::max(std::min(0.5f, 20.0f * m.desc.body.standing_height_m),
                                 3.0f * m.desc.body.standing_height_m);
    uint64_t rays = 0;
    if (!offscreen || (c.frame & 7u) == 0) {
        const float offs[3] = {0.0f, m.half_length_m, -m.half_length_m};
        const int count = offscreen || c.lod == LodLevel::kCoarse ? 1 : 3;
        const vec3 base = c.ctrl.root_ws + up * c.pelvis.height_m;
        // The rays under the body (parallel and close together), as one packet; a single
        // ray goes alone (a packet costs more than one incoherent or lone ray).
        world::Ray body_rays[3];
        world::RayHit body_hits[3];
        for (int k = 0; k < count; ++k) {
            body_rays[k].origin_ws = base + fwd * offs[k] + up * (probe * 0.5f);
            body_rays[k].direction_ws = -up;
            body_rays[k].t_max_m = probe * 0.5f + probe + c.pelvis.height_m;
        }
        if (count > 1)
            g.raycastBatch(std::span<const world::Ray>(body_rays, size_t(count)),
                           std::span<world::RayHit>(body_hits, size_t(count)));
        else
            body_hits[0] = g.raycast(body_rays[0]);
        rays += uint64_t(count);
        for (int k = 0; k < count; ++k) {
            const world::RayHit& h = body_hits[k];
            if (h.hit && h.tag == world::SurfaceTag::kWalkable) {
                heights[nh++] = glm::dot(h.point_ws - c.ctrl.root_ws, up);
                normal += h.normal_ws;
            }
        }
    }
    vec3 feet[64];
    size_t nf = 0;
    size_t swing = 0;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        if (L.flags[i] & kLegSwing) {
            ++swing;
            continue;
        }
        if (m.legs[i].body_segment < 2 && nf < 64 && !offscreen) feet[nf++] = L.planted_ws[i];
    }
    PelvisInput in;
    in.root_ws = c.ctrl.root_ws;
    in.up_ws = up;
    in.forward_ws = fwd;
    in.ground_heights_m = std::span<const float>(heights, nh);
    in.have_ground = nh > 0;
    in.ground_normal_ws = nh > 0 ? safeNormalize(normal, up) : up;
    in.stance_feet_ws = std::span<const vec3>(feet, nf);
    in.speed_mps = glm::length(c.ctrl.velocity_ws);
    in.yaw_rate_radps = c.ctrl.yaw_rate_radps;
    in.swing_fraction = float(swing) / float(std::max<size_t>(1, m.legs.size()));
    PelvisSettings ps = m.pelvis;
    if (offscreen && nh == 0) {
        // Keep the height when no ray was cast this frame.
        in.ground_heights_m = {};
        in.have_ground = false;
    }
    const quat q = updatePelvis(ps, in, ctx.dt_s, c.pelvis);
    if (!offscreen) {
        // No hip below the ground under its leg's first joint (a boulder under one side
        // of a low, wide body): the rays under the body's axis miss it, and with the hip
        // under that ground no leg solve can lift the joint out. The body rises at once
        // by the largest shortfall, from the floors of the last ground-aware solve.
        float raise = 0.0f;
        const float base = glm::dot(c.ctrl.root_ws, up) + c.pelvis.height_m;
        for (size_t i = 0; i < m.legs.size(); ++i) {
            const LegModel& l = m.legs[i];
            if (l.body_segment != 0 || !(L.hip_floor_m[i] > -1e29f)) continue;
            const float hip_h = base + glm::dot(q * l.hip_bs, up);
            const float lift = kHipFloorLift * m.lengths_m[l.bone_begin];
            raise = std::max(raise, L.hip_floor_m[i] - lift - hip_h);
        }
        // No higher than keeps every planted foot within reach (a stretched leg would
        // drag its foot): a hip still short of its floor makes its leg step early.
        for (size_t i = 0; i < m.legs.size() && raise > 0.0f; ++i) {
            const LegModel& l = m.legs[i];
            if ((L.flags[i] & kLegSwing) || l.body_segment != 0) continue;
            const vec3 d = c.ctrl.root_ws + up * c.pelvis.height_m + q * l.hip_bs - L.planted_ws[i];
            const float r = kHipRaiseReach * l.reach_m, b = glm::dot(d, up);
            const float disc = b * b - glm::dot(d, d) + r * r;
            raise = std::min(raise, disc > 0.0f ? std::max(0.0f, -b + std::sqrt(disc)) : 0.0f);
        }
        if (raise > 0.0f && std::isfinite(raise)) {
            c.pelvis.height_m += raise;
            c.pelvis.height_rate_mps = std::max(0.0f, c.pelvis.height_rate_mps);
        }
    }
    if (!offscreen) {
        // Planted feet bound the body: no hip of the front segment ends up farther from
        // its planted foot than kReachBound of the leg's reach (a leg held for support
        // while the body creeps on at the lowest speed scale, or rises up a ramp, went
        // straight and its foot slid). Each offending leg pulls the body back toward its
        // foot, in turn, twice over. Feet on moving geometry are left out: they lift when
        // carried out of reach. A body riding a platform is not pulled back toward feet
        // on the ground beside it either: those lift (the pull made a beetle on the
        // playground's platform jump 5 cm back in a frame, out of its riding feet's reach).
        // A leg pinned by its knee on the ground (pinLeg) holds its hip where it was, when
        // that is close; the reach bound below still applies.
        for (size_t i = 0; i < m.legs.size() && !c.riding; ++i) {
            const LegModel& l = m.legs[i];
            if ((L.flags[i] & (kLegSwing | kLegPlantedMoving)) || l.body_segment != 0 ||
                !(L.pin_hip_ws[i].x < 1e29f))
                continue;
            const vec3 hip = c.ctrl.root_ws + up * c.pelvis.height_m + q * l.hip_bs;
            const vec3 back = L.pin_hip_ws[i] - hip;
            if (!isFinite(back) || glm::length(back) > 0.1f * l.reach_m) continue;
            c.ctrl.root_ws += projectOnPlane(back, up);
            c.pelvis.height_m += glm::dot(back, up);
        }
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
    }
    updateBody(c, q);
    if (ctx.rays) *ctx.rays += rays;
    if (ctx.draw) drawCreature(c, *ctx.draw);
}

namespace {

// Height above a joint from which the ground under it is probed (the penetration metric
// uses the same). unit: meter
float probeAbove(const LegModel& l) {
    return std::max(std::min(0.05f, 2.0f * l.reach_m), 0.5f * l.reach_m);
}

// A joint with a surface `depth_m` straight above it (found by a ray cast down from higher
// up) is either inside solid ground, whose top that surface is, or under an overhang (the
// playground's roller over a robot's foot): then the ray cast up from the joint meets the
// overhang's underside first, below that surface. Only the first is a penetration, and
// only there does lifting the joint out make sense (lifting it onto the roller's top did
// not). One ray.
bool underOverhang(const world::GroundQuery& g, const vec3& joint, const vec3& up, float depth_m,
                   uint64_t* rays) {
    world::Ray ray;
    ray.origin_ws = joint;
    ray.direction_ws = up;
    ray.t_max_m = depth_m;
    ++*rays;
    const world::RayHit h = g.raycast(ray);
    return h.hit && h.distance_m < depth_m - std::max(1e-4f, 0.05f * depth_m);
}

// After the ground-aware solve of leg i (`ground`: the tangent plane under each joint,
// w < -1e29 where none): may the body carry the hip farther from the planted foot? Not
// when a joint pressed against the ground has no room left to rise (kPinRoom), nor when
// the leg is blocked: then the body holds the hip where the last stance solve that kept
// every joint out had it (stagePelvis moves it back), and the leg steps early.
void pinLeg(Creature& c, size_t i, const ik::ChainView& ch, const vec4* ground) {
    LegArrays& L = c.legs;
    const LegModel& l = c.model->legs[i];
    // (Only planted legs of the front segment on static ground, of a body not riding a
    // platform: the pelvis holds no other hip.)
    if ((L.flags[i] & (kLegSwing | kLegPlantedMoving)) || l.body_segment != 0 || c.riding) {
        L.clear_hip_ws[i] = L.pin_hip_ws[i] = vec3(1e30f);
        return;
    }
    if (L.flags[i] & kLegBlocked) {
        L.pin_hip_ws[i] = L.clear_hip_ws[i];
        return;
    }
    const size_t nb = l.bone_count;
    const float near = 0.01f * l.reach_m;
    float span = 0.0f;
    for (size_t k = 1; k < nb; ++k) {
        const vec3 n(ground[k]);
        if (!(ground[k].w > -1e29f) || glm::dot(ch.joints_ws[k], n) > ground[k].w + near) continue;
        span = std::max(span, glm::length(ch.joints_ws[k] - ch.joints_ws[0]) +
                                  glm::length(ch.joints_ws[nb] - ch.joints_ws[k]));
    }
    L.clear_hip_ws[i] = ch.joints_ws[0];
    L.pin_hip_ws[i] = span > kPinRoom * l.reach_m ? ch.joints_ws[0] : vec3(1e30f);
}

// How deep a joint `depth_m` below the surface straight above it is inside the solid: the
// way out can be shorter sideways (a knee just behind a stair's riser is not as deep as
// the step is high above it). Four rays along the plane perpendicular to up, as far as
// `depth_m`, one batch; returns the shortest way out found.
float depthInside(const world::GroundQuery& g, const vec3& joint, const vec3& up, float depth_m,
                  uint64_t* rays) {
    const vec3 a = anyPerpendicular(up), b = glm::cross(up, a);
    const vec3 dirs[4] = {a, -a, b, -b};
    world::Ray r[4];
    world::RayHit h[4];
    for (int k = 0; k < 4; ++k) {
        r[k].origin_ws = joint;
        r[k].direction_ws = dirs[k];
        r[k].t_max_m = depth_m;
    }
    g.raycastBatch(std::span<const world::Ray>(r, 4), std::span<world::RayHit>(h, 4));
    *rays += 4;
    float d = depth_m;
    for (const world::RayHit& hk : h)
        if (hk.hit && std::isfinite(hk.distance_m)) d = std::min(d, hk.distance_m);
    return d;
}

// Probes the ground under the interior joints of leg i (one batch) and pushes the joints
// that are below it back out, three times at most (a pushed joint moves sideways, perhaps
// over a higher surface), every frame the leg is solved (skipping frames lets the
// warm-started solve pull a knee back down unseen). Each joint is kept on the outer side
// of the ground's tangent plane under it, offset by a margin: pushing straight up on a
// boulder's flank let the re-solved joint slide back into the slope. Returns the end
// effector's distance to the target afterwards.
float liftLeg(Creature& c, size_t i, const ik::ChainView& ch, const vec3& target,
              const world::GroundQuery& g, float tolerance_m, uint64_t* rays) {
    const CreatureModel& m = *c.model;
    const LegModel& l = m.legs[i];
    const vec3 up = c.ctrl.up_ws;
    const size_t nb = l.bone_count;
    const float above = probeAbove(l);
    const float below = 0.5f * l.reach_m;
    const bool swinging = (c.legs.flags[i] & kLegSwing) != 0;
    float floor_m[7];
    vec4 ground[7];
    world::Ray r[6];
    world::RayHit h[6];
    float err = glm::length(ch.joints_ws[nb] - target);
    c.legs.flags[i] &= uint8_t(~kLegBlocked);
    // The least buried pose probed so far (deepest joint below the ground straight above
    // it): a push can move a joint sideways under higher ground (a crab's coxa pushed
    // along a boulder's flank ended 14 mm deeper), and a leg that stays blocked keeps the
    // best of its rounds, not the last.
    vec3 best_j[7];
    quat best_f[6];
    float best_depth = 1e30f, depth_now = 0.0f;
    auto keepBest = [&] {
        if (!(best_depth < depth_now)) return;
        for (size_t k = 0; k <= nb; ++k) ch.joints_ws[k] = best_j[k];
        for (size_t k = 0; k < nb; ++k) ch.frames_ws[k] = best_f[k];
        err = glm::length(ch.joints_ws[nb] - target);
    };
    for (int round = 0; round <= 3; ++round) {
        const size_t nr = nb - 1;
        for (size_t k = 1; k < nb; ++k) {
            r[k - 1].origin_ws = ch.joints_ws[k] + up * above;
            r[k - 1].direction_ws = -up;
            r[k - 1].t_max_m = above + below;
        }
        g.raycastBatch(std::span<const world::Ray>(r, nr), std::span<world::RayHit>(h, nr));
        *rays += nr;
        bool lift = false;
        depth_now = 0.0f;
        floor_m[0] = floor_m[nb] = -1e30f;
        ground[0] = ground[nb] = vec4(up, -1e30f);
        for (size_t k = 1; k < nb; ++k) {
            const world::RayHit& hk = h[k - 1];
            floor_m[k] = -1e30f;
            ground[k] = vec4(up, -1e30f);
            if (!hk.hit || !isFinite(hk.point_ws)) continue;
            const float depth = glm::dot(hk.point_ws - ch.joints_ws[k], up);
            if (depth > 0.0f && underOverhang(g, ch.joints_ws[k], up, depth, rays)) continue;
            depth_now = std::max(depth_now, depth);
            const float margin =
                std::min(m.radii_m[l.bone_begin + k - 1], 0.05f * l.reach_m) + 0.002f * l.reach_m;
            floor_m[k] = glm::dot(hk.point_ws, up) + margin;
            // The tangent plane, for ground that faces up at all (a ray cast down hits
            // nothing else, but a bad normal must not turn the push sideways).
            vec3 n = isFinite(hk.normal_ws) ? safeNormalize(hk.normal_ws, up) : up;
            if (glm::dot(n, up) < 0.2f) n = up;
            ground[k] = vec4(n, glm::dot(n, hk.point_ws) + margin);
            lift |= glm::dot(ch.joints_ws[k], n) < ground[k].w - tolerance_m;
        }
        if (round == 0) c.legs.hip_floor_m[i] = nb >= 2 ? floor_m[1] : -1e30f;
        if (depth_now < best_depth) {
            best_depth = depth_now;
            for (size_t k = 0; k <= nb; ++k) best_j[k] = ch.joints_ws[k];
            for (size_t k = 0; k < nb; ++k) best_f[k] = ch.frames_ws[k];
        }
        if (!lift) break;
        if (round == 3) {
            // Still under after three pushes: ask for an early step.
            c.legs.flags[i] |= kLegBlocked;
            keepBest();
            break;
        }
        vec3 keep_j[7];
        quat keep_f[6];
        for (size_t k = 0; k <= nb; ++k) keep_j[k] = ch.joints_ws[k];
        for (size_t k = 0; k < nb; ++k) keep_f[k] = ch.frames_ws[k];
        auto restore = [&] {
            for (size_t k = 0; k <= nb; ++k) ch.joints_ws[k] = keep_j[k];
            for (size_t k = 0; k < nb; ++k) ch.frames_ws[k] = keep_f[k];
        };
        const float limit = std::max(err, 5.0f * tolerance_m);
        const std::span<const vec4> planes_ground(ground, nb + 1);
        // A solve can end on its target with a joint still inside (a bone along the
        // plane's normal turns about its neighbours without leaving the half-space): that
        // is a failure too.
        const float under_tol = std::max(tolerance_m, 0.002f * l.reach_m);
        auto under = [&](std::span<const vec4> pl) {
            for (size_t k = 1; k < nb; ++k)
                if (glm::dot(ch.joints_ws[k], vec3(pl[k])) < pl[k].w - under_tol) return true;
            return false;
        };
        // The first solve on its target, inside or not: taken when no other clears (the
        // planes are only the ground's tangents under where the joints were, and the next
        // round's probe judges it).
        vec3 first_j[7];
        quat first_f[6];
        float first_e = -1.0f;
        auto note = [&](float e) {
            if (first_e >= 0.0f || e > limit) return;
            first_e = e;
            for (size_t k = 0; k <= nb; ++k) first_j[k] = ch.joints_ws[k];
            for (size_t k = 0; k < nb; ++k) first_f[k] = ch.frames_ws[k];
        };
        float e = liftLegOutside(ch, target, up, planes_ground, tolerance_m, 16);
        bool inside = under(planes_ground);
        note(e);
        if ((e > limit || inside) && nb >= 3) {
            // The joint cannot rise where it is (an ankle out over a higher step than the
            // foot's): stand the last segment up from the foot (straight up, then leaning
            // toward the hip) and lift the rest.
            const vec3 in = safeNormalize(projectOnPlane(keep_j[0] - target, up), vec3(0.0f));
            for (float a : {0.0f, 0.5f, 0.9f}) {
                restore();
                const vec3 dir = safeNormalize(up * std::cos(a) + in * std::sin(a), up);
                e = liftLegOutside(ch, target, up, planes_ground, tolerance_m, 16, &dir);
                inside = under(planes_ground);
                note(e);
                if (e <= limit && !inside) break;
            }
        }
        if (e > limit || inside) {
            // Not over it, then: out of its side (a post, a crate's wall). For each buried
            // joint, the bone coming from the hip side (or from the foot) meets the
            // obstacle's face; keep the joint outside that face.
            vec4 planes[7];
            bool any_side = false;
            for (size_t k = 0; k <= nb; ++k) planes[k] = ground[k];
            for (size_t k = 1; k < nb; ++k) {
                if (glm::dot(keep_j[k], vec3(ground[k])) >= ground[k].w) continue;
                for (const vec3& from : {keep_j[k - 1], keep_j[k + 1]}) {
                    const vec3 d = keep_j[k] - from;
                    const float dl = glm::length(d);
                    if (!(dl > 1e-9f)) continue;
                    world::Ray ray;
                    ray.origin_ws = from;
                    ray.direction_ws = d / dl;
                    ray.t_max_m = dl;
                    const world::RayHit hk = g.raycast(ray);
                    ++*rays;
                    if (!hk.hit || !isFinite(hk.point_ws) || !isFinite(hk.normal_ws)) continue;
                    const vec3 nrm = safeNormalize(hk.normal_ws, up);
                    const float margin = floor_m[k] - glm::dot(h[k - 1].point_ws, up);
                    planes[k] = vec4(nrm, glm::dot(nrm, hk.point_ws) + margin);
                    any_side = true;
                    break;
                }
            }
            if (any_side) {
                restore();
                const std::span<const vec4> pl(planes, nb + 1);
                e = liftLegOutside(ch, target, up, pl, tolerance_m, 16);
                inside = under(pl);
                note(e);
            }
        }
        if (swinging && inside) {
            // A swinging foot touches nothing: it may rise off its arc until the leg
            // clears the ground (a crab's ankle stayed in a boulder's flank just after
            // lift-off, its shin along the slope's normal).
            // A straight leg cannot bend its knee out at all: the foot comes in toward
            // the hip too (a beetle's arc over a boulder passed 1.03 of its reach).
            const vec3 hip = keep_j[0];
            for (float rise : {0.1f, 0.2f}) {
                restore();
                vec3 t = target + up * (rise * l.reach_m);
                const float d = glm::length(t - hip), bound = 0.95f * l.reach_m;
                if (d > bound) t = hip + (t - hip) * (bound / d);
                // The foot itself must not end up inside anything: no surface straight
                // above it, nor between where it is and there (a harvestman's foot, pulled
                // in toward a hip below it, went 0.23 m into a boulder's flank).
                world::Ray to[2];
                to[0].origin_ws = keep_j[nb];
                to[0].direction_ws = safeNormalize(t - keep_j[nb], up);
                to[0].t_max_m = glm::length(t - keep_j[nb]) + m.radii_m[l.bone_begin + nb - 1];
                to[1].origin_ws = t + up * above;
                to[1].direction_ws = -up;
                to[1].t_max_m = above;
                world::RayHit hit_to[2];
                g.raycastBatch(std::span<const world::Ray>(to, 2),
                               std::span<world::RayHit>(hit_to, 2));
                *rays += 2;
                if (hit_to[0].hit || hit_to[1].hit) continue;
                if (liftLegOutside(ch, t, up, planes_ground, tolerance_m, 16) <= limit &&
                    !under(planes_ground)) {
                    e = glm::length(ch.joints_ws[nb] - target);
                    inside = false;
                    break;
                }
            }
        }
        const bool slack_ok = e > limit && !inside && swinging && e <= kSwingLiftSlack * l.reach_m;
        if ((inside || (e > limit && !slack_ok)) && first_e >= 0.0f) {
            for (size_t k = 0; k <= nb; ++k) ch.joints_ws[k] = first_j[k];
            for (size_t k = 0; k < nb; ++k) ch.frames_ws[k] = first_f[k];
            e = first_e;
            inside = false;
        }
        if (e > limit && !inside && swinging && e <= kSwingLiftSlack * l.reach_m) {
            // A swinging foot touches nothing: clearing the ground comes before following
            // the arc exactly (a leg lifting off a flank with its knee in the slope).
            err = e;
            continue;
        }
        if (inside) e = std::max(e, 2.0f * limit + tolerance_m);
        if (e > limit) {
            // The floors cannot all be met with the foot on its target (the foot is too
            // far from the hip past an edge, or the hip itself is too low): keep the solved
            // pose rather than drag the foot, and ask for an early step.
            restore();
            keepBest();
            c.legs.flags[i] |= kLegBlocked;
            pinLeg(c, i, ch, ground);
            return err;
        }
        err = e;
    }
    pinLeg(c, i, ch, ground);
    return err;
}

}  // namespace

void stageIk(Creature& c, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    LegArrays& L = c.legs;
    const world::GroundQuery& g = *ctx.ground;
    const vec3 up = c.ctrl.up_ws;
    ++c.frame;
    if (c.lod == LodLevel::kOffscreen) return;
    const CrowdSettings& s = *ctx.settings;
    ik::FabrikSettings fs;
    fs.max_iterations = std::max(1, s.ik_iterations);
    fs.tolerance_m = kIkTolerance;
    LegSolve kind = legSolveKind(s.ik_solver);
    const bool coarse = c.lod == LodLevel::kCoarse;
    if (coarse) {
        fs.max_iterations = std::max(2, fs.max_iterations / 2);
        if (kind == LegSolve::kConstrained) kind = LegSolve::kTwoBone;
    }
    const bool interpolate_frame = coarse && ((c.frame + c.id) & 1u);
    uint64_t rays = 0;
    constexpr size_t kMaxProbes = 64;
    world::Ray probe_rays[kMaxProbes];
    float probe_above[kMaxProbes];
    size_t probes = 0;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        const LegModel& l = m.legs[i];
        const ik::ChainView ch = c.chain(i);
        const vec3 hip = bodyPoint(L.body[l.body_segment], l.hip_bs);
        const vec3 target = L.ik_target_ws[i];
        if (coarse) {
            // No ground-aware solve at this detail.
            L.hip_floor_m[i] = -1e30f;
            L.clear_hip_ws[i] = L.pin_hip_ws[i] = vec3(1e30f);
        }
        const vec3 dhip = hip - ch.joints_ws[0];
        const size_t nb = l.bone_count;
        for (size_t k = 0; k <= nb; ++k) ch.joints_ws[k] += dhip;
        const bool moved =
            glm::length(dhip) > 1e-7f || glm::length(target - L.prev_target_ws[i]) > 1e-7f;
        if (interpolate_frame && L.prev_target_ws[i].x < 1e29f) {
            const vec3 dt = target - L.prev_target_ws[i];
            for (size_t k = 1; k <= nb; ++k) ch.joints_ws[k] += dt * (float(k) / float(nb));
        } else if (moved || !(L.flags[i] & kLegIkConverged)) {
            // A leg whose constrained solve stalled recently retries the limits only every
            // 8th frame (the fallback would win anyway), backing off to every 64th while
            // the retries keep stalling (a failed retry costs a full constrained solve plus
            // the fallback); swing targets need less precision.
            LegSolve leg_kind = kind;
            const bool stalled = (L.flags[i] & kLegLimitsStalled) != 0;
            const uint32_t retry_mask = (8u << L.stall_level[i]) - 1u;
            if (kind == LegSolve::kConstrained && stalled &&
                ((c.frame + uint32_t(i)) & retry_mask) != 0)
                leg_kind = LegSolve::kUnconstrained;
            ik::FabrikSettings leg_fs = fs;
            if (L.flags[i] & kLegSwing) leg_fs.tolerance_m = 10.0f * kIkTolerance;
            bool fell_back = false;
            ik::SolveResult r = solveLeg(leg_kind, leg_fs, ch, target, &fell_back);
            if (leg_kind == LegSolve::kConstrained) {
                if (fell_back) {
                    if (stalled) L.stall_level[i] = uint8_t(std::min(3, L.stall_level[i] + 1));
                    L.flags[i] |= kLegLimitsStalled;
                } else {
                    L.flags[i] &= uint8_t(~kLegLimitsStalled);
                    L.stall_level[i] = 0;
                }
            }
            if (r.status != ik::SolveStatus::kReached && r.error_m > 10.0f * leg_fs.tolerance_m &&
                glm::length(target - hip) < 0.98f * l.reach_m) {
                // Stalled from the warm start (a folded configuration): restart from the
                // rest pose, moved with the body, and keep whichever is closer.
                vec3 keep_j[7];
                quat keep_f[6];
                for (size_t k = 0; k <= nb; ++k) keep_j[k] = ch.joints_ws[k];
                for (size_t k = 0; k < nb; ++k) keep_f[k] = ch.frames_ws[k];
                const BodyTransform& t = L.body[l.body_segment];
                for (size_t k = 0; k <= nb; ++k)
                    ch.joints_ws[k] = bodyPoint(t, m.rest_joints_bs[l.joint_begin + k]);
                for (size_t k = 0; k < nb; ++k)
                    ch.frames_ws[k] =
                        glm::normalize(t.orientation_ws * m.rest_frames_bs[l.bone_begin + k]);
                ik::FabrikSettings cold = leg_fs;
                cold.max_iterations = std::max(30, fs.max_iterations);
                const ik::SolveResult r2 = solveLeg(leg_kind, cold, ch, target);
                if (r2.error_m <= r.error_m) {
                    r = r2;
                } else {
                    for (size_t k = 0; k <= nb; ++k) ch.joints_ws[k] = keep_j[k];
                    for (size_t k = 0; k < nb; ++k) ch.frames_ws[k] = keep_f[k];
                }
            }
            if (!(L.flags[i] & kLegSwing) && r.error_m > 5.0f * leg_fs.tolerance_m &&
                glm::length(target - hip) < l.reach_m) {
                // A planted foot must not slide: a stance solve that is still off its
                // target gets a longer unconstrained solve from where it stopped.
                vec3 keep_j[7];
                quat keep_f[6];
                for (size_t k = 0; k <= nb; ++k) keep_j[k] = ch.joints_ws[k];
                for (size_t k = 0; k < nb; ++k) keep_f[k] = ch.frames_ws[k];
                ik::FabrikSettings more = leg_fs;
                more.max_iterations = std::max(60, fs.max_iterations);
                more.min_progress_fraction = 0.0f;
                const ik::SolveResult r3 = solveLeg(LegSolve::kUnconstrained, more, ch, target);
                if (r3.error_m < r.error_m) {
                    r = r3;
                } else {
                    for (size_t k = 0; k <= nb; ++k) ch.joints_ws[k] = keep_j[k];
                    for (size_t k = 0; k < nb; ++k) ch.frames_ws[k] = keep_f[k];
                }
            }
            if (!coarse) {
                // Ground-aware legs: interior joints below the surface are lifted back
                // above it along the creature's up (knees over step edges and crates).
                const float err = liftLeg(c, i, ch, target, g, leg_fs.tolerance_m, &rays);
                if (err > leg_fs.tolerance_m && r.status == ik::SolveStatus::kReached)
                    r.status = ik::SolveStatus::kIterationLimit;
            }
            if (r.status == ik::SolveStatus::kReached)
                L.flags[i] |= kLegIkConverged;
            else
                L.flags[i] &= uint8_t(~kLegIkConverged);
        }
        // Repair non-finite joints (never expected): back to the rest pose.
        bool bad = false;
        for (size_t k = 0; k <= nb; ++k) bad |= !isFinite(ch.joints_ws[k]);
        for (size_t k = 0; k < nb; ++k) bad |= !isFinite(ch.frames_ws[k]);
        if (bad) {
            const BodyTransform& t = L.body[l.body_segment];
            for (size_t k = 0; k <= nb; ++k)
                ch.joints_ws[k] = bodyPoint(t, m.rest_joints_bs[l.joint_begin + k]);
            for (size_t k = 0; k < nb; ++k)
                ch.frames_ws[k] =
                    glm::normalize(t.orientation_ws * m.rest_frames_bs[l.bone_begin + k]);
            if (ctx.metrics) ++ctx.metrics->nan;
        }
        L.prev_hip_ws[i] = hip;
        L.prev_target_ws[i] = target;
        if (ctx.metrics && s.quality_metrics) {
            MetricsBlock& mb = *ctx.metrics;
            const float err = glm::length(ch.joints_ws[nb] - target);
            mb.ikError(double(err) * 1e3);
            if (glm::length(target - hip) > l.reach_m) ++mb.overextension;
            if (!(L.flags[i] & kLegSwing))
                mb.stanceSlide(double(glm::length(ch.joints_ws[nb] - L.planted_ws[i])) * 1e3);
            if (!coarse && ((c.frame + uint32_t(i)) % kPenetrationStride) == 0) {
                // Penetration probes, a deterministic subset: this leg's joints this frame
                // (every leg every kPenetrationStride frames, staggered), cast together
                // below.
                const float above = probeAbove(l);
                for (size_t k = 1; k <= nb && probes < kMaxProbes; ++k) {
                    world::Ray& r = probe_rays[probes];
                    r.origin_ws = ch.joints_ws[k] + up * above;
                    r.direction_ws = -up;
                    r.t_max_m = above;
                    probe_above[probes++] = above;
                }
            }
        }
    }
    if (probes > 0) {
        world::RayHit hits[kMaxProbes];
        g.raycastBatch(std::span<const world::Ray>(probe_rays, probes),
                       std::span<world::RayHit>(hits, probes));
        rays += probes;
        for (size_t k = 0; k < probes; ++k) {
            if (!hits[k].hit || !(hits[k].distance_m < probe_above[k])) continue;
            const float depth = probe_above[k] - hits[k].distance_m;
            const vec3 joint = probe_rays[k].origin_ws - up * probe_above[k];
            if (!underOverhang(g, joint, up, depth, &rays))
                ctx.metrics->penetration(double(depthInside(g, joint, up, depth, &rays)) * 1e3,
                                         double(depth) * 1e3);
        }
    }
    if (ctx.rays) *ctx.rays += rays;
}

void drawCreature(const Creature& c, DebugDraw& draw, const DebugDrawOptions& o) {
    const CreatureModel& m = *c.model;
    const LegArrays& L = c.legs;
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

void hashCreature(const Creature& c, Hasher& h) {
    const CreatureModel& m = *c.model;
    const LegArrays& L = c.legs;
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
