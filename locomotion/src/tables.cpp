// The crowd-wide tables: rows appended at spawn, dropped in one pass after removals.

#include <algorithm>

#include "frame.h"

namespace tarsus::loco {
namespace {

// Calls f(vector, rows per creature kind) for every per-leg, per-joint, per-bone,
// per-segment and per-trail-sample table, so that append and compact cannot miss one.
enum class Rows { kLeg, kJoint, kBone, kSegment, kTrail };

template <typename F>
void forEachTable(CrowdTables& t, F&& f) {
    f(t.flags, Rows::kLeg);
    f(t.stall_level, Rows::kLeg);
    f(t.offset_from, Rows::kLeg);
    f(t.offset_to, Rows::kLeg);
    f(t.stance_cycles, Rows::kLeg);
    f(t.swing_progress, Rows::kLeg);
    f(t.swing_cycles, Rows::kLeg);
    f(t.retry_cycles, Rows::kLeg);
    f(t.hip_floor_m, Rows::kLeg);
    f(t.solve_error_m, Rows::kLeg);
    f(t.planted_geom, Rows::kLeg);
    f(t.target_geom, Rows::kLeg);
    f(t.plan_version, Rows::kLeg);
    f(t.bend, Rows::kLeg);
    f(t.rejected, Rows::kLeg);
    f(t.relief, Rows::kLeg);
    f(t.planted_ws, Rows::kLeg);
    f(t.planted_ls, Rows::kLeg);
    f(t.target_ls, Rows::kLeg);
    f(t.ik_target_ws, Rows::kLeg);
    f(t.prev_target_ws, Rows::kLeg);
    f(t.clear_hip_ws, Rows::kLeg);
    f(t.pin_hip_ws, Rows::kLeg);
    f(t.pole_ws, Rows::kLeg);
    f(t.chain_root_ws, Rows::kLeg);
    f(t.curve, Rows::kLeg);
    f(t.joints_ws, Rows::kJoint);
    f(t.probe_ws, Rows::kJoint);
    f(t.probe_clear_m, Rows::kJoint);
    f(t.probe_age, Rows::kJoint);
    f(t.frames_ws, Rows::kBone);
    f(t.body, Rows::kSegment);
    f(t.trail_ws, Rows::kTrail);
    f(t.trail_up_ws, Rows::kTrail);
}

size_t rowsOf(const CreatureModel& m, Rows r) {
    switch (r) {
        case Rows::kLeg: return m.legs.size();
        case Rows::kJoint: return m.joint_count;
        case Rows::kBone: return m.bone_count;
        case Rows::kSegment: return m.segment_count;
        case Rows::kTrail: return m.trail_capacity;
    }
    return 0;
}

uint32_t beginOf(const Creature& c, Rows r) {
    switch (r) {
        case Rows::kLeg: return c.leg_begin;
        case Rows::kJoint: return c.joint_begin;
        case Rows::kBone: return c.bone_begin;
        case Rows::kSegment: return c.segment_begin;
        case Rows::kTrail: break;
    }
    return c.trail_begin;
}

}  // namespace

void CrowdTables::append(Creature& c) {
    const CreatureModel& m = *c.model;
    c.leg_begin = uint32_t(flags.size());
    c.joint_begin = uint32_t(joints_ws.size());
    c.bone_begin = uint32_t(frames_ws.size());
    c.segment_begin = uint32_t(body.size());
    c.trail_begin = uint32_t(trail_ws.size());
    // Tables grow by a quarter at a time (not doubling): a crowd of 100,000 creatures
    // keeps less than a quarter of its state as spare capacity.
    forEachTable(*this, [&](auto& v, Rows r) {
        const size_t n = v.size() + rowsOf(m, r);
        if (n > v.capacity()) v.reserve(std::max(n, v.capacity() + v.capacity() / 4));
        v.resize(n);
    });

    std::fill_n(frames_ws.begin() + c.bone_begin, m.bone_count, quat(1, 0, 0, 0));
}

void CrowdTables::remove(size_t index) {
    dead_legs += creatures[index].legCount();
    if (index + 1 != creatures.size()) creatures[index] = std::move(creatures.back());
    creatures.pop_back();
}

void CrowdTables::compact() {
    if (dead_legs == 0) return;
    // Rows are packed in the order they were appended (every kind of row was appended
    // together, so leg_begin orders them all), each range moving down or staying.
    std::vector<uint32_t> order(creatures.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = uint32_t(k);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return creatures[a].leg_begin < creatures[b].leg_begin;
    });
    forEachTable(*this, [&](auto& v, Rows r) {
        size_t out = 0;
        for (uint32_t k : order) {
            const Creature& c = creatures[k];
            const size_t n = rowsOf(*c.model, r), from = beginOf(c, r);
            if (from != out) std::move(v.begin() + from, v.begin() + from + n, v.begin() + out);
            out += n;
        }
        v.resize(out);
    });
    uint32_t leg = 0, joint = 0, bone = 0, segment = 0, trail = 0;
    for (uint32_t k : order) {
        Creature& c = creatures[k];
        const CreatureModel& m = *c.model;
        c.leg_begin = leg;
        c.joint_begin = joint;
        c.bone_begin = bone;
        c.segment_begin = segment;
        c.trail_begin = trail;
        leg += uint32_t(m.legs.size());
        joint += m.joint_count;
        bone += m.bone_count;
        segment += m.segment_count;
        trail += m.trail_capacity;
    }
    dead_legs = 0;
}

LegArrays CrowdTables::legs(const Creature& c) {
    LegArrays L;
    const size_t l = c.leg_begin;
    L.flags = flags.data() + l;
    L.stall_level = stall_level.data() + l;
    L.offset_from = offset_from.data() + l;
    L.offset_to = offset_to.data() + l;
    L.stance_cycles = stance_cycles.data() + l;
    L.swing_progress = swing_progress.data() + l;
    L.swing_cycles = swing_cycles.data() + l;
    L.retry_cycles = retry_cycles.data() + l;
    L.hip_floor_m = hip_floor_m.data() + l;
    L.solve_error_m = solve_error_m.data() + l;
    L.planted_geom = planted_geom.data() + l;
    L.target_geom = target_geom.data() + l;
    L.plan_version = plan_version.data() + l;
    L.bend = bend.data() + l;
    L.rejected = rejected.data() + l;
    L.relief = relief.data() + l;
    L.planted_ws = planted_ws.data() + l;
    L.planted_ls = planted_ls.data() + l;
    L.target_ls = target_ls.data() + l;
    L.curve = curve.data() + l;
    L.ik_target_ws = ik_target_ws.data() + l;
    L.prev_target_ws = prev_target_ws.data() + l;
    L.clear_hip_ws = clear_hip_ws.data() + l;
    L.pin_hip_ws = pin_hip_ws.data() + l;
    L.pole_ws = pole_ws.data() + l;
    L.chain_root_ws = chain_root_ws.data() + l;
    L.joints_ws = joints_ws.data() + c.joint_begin;
    L.probe_ws = probe_ws.data() + c.joint_begin;
    L.probe_clear_m = probe_clear_m.data() + c.joint_begin;
    L.probe_age = probe_age.data() + c.joint_begin;
    L.frames_ws = frames_ws.data() + c.bone_begin;
    L.body = body.data() + c.segment_begin;
    L.trail_ws = trail_ws.data() + c.trail_begin;
    L.trail_up_ws = trail_up_ws.data() + c.trail_begin;
    return L;
}

Block makeBlock(CrowdTables& t, uint32_t begin, uint32_t end, std::vector<LegArrays>& views) {
    views.resize(end - begin);
    for (uint32_t k = begin; k < end; ++k) views[k - begin] = t.legs(t.creatures[k]);
    return Block{&t, begin, end, views.data()};
}

size_t CrowdTables::bytes() const {
    size_t b = creatures.capacity() * sizeof(Creature);
    for (const Creature& c : creatures) b += c.path_ws.capacity() * sizeof(vec3);
    forEachTable(const_cast<CrowdTables&>(*this), [&](auto& v, Rows) {
        b += v.capacity() * sizeof(typename std::decay_t<decltype(v)>::value_type);
    });
    return b;
}

ik::ChainView legChain(const Creature& c, const LegArrays& L, size_t leg) {
    const CreatureModel& m = *c.model;
    const LegModel& l = m.legs[leg];
    ik::ChainView v;
    v.joints_ws = std::span<vec3>(L.joints_ws + l.joint_begin, l.bone_count + 1);
    v.lengths_m = std::span<const float>(m.lengths_m.data() + l.bone_begin, l.bone_count);
    v.constraints =
        std::span<const ik::JointConstraint>(m.constraints.data() + l.bone_begin, l.bone_count);
    v.frames_ws = std::span<quat>(L.frames_ws + l.bone_begin, l.bone_count);
    v.root_frame_ws = L.chain_root_ws[leg];
    v.pole_ws = L.pole_ws[leg];
    v.use_pole = true;
    return v;
}

void updateLegRoots(const Creature& c, const LegArrays& L) {
    const CreatureModel& m = *c.model;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        const LegModel& l = m.legs[i];
        const BodyTransform& t = L.body[l.body_segment];
        L.chain_root_ws[i] = glm::normalize(t.orientation_ws * l.leg_frame_bs);
        L.pole_ws[i] = bodyPoint(t, l.hip_bs + l.bend_hint_bs * l.reach_m);
    }
}

void LegPose::save(const ik::ChainView& ch) {
    bones = uint32_t(std::min(ch.boneCount(), kMaxSegmentsPerLeg));
    for (size_t k = 0; k <= bones; ++k) joints[k] = ch.joints_ws[k];
    for (size_t k = 0; k < bones && k < ch.frames_ws.size(); ++k) frames[k] = ch.frames_ws[k];
}

void LegPose::restore(const ik::ChainView& ch) const {
    for (size_t k = 0; k <= bones; ++k) ch.joints_ws[k] = joints[k];
    for (size_t k = 0; k < bones && k < ch.frames_ws.size(); ++k) ch.frames_ws[k] = frames[k];
}

}  // namespace tarsus::loco
