// Creature models: everything derived once from a validated description and shared by
// every creature of it (leg frames, rest poses, joint limits as ik constraints, sizes for
// avoidance, separation and the pelvis).

#include <algorithm>
#include <array>
#include <cmath>

#include "frame.h"

namespace tarsus::loco {

size_t CreatureModel::bytes() const {
    size_t b = sizeof(CreatureModel) + legs.capacity() * sizeof(LegModel) +
               lengths_m.capacity() * sizeof(float) + radii_m.capacity() * sizeof(float) +
               constraints.capacity() * sizeof(ik::JointConstraint) +
               rest_joints_bs.capacity() * sizeof(vec3) + rest_frames_bs.capacity() * sizeof(quat) +
               ik_legs.capacity() * sizeof(ik::LegModel);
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
        // The leg as the ik leg solver sees it: bone 0 relative to the leg frame (the root
        // frame of the leg's chain).
        std::array<quat, kMaxSegmentsPerLeg> locals;
        ik::localRotations(rf, lm.leg_frame_bs, std::span<quat>(locals.data(), lm.bone_count));
        ik::LegModelDesc ld;
        ld.lengths_m = std::span<const float>(m->lengths_m.data() + lm.bone_begin, lm.bone_count);
        ld.constraints = std::span<const ik::JointConstraint>(m->constraints.data() + lm.bone_begin,
                                                              lm.bone_count);
        ld.rest_local_ls = std::span<const quat>(locals.data(), lm.bone_count);
        auto leg_model = ik::buildLegModel(ld);
        m->ik_legs.push_back(leg_model.ok() ? *leg_model : ik::LegModel{});
        // Rest feet are in their own segment's body space: the radius is one segment's
        // footprint, whatever the body's length (subtracting the segment's offset along
        // the body made a 17-segment centipede's 0.49 m).
        const vec3 f = l.rest_foot_bs;
        const double across = std::sqrt(double(f.x) * f.x + double(f.z) * f.z);
        turn += across;
        radius = std::max(radius, across);
    }
    if (auto group = ik::LegGroup::build(m->ik_legs); group.ok()) m->leg_group = std::move(*group);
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

}  // namespace tarsus::loco
