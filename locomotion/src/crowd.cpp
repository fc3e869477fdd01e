// Crowd: the frame for many creatures.
//
// Design note. Abdul Karim et al. 2013 animated dozens of creatures with level of detail;
// tarsus aims at tens of thousands on two cores. Creatures live in crowd-wide tables
// (frame.h): one array of creature state and one array per leg field over every leg.
// Creatures are independent within a frame except for separation steering, which reads a
// snapshot of every position taken before the parallel part (a sorted uniform grid, its
// cells found by hashing), so a creature's update depends only on its own rows, the
// read-only world and that snapshot: poses are bitwise identical whatever the number of
// threads or the block size. The parallel part is a tbb::parallel_for over blocks of
// creatures; inside a block the frame's stages (kFrameStages) run one after the other,
// each over all the block's creatures, with one clock read per stage. Metrics are
// accumulated per block in plain integers and merged with atomics, so they too are
// independent of the split. Nothing allocates per frame after warm-up: the tables and
// grid vectors keep their capacity, and each worker has its own scratch.

#include "tarsus/locomotion/crowd.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "frame.h"
#include "plausibility_tracker.h"
#include "tarsus/core/hash.h"
#include "tarsus/core/timer.h"

namespace tarsus::loco {
namespace {

void hashString(Hasher& h, const std::string& s) {
    h.value(s.size());
    h.bytes(s.data(), s.size());
}

uint64_t hashCreatureDesc(const CreatureDesc& d) {
    Hasher h;
    hashString(h, d.name);
    h.value(d.body.segment_count);
    h.value(d.body.segment_spacing_m);
    h.value(d.body.standing_height_m);
    h.value(d.body.color_rgba);
    for (const BodyPartDesc& p : d.body.parts) h.value(p);
    for (const LegDesc& l : d.legs) {
        hashString(h, l.name);
        h.value(l.side);
        h.value(l.body_segment);
        h.value(l.hip_bs);
        h.value(l.rest_foot_bs);
        h.value(l.bend_hint_bs);
        h.value(l.foot_radius_m);
        // Field by field: JointDesc has padding after its kind, which would hash whatever
        // bytes happen to be there (equal creatures would then not share a model).
        for (const SegmentDesc& s : l.segments) {
            const JointDesc& j = s.joint;
            h.value(s.length_m);
            h.value(s.radius_m);
            h.value(uint32_t(j.kind));
            h.value(j.axis_lf);
            h.value(j.min_rad);
            h.value(j.max_rad);
            h.value(j.cone_x_rad);
            h.value(j.cone_y_rad);
            h.value(j.twist_min_rad);
            h.value(j.twist_max_rad);
        }
    }
    h.value(d.limits);
    hashString(h, d.default_gait);
    return h.digest();
}

uint64_t cellKey(int x, int y, int z) {
    auto u = [](int v) { return uint64_t(uint32_t(v + (1 << 20)) & 0x1FFFFFu); };
    return (u(x) << 42) | (u(y) << 21) | u(z);
}

}  // namespace

const char* frameStageName(size_t index) {
    return index < kFrameStageCount ? kFrameStages[index].name : "unknown";
}

quat LegPoseView::localRotation(size_t bone) const {
    if (bone >= frames_ws.size()) return quat(1, 0, 0, 0);
    const quat parent = bone == 0 ? root_frame_ws : frames_ws[bone - 1];
    return glm::normalize(glm::conjugate(parent) * frames_ws[bone]);
}

LegPoseView PoseView::leg(size_t i) const {
    LegPoseView v;
    const Creature* c = creature_;
    if (!c || !tables_ || i >= c->legCount()) return v;
    const LegModel& l = c->model->legs[i];
    const LegArrays L = tables_->legs(*c);
    v.joints_ws = std::span<const vec3>(L.joints_ws + l.joint_begin, l.bone_count + 1);
    v.frames_ws = std::span<const quat>(L.frames_ws + l.bone_begin, l.bone_count);
    v.root_frame_ws = legChain(*c, L, i).root_frame_ws;
    v.target_ws = L.ik_target_ws[i];
    v.in_stance = !(L.flags[i] & kLegSwing);
    const float blend = smoothstep01(c->gait_blend);
    v.phase = wrap01(c->phase + blendPhase(L.offset_from[i], L.offset_to[i], blend));
    v.swing_progress = v.in_stance ? 0.0f : std::clamp(L.swing_progress[i], 0.0f, 1.0f);
    v.last_plan_rejected = L.rejected[i];
    return v;
}

// ---------------------------------------------------------------------------------------
// Separation
//
// A creature's extent is what the body-overlap metric and a viewer see: every body part
// (an ellipsoid, as a disc of its largest radius in the creature's ground plane, on the
// segment that carries it: all seventeen of a centipede's, not its head alone) and, as a
// softer outer ring, its legs' reach around each segment that carries legs. Three kinds
// of pair push apart: ring on ring (legs interleave), body in the other's ring (joints
// inside a body) and body on body, the strongest. A neighbour's pairs of one kind are
// summed but push no harder than its strongest one (a centipede's sixteen rings do not
// push sixteen times, and the push does not jump as pairs come and go).
// A push is steering the goal can outweigh; what it cannot is limitSeparation: after the
// controller, the velocity is clipped so that no body disc closes more than half the gap
// to another creature's body disc (the other closes at most the other half), less what
// the platforms under the two close of it, braking within the acceleration limit; a turn
// that alone would close a gap is undone. So two creatures' body discs do not meet while
// their controllers move them. Off a platform that carries a body in faster than braking
// holds, a creature steps aside from its line (a platform faster than it can walk still
// carries one into another). A segmented body walks only where its head faces.
// Everything reads the snapshot taken before the frame's parallel part, so the result
// does not depend on the threads or the blocks.

struct SeparationSnapshot {
    struct Disc {
        vec3 centre_ws;
        float core_m;     // a body part's largest radius; 0 for a leg ring
        float ring_m;     // the legs' reach around their segment; 0 for a body part
        vec3 forward_ws;  // a trailing segment's direction; zero: it moves with the root
    };
    struct Entry {
        vec3 root_ws;
        float bound_m;   // every disc of the creature lies within this of its root
        vec3 carry_mps;  // the platform under a riding creature: it carries the body on
        uint32_t disc_begin, disc_count;
    };
    struct CellRange {
        uint64_t key;
        uint32_t begin, end;
    };
    static constexpr uint64_t kNoCell = ~uint64_t(0);

    const std::vector<Creature>* creatures = nullptr;
    float gain = 1.0f;
    std::vector<Entry> entries;
    std::vector<Disc> discs;
    // (cell key, creature) sorted, and an open-addressing table from cell key to its range
    // in `grid` (hashing instead of binary searches keeps the neighbour lookup O(1) for
    // 100,000 creatures).
    std::vector<std::pair<uint64_t, uint32_t>> grid;
    std::vector<CellRange> cells;
    uint64_t cell_mask = 0;
    float cell_m = 1.0f;
    std::vector<uint8_t> has_legs;  // scratch: segments carrying legs
    std::vector<uint8_t> near;      // per creature: another within the limit's horizon

    // A full 64-bit mix (splitmix64's finaliser): every key bit reaches the low bits.
    static uint64_t cellHash(uint64_t key) {
        key ^= key >> 33;
        key *= 0xFF51AFD7ED558CCDull;
        key ^= key >> 33;
        key *= 0xC4CEB9FE1A85EC53ull;
        return key ^ (key >> 33);
    }

    const CellRange* findCell(uint64_t key) const {
        for (uint64_t h = cellHash(key) & cell_mask;; h = (h + 1) & cell_mask) {
            const CellRange& c = cells[h];
            if (c.key == key) return &c;
            if (c.key == kNoCell) return nullptr;
        }
    }

    float carry_max_mps = 0.0f;

    void build(const CrowdTables& tables, float g, const world::GroundQuery& ground) {
        creatures = &tables.creatures;
        gain = g;
        const size_t n = tables.creatures.size();
        entries.resize(n);
        near.assign(n, 0);
        discs.clear();
        grid.resize(n);
        float bmax = 0.01f, carry_max = 0.0f;
        for (size_t i = 0; i < n; ++i) {
            const Creature& c = tables.creatures[i];
            const CreatureModel& m = *c.model;
            const LegArrays L = tables.legs(c);
            const vec3 up = c.ctrl.up_ws;
            Entry& e = entries[i];
            e.root_ws = c.ctrl.root_ws;
            e.carry_mps = vec3(0.0f);
            if (!ground.movingHazards().empty()) {
                // The hazards stage carries the body with its planted feet on moving
                // geometry when they are at least half the planted ones (after the
                // controller): the platform's velocity under them, their mean.
                int on = 0, planted = 0;
                vec3 sum(0.0f);
                for (size_t k = 0; k < m.legs.size(); ++k) {
                    if (L.flags[k] & kLegSwing) continue;
                    ++planted;
                    if (!(L.flags[k] & kLegPlantedMoving)) continue;
                    for (const world::MovingHazard& h : ground.movingHazards())
                        if (h.geometry_id == L.planted_geom[k]) {
                            sum += h.pointVelocity(L.planted_ws[k]);
                            ++on;
                            break;
                        }
                }
                if (on > 0 && 2 * on >= planted) e.carry_mps = projectOnPlane(sum / float(on), up);
                if (!isFinite(e.carry_mps)) e.carry_mps = vec3(0.0f);
                carry_max = std::max(carry_max, glm::length(e.carry_mps));
            }
            e.disc_begin = uint32_t(discs.size());
            float bound = 0.0f;
            auto add = [&](const vec3& centre, float core, float ring, uint32_t segment) {
                const BodyTransform& t = L.body[segment];
                const vec3 fwd =
                    segment == 0
                        ? vec3(0.0f)
                        : safeNormalize(projectOnPlane(t.orientation_ws * vec3(0, 0, 1), up),
                                        vec3(0.0f));
                discs.push_back(Disc{centre, core, ring, fwd});
                bound = std::max(bound, glm::length(projectOnPlane(centre - e.root_ws, up)) +
                                            std::max(core, ring));
            };
            for (const BodyPartDesc& p : m.desc.body.parts) {
                const uint32_t sg = std::min(p.body_segment, m.segment_count - 1);
                const BodyTransform& t = L.body[sg];
                add(t.position_ws + t.orientation_ws * p.center_bs,
                    std::max({p.radii_m.x, p.radii_m.y, p.radii_m.z}), 0.0f, sg);
            }
            if (m.segment_count == 1) {
                if (!m.legs.empty()) add(L.body[0].position_ws, 0.0f, m.radius_m, 0);
                e.disc_count = uint32_t(discs.size()) - e.disc_begin;
                e.bound_m = bound;
                bmax = std::max(bmax, bound);
                continue;
            }
            has_legs.assign(m.segment_count, 0);
            for (const LegModel& l : m.legs)
                has_legs[std::min(l.body_segment, m.segment_count - 1)] = 1;
            for (uint32_t sg = 0; sg < m.segment_count; ++sg)
                if (has_legs[sg]) add(L.body[sg].position_ws, 0.0f, m.radius_m, sg);
            e.disc_count = uint32_t(discs.size()) - e.disc_begin;
            e.bound_m = bound;
            bmax = std::max(bmax, bound);
        }
        cell_m = 2.0f * bmax;
        carry_max_mps = carry_max;
        for (size_t i = 0; i < n; ++i) {
            const vec3 q = glm::floor(entries[i].root_ws / cell_m);
            grid[i] = {cellKey(int(q.x), int(q.y), int(q.z)), uint32_t(i)};
        }
        std::sort(grid.begin(), grid.end());
        size_t cap = 16;
        while (cap < 2 * n) cap *= 2;
        cells.assign(cap, CellRange{kNoCell, 0, 0});
        cell_mask = cap - 1;
        for (size_t b = 0; b < n;) {
            size_t e = b + 1;
            while (e < n && grid[e].first == grid[b].first) ++e;
            uint64_t h = cellHash(grid[b].first) & cell_mask;
            while (cells[h].key != kNoCell) h = (h + 1) & cell_mask;
            cells[h] = CellRange{grid[b].first, uint32_t(b), uint32_t(e)};
            b = e;
        }
    }

    size_t bytes() const {
        return entries.capacity() * sizeof(Entry) + discs.capacity() * sizeof(Disc) +
               grid.capacity() * sizeof(grid[0]) + cells.capacity() * sizeof(CellRange) +
               has_legs.capacity() + near.capacity();
    }

    // Calls f(j) for every other creature whose bound comes within `extra` of i's, in the
    // 27 cells around i (in key order, as the sorted grid holds them).
    template <class F>
    void neighbours(uint32_t i, float extra, F&& f) const {
        const Entry& a = entries[i];
        const vec3 up = (*creatures)[i].ctrl.up_ws;
        const vec3 q = glm::floor(a.root_ws / cell_m);
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    const CellRange* cell =
                        findCell(cellKey(int(q.x) + dx, int(q.y) + dy, int(q.z) + dz));
                    if (!cell) continue;
                    for (uint32_t g = cell->begin; g < cell->end; ++g) {
                        const uint32_t j = grid[g].second;
                        if (j == i) continue;
                        const Entry& b = entries[j];
                        const float r = a.bound_m + b.bound_m + extra;
                        const vec3 d = projectOnPlane(a.root_ws - b.root_ws, up);
                        if (glm::dot(d, d) < r * r) f(j);
                    }
                }
    }

    // The planar direction from disc b to disc a and its length; coincident discs split
    // by creature id, deterministically.
    static vec3 apart(const vec3& a, const vec3& b, const Creature& ca, const Creature& cb,
                      float* len) {
        const vec3 d = projectOnPlane(a - b, ca.ctrl.up_ws);
        *len = glm::length(d);
        if (*len >= 1e-6f) return d / *len;
        const float ang = float((ca.id * 2654435761u) % 6283u) * 1e-3f;
        *len = 0.0f;
        return headingDirection(ca.ctrl, ca.id < cb.id ? ang : ang + kPi);
    }

    // The margin kept between two body discs (their largest radii already bound the
    // ellipsoids): a tenth of their radii.
    static float margin(float core_a, float core_b) { return 0.1f * (core_a + core_b); }

    // How far beyond the bounds the limit looks: whatever can close within a frame at top
    // speed plus the braking distance, and what a platform carries in that time.
    float horizon(const CreatureModel& m, float dt) const {
        const float vmax = m.controller.max_speed_mps;
        const float accel = std::max(1e-4f, m.controller.max_accel_mps2);
        const float carry = carry_max_mps;
        return 2.0f * (vmax * dt + vmax * vmax / (2.0f * accel)) + 2.0f * carry * dt +
               carry * carry / accel;
    }

    // The steering of creature i; also notes whether any other creature is within the
    // limit's horizon (near[i], read by limit() for the same creature in the same block).
    vec3 steering(uint32_t i, float dt) {
        const Creature& c = (*creatures)[i];
        const vec3 up = c.ctrl.up_ws;
        const Entry& a = entries[i];
        vec3 push(0.0f);
        bool any = false;
        neighbours(i, horizon(*c.model, dt), [&](uint32_t j) {
            any = true;
            const Creature& o = (*creatures)[j];
            const Entry& b = entries[j];
            const vec3 between = projectOnPlane(a.root_ws - b.root_ws, up);
            const float r = a.bound_m + b.bound_m;
            if (!(glm::dot(between, between) < r * r)) return;
            // Each kind's pairs summed (direction from j to i), then no stronger than its
            // strongest pair: smooth as discs come and go, and a centipede's sixteen
            // rings push no more than one.
            float fmax[3] = {0.0f, 0.0f, 0.0f};
            vec3 sum[3] = {vec3(0.0f), vec3(0.0f), vec3(0.0f)};
            for (uint32_t x = a.disc_begin; x < a.disc_begin + a.disc_count; ++x)
                for (uint32_t y = b.disc_begin; y < b.disc_begin + b.disc_count; ++y) {
                    const Disc& p = discs[x];
                    const Disc& q = discs[y];
                    int kind;
                    float r;
                    if (p.core_m > 0.0f && q.core_m > 0.0f) {
                        // Body on body: from a body radius away, 1 at contact, 2 at the
                        // centres.
                        kind = 2;
                        r = 2.0f * (p.core_m + q.core_m) + margin(p.core_m, q.core_m);
                    } else if (p.ring_m > 0.0f && q.ring_m > 0.0f) {
                        kind = 0;
                        r = p.ring_m + q.ring_m;
                    } else {
                        kind = 1;
                        r = p.core_m + q.core_m + p.ring_m + q.ring_m;
                    }
                    const vec3 d = projectOnPlane(p.centre_ws - q.centre_ws, up);
                    if (!(glm::dot(d, d) < r * r)) continue;
                    float len;
                    const vec3 n = apart(p.centre_ws, q.centre_ws, c, o, &len);
                    const float f = kind == 2 ? 2.0f * (1.0f - len / r) : 1.0f - len / r;
                    sum[kind] += n * f;
                    fmax[kind] = std::max(fmax[kind], f);
                }
            // Rings push as they always did; a body in legs half as much again, a body on
            // a body three times.
            constexpr float kWeight[3] = {1.0f, 1.5f, 3.0f};
            for (int k = 0; k < 3; ++k) {
                const float len = glm::length(sum[k]);
                if (len > 0.0f) push += sum[k] * (kWeight[k] * std::min(1.0f, fmax[k] / len));
            }
        });
        near[i] = any ? 1 : 0;
        return push * (gain * c.model->controller.max_speed_mps);
    }

    void limit(uint32_t i, const CreatureModel& m, const vec3& before, float heading_before_rad,
               float dt, ControllerState& s) const {
        if (!(dt > 0.0f)) return;
        const Creature& c = (*creatures)[i];
        const vec3 up = s.up_ws;
        vec3 v = projectOnPlane(s.velocity_ws, up);
        // A segmented body follows its head's path: pushed sideways or back, the head
        // bends the trail and drags the trailing segments' planted feet. Its head walks
        // only where it faces (the steering turns it, in the controller).
        bool changed_back = false;
        if (m.segment_count > 1) {
            const vec3 fwd = headingDirection(s, s.heading_rad + m.controller.preferred_angle_rad);
            const vec3 ahead = fwd * std::max(0.0f, glm::dot(v, fwd));
            changed_back = ahead != v;
            v = ahead;
        }
        const float speed = glm::length(v);
        const float accel = std::max(1e-4f, m.controller.max_accel_mps2);
        const float turn = wrapAngle(s.heading_rad - heading_before_rad);
        if (!(speed > 0.0f) && turn == 0.0f && !changed_back) return;
        const quat rot = glm::angleAxis(turn, up);
        // Linear limits: the approach along -n at most b (with the turn's share, b_turn).
        struct Limit {
            vec3 n;
            float b, b_turn;
        };
        constexpr int kMaxLimits = 32;
        std::array<Limit, kMaxLimits> lim;
        int count = 0;
        float speed_cap = speed;
        bool undo_turn = false;
        const Entry& a = entries[i];
        const float vmax = m.controller.max_speed_mps;
        if (near[i])
            neighbours(i, horizon(m, dt), [&](uint32_t j) {
                const Creature& o = (*creatures)[j];
                const Entry& b = entries[j];
                for (uint32_t x = a.disc_begin; x < a.disc_begin + a.disc_count; ++x) {
                    const Disc& p = discs[x];
                    if (!(p.core_m > 0.0f)) continue;
                    for (uint32_t y = b.disc_begin; y < b.disc_begin + b.disc_count; ++y) {
                        const Disc& q = discs[y];
                        if (!(q.core_m > 0.0f)) continue;
                        float len;
                        const vec3 n = apart(p.centre_ws, q.centre_ws, c, o, &len);
                        const float gap = len - p.core_m - q.core_m - margin(p.core_m, q.core_m);
                        const float half = 0.5f * std::max(0.0f, gap);
                        // What the platforms under the two will close of it this frame.
                        const float carried = -glm::dot(a.carry_mps - b.carry_mps, n);
                        const float allowed = std::min(half / dt, std::sqrt(2.0f * accel * half)) -
                                              std::max(0.0f, carried);
                        if (p.forward_ws != vec3(0.0f)) {
                            // A trailing segment follows the trail at the root's speed.
                            const float closing = -glm::dot(p.forward_ws, n);
                            if (closing > 0.0f && allowed < speed_cap * closing)
                                speed_cap = std::max(0.0f, allowed) / closing;
                            continue;
                        }
                        Limit l;
                        if (allowed < 0.0f && carried > 0.0f && a.carry_mps == vec3(0.0f)) {
                            // A platform carries the other in faster than braking holds:
                            // this creature, off it, steps out of the line of the carry (to
                            // the side it is on) by the miss it lacks before they would
                            // meet.
                            const vec3 u = b.carry_mps - a.carry_mps;
                            const vec3 w = c.id < o.id ? u : -u;  // one vector for both
                            const vec3 wh = safeNormalize(w, vec3(0.0f));
                            const vec3 d = n * len;
                            const vec3 lat = d - wh * glm::dot(d, wh);
                            const float miss = glm::length(lat);
                            const float reach = p.core_m + q.core_m + margin(p.core_m, q.core_m);
                            if (!(miss < reach)) continue;  // the carry passes them by
                            const vec3 side =
                                miss > 1e-6f ? lat / miss
                                             : glm::cross(up, wh) * (c.id < o.id ? 1.0f : -1.0f);
                            const float ahead =
                                std::abs(glm::dot(d, wh)) -
                                std::sqrt(std::max(0.0f, reach * reach - miss * miss));
                            const float t = std::max(dt, ahead / std::max(1e-6f, glm::length(u)));
                            // No faster than the creature can take up (the controller's
                            // velocity along the side, plus one frame's acceleration).
                            const float need = std::min(
                                {vmax, (reach - miss) / t,
                                 std::max(0.0f, glm::dot(c.ctrl.velocity_ws, side)) + accel * dt});
                            l = Limit{side, -need, -need};
                        } else {
                            // The turn carries the disc round the root.
                            const vec3 off = projectOnPlane(p.centre_ws - before, up);
                            const float turn_closing = -glm::dot(rot * off - off, n) / dt;
                            if (allowed >= speed + std::max(0.0f, turn_closing)) continue;
                            if (allowed - turn_closing < 0.0f && allowed >= 0.0f) undo_turn = true;
                            l = Limit{n, allowed, allowed - turn_closing};
                        }
                        if (count < kMaxLimits) {
                            lim[size_t(count++)] = l;
                        } else {
                            // Full: keep the tightest.
                            int loosest = 0;
                            for (int k = 1; k < kMaxLimits; ++k)
                                if (lim[size_t(k)].b > lim[size_t(loosest)].b) loosest = k;
                            if (l.b < lim[size_t(loosest)].b) lim[size_t(loosest)] = l;
                        }
                    }
                }
            });
        if (count == 0 && speed_cap >= speed) {
            if (changed_back) {
                s.velocity_ws = v;
                s.root_ws = before + v * dt;
            }
            return;
        }
        if (undo_turn) {
            s.heading_rad = heading_before_rad;
            s.yaw_rate_radps = 0.0f;
        }
        const auto bound = [&](const Limit& l) { return undo_turn ? l.b : l.b_turn; };
        // Cyclic projection onto the half-spaces (each contains zero, so the speed never
        // grows); zero if they do not agree within a few passes.
        for (int pass = 0; pass < 8; ++pass) {
            bool changed = false;
            for (int k = 0; k < count; ++k) {
                const Limit& l = lim[size_t(k)];
                const float over = -glm::dot(v, l.n) - bound(l);
                if (over > 0.0f) {
                    v += l.n * over;
                    changed = true;
                }
            }
            if (!changed) break;
        }
        // Limits that disagree: zero when zero meets them all; else (a platform carries one
        // of them in) the projection's result, at most the top speed.
        bool zero_ok = true, met = true;
        for (int k = 0; k < count; ++k) {
            zero_ok &= bound(lim[size_t(k)]) >= 0.0f;
            met &= -glm::dot(v, lim[size_t(k)].n) <= bound(lim[size_t(k)]) + 1e-6f;
        }
        if (!met && zero_ok) v = vec3(0.0f);
        if (glm::length(v) > vmax) v = safeNormalize(v, vec3(0.0f)) * vmax;
        const float len = glm::length(v);
        if (len > speed_cap) v *= speed_cap / len;
        s.velocity_ws = v;
        s.root_ws = before + v * dt;
    }
};

void limitSeparation(const SeparationSnapshot& snapshot, uint32_t index, const CreatureModel& m,
                     const vec3& before, float heading_before_rad, float dt_s, ControllerState& s) {
    snapshot.limit(index, m, before, heading_before_rad, dt_s, s);
}

struct Crowd::Impl {
    const world::GroundQuery& ground;
    CrowdSettings settings;
    CrowdTables tables;
    std::vector<Creature>& creatures = tables.creatures;
    tbb::enumerable_thread_specific<FrameScratch> scratch;
    std::vector<CreatureId> ids;
    std::vector<uint32_t> index_of;  // by id; kNone when removed
    std::unordered_map<uint64_t, std::shared_ptr<const CreatureModel>> models;
    vec3 camera_ws{0.0f};
    DebugDraw* draw = nullptr;
    MetricsAccumulator metrics;
    PlausibilityTracker plausibility;  // history and snapshot of the plausibility metrics
    StageTimes last, total;
    SeparationSnapshot separation;  // built at the start of each step
    bool separation_on = false;

    static constexpr uint32_t kNone = 0xFFFFFFFFu;

    Impl(const world::GroundQuery& g, const CrowdSettings& s) : ground(g), settings(s) {
        settings.ik_iterations = std::max(1, settings.ik_iterations);
        settings.block_size = std::max(1, settings.block_size);
        if (!std::isfinite(settings.separation_gain) || settings.separation_gain < 0.0f)
            settings.separation_gain = 0.0f;
    }

    Creature* find(CreatureId id) {
        if (id >= index_of.size() || index_of[id] == kNone) return nullptr;
        return &creatures[index_of[id]];
    }
    const Creature* find(CreatureId id) const {
        if (id >= index_of.size() || index_of[id] == kNone) return nullptr;
        return &creatures[index_of[id]];
    }

    void runBlock(size_t begin, size_t end, DebugDraw* dd) {
        MetricsBlock mb;
        std::array<uint64_t, kFrameStageCount> rays{};
        StageContext ctx;
        ctx.ground = &ground;
        ctx.settings = &settings;
        ctx.dt_s = dt;
        ctx.metrics = &mb;
        ctx.draw = dd;
        ctx.scratch = &scratch.local();
        ctx.separation = separation_on ? &separation : nullptr;
        for (size_t i = begin; i < end; ++i) {
            Creature& c = creatures[i];
            const LegArrays L = tables.legs(c);
            const float dist = glm::length(L.body[0].position_ws - camera_ws);
            setCreatureLod(c, L, selectLod(settings.lod, c.lod, dist), ground);
            c.steering_ws = separation_on ? separation.steering(uint32_t(i), dt) : vec3(0.0f);
        }
        const Block block{&tables, uint32_t(begin), uint32_t(end)};
        std::array<int64_t, kFrameStageCount> t{};
        for (size_t s = 0; s < kFrameStageCount; ++s) {
            Stopwatch w;
            ctx.rays = &rays[s];
            kFrameStages[s].run(block, ctx);
            t[s] = w.elapsedNs();
        }
        // Plausibility metrics: read each creature after its last stage.
        if (measurePlausibility())
            for (size_t i = begin; i < end; ++i)
                plausibility.measureCreature(i, creatures[i], tables.legs(creatures[i]), dt, mb);
        metrics.merge(mb);
        for (size_t s = 0; s < kFrameStageCount; ++s) {
            stage_ns[s].fetch_add(t[s], std::memory_order_relaxed);
            stage_rays[s].fetch_add(rays[s], std::memory_order_relaxed);
        }
    }

    bool measurePlausibility() const {
        return settings.quality_metrics && settings.plausibility_metrics;
    }

    float dt = 0.0f;
    // Merged once per block; on their own cache line, away from the read-mostly fields.
    alignas(64) std::array<std::atomic<int64_t>, kFrameStageCount> stage_ns{};
    std::array<std::atomic<uint64_t>, kFrameStageCount> stage_rays{};
};

Crowd::Crowd(const world::GroundQuery& ground, const CrowdSettings& settings)
    : impl_(std::make_unique<Impl>(ground, settings)) {}

Crowd::~Crowd() = default;

Result<CreatureId> Crowd::spawn(const CreatureDesc& creature, const GaitDesc& gait,
                                const SpawnDesc& at) {
    if (Status s = validateCreature(creature); !s) return Error{"creature: " + s.error()};
    if (Status s = validateGait(gait, creature.legs.size()); !s) return Error{"gait: " + s.error()};
    if (!isFinite(at.position_ws)) return Error{"spawn.position_ws: must be finite"};
    if (!std::isfinite(at.heading_rad)) return Error{"spawn.heading_rad: must be finite"};
    if (!isFinite(at.up_ws) || !(glm::length(at.up_ws) > 1e-6f))
        return Error{"spawn.up_ws: must be a finite, non-zero vector"};
    Impl& im = *impl_;
    const uint64_t key = hashCreatureDesc(creature);
    auto it = im.models.find(key);
    if (it == im.models.end()) {
        auto model = buildCreatureModel(creature);
        if (!model) return Error{"creature: " + model.error()};
        it = im.models.emplace(key, std::move(model.value())).first;
    }
    const CreatureId id = CreatureId(im.index_of.size());
    if (im.creatures.size() == im.creatures.capacity())  // grows by a quarter, as the tables
        im.creatures.reserve(im.creatures.size() + im.creatures.size() / 4 + 1);
    Creature& c = im.creatures.emplace_back();
    c.model = it->second;
    c.id = id;
    c.seed = im.settings.seed * 0x9E3779B97F4A7C15ull + uint64_t(id) * 0xD1B54A32D192ED03ull + 1;
    im.tables.append(c);
    initCreature(c, im.tables.legs(c), gait, at, im.ground);
    im.index_of.push_back(uint32_t(im.creatures.size() - 1));
    im.ids.push_back(id);
    im.plausibility.add();
    return id;
}

void Crowd::remove(CreatureId id) {
    Impl& im = *impl_;
    if (!im.find(id)) return;
    const uint32_t idx = im.index_of[id];
    const uint32_t last = uint32_t(im.creatures.size() - 1);
    im.tables.remove(idx);
    if (idx != last) {
        im.ids[idx] = im.ids[last];
        im.index_of[im.ids[idx]] = idx;
    }
    im.ids.pop_back();
    im.plausibility.remove(idx, last);
    im.index_of[id] = Impl::kNone;
}

bool Crowd::contains(CreatureId id) const { return impl_->find(id) != nullptr; }

void Crowd::setGoal(CreatureId id, const vec3& goal_ws) {
    Creature* c = impl_->find(id);
    if (!c || !isFinite(goal_ws)) return;
    c->ctrl.goal_ws = goal_ws;
    c->ctrl.mode = DriveMode::kGoal;
}

void Crowd::setPath(CreatureId id, std::span<const vec3> waypoints_ws) {
    Creature* c = impl_->find(id);
    if (!c) return;
    c->path_ws.clear();
    for (const vec3& p : waypoints_ws)
        if (isFinite(p)) c->path_ws.push_back(p);
    c->ctrl.path_index = 0;
    c->ctrl.mode = c->path_ws.empty() ? DriveMode::kStand : DriveMode::kPath;
}

void Crowd::setDesiredVelocity(CreatureId id, const vec3& velocity_ws, float heading_rad) {
    Creature* c = impl_->find(id);
    if (!c) return;
    c->ctrl.desired_velocity_ws = isFinite(velocity_ws) ? velocity_ws : vec3(0.0f);
    if (std::isfinite(heading_rad)) c->ctrl.desired_heading_rad = wrapAngle(heading_rad);
    c->ctrl.mode = DriveMode::kVelocity;
}

void Crowd::stop(CreatureId id) {
    Creature* c = impl_->find(id);
    if (!c) return;
    c->ctrl.mode = DriveMode::kStand;
    c->ctrl.desired_velocity_ws = vec3(0.0f);
}

Status Crowd::setGait(CreatureId id, const GaitDesc& gait) {
    Creature* c = impl_->find(id);
    if (!c) return Error{"setGait: unknown creature id " + std::to_string(id)};
    if (Status s = validateGait(gait, c->legCount()); !s) return Error{"gait: " + s.error()};
    changeGait(*c, impl_->tables.legs(*c), gait);
    return {};
}

void Crowd::setCamera(const vec3& camera_ws) {
    if (isFinite(camera_ws)) impl_->camera_ws = camera_ws;
}

void Crowd::setDebugDraw(DebugDraw* draw) { impl_->draw = draw; }

void Crowd::drawDebug(DebugDraw& draw, const DebugDrawOptions& options) const {
    for (const Creature& c : impl_->creatures)
        drawCreature(c, impl_->tables.legs(c), draw, options);
}

Status Crowd::setCreature(CreatureId id, const CreatureDesc& creature) {
    Impl& im = *impl_;
    Creature* c = im.find(id);
    if (!c) return Error{"setCreature: unknown creature id " + std::to_string(id)};
    if (Status s = validateCreature(creature); !s) return Error{"creature: " + s.error()};
    const uint64_t key = hashCreatureDesc(creature);
    auto it = im.models.find(key);
    if (it == im.models.end()) {
        auto model = buildCreatureModel(creature);
        if (!model) return Error{"creature: " + model.error()};
        it = im.models.emplace(key, std::move(model.value())).first;
    }
    const CreatureModel& a = *c->model;
    const CreatureModel& b = *it->second;
    bool same = a.legs.size() == b.legs.size() && a.joint_count == b.joint_count &&
                a.bone_count == b.bone_count && a.segment_count == b.segment_count &&
                a.trail_capacity == b.trail_capacity;
    for (size_t i = 0; same && i < a.legs.size(); ++i)
        same = a.legs[i].bone_count == b.legs[i].bone_count &&
               a.legs[i].joint_begin == b.legs[i].joint_begin &&
               a.legs[i].bone_begin == b.legs[i].bone_begin &&
               a.legs[i].body_segment == b.legs[i].body_segment;
    if (!same)
        return Error{
            "creature: the leg structure differs (legs, segments per leg or body "
            "segments); remove the creature and spawn it again"};
    c->model = it->second;
    return {};
}

void Crowd::setLodSettings(const LodSettings& lod) {
    LodSettings l = lod;
    auto fix = [](float v, float lo) { return std::isfinite(v) ? std::max(v, lo) : lo; };
    l.full_m = fix(l.full_m, 0.0f);
    l.reduced_m = fix(l.reduced_m, l.full_m);
    l.coarse_m = fix(l.coarse_m, l.reduced_m);
    l.hysteresis_m = fix(l.hysteresis_m, 0.0f);
    impl_->settings.lod = l;
}

void Crowd::setIkIterations(int iterations) {
    impl_->settings.ik_iterations = std::clamp(iterations, 1, 1000);
}

void Crowd::setTrajectoryTests(bool on) { impl_->settings.trajectory_tests = on; }

void Crowd::step(float dt_s) {
    Impl& im = *impl_;
    Stopwatch wall;
    im.dt = std::isfinite(dt_s) ? std::clamp(dt_s, 1e-5f, 0.1f) : 1.0f / 60.0f;
    for (auto& s : im.stage_ns) s.store(0);
    for (auto& s : im.stage_rays) s.store(0);
    // Rows of removed creatures go once they are a fifth of the tables.
    if (5 * im.tables.dead_legs > im.tables.flags.size()) im.tables.compact();
    im.separation_on = im.settings.separation_gain > 0.0f && im.creatures.size() > 1;
    if (im.separation_on) im.separation.build(im.tables, im.settings.separation_gain, im.ground);
    const size_t n = im.creatures.size();
    // Blocks of block_size creatures, smaller for small crowds so that every worker gets
    // a few blocks (results never depend on the split).
    const size_t workers = size_t(std::max(
        1, std::min(
               int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)),
               tbb::this_task_arena::max_concurrency())));
    const size_t block = std::clamp(n / (4 * workers), size_t(1), size_t(im.settings.block_size));
    if (im.measurePlausibility()) im.plausibility.prepare(im.tables);
    if (im.draw) {
        for (size_t b = 0; b < n; b += block) im.runBlock(b, std::min(n, b + block), im.draw);
    } else {
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, n, block),
            [&](const tbb::blocked_range<size_t>& r) { im.runBlock(r.begin(), r.end(), nullptr); },
            tbb::simple_partitioner());
    }
    // Plausibility between creatures, over the poses this step left (read-only).
    if (im.measurePlausibility()) im.plausibility.measureCrowd(im.tables, im.metrics);
    StageTimes l;
    for (size_t s = 0; s < kFrameStageCount; ++s) {
        l.stage_ns[s] = im.stage_ns[s].load();
        l.stage_rays[s] = im.stage_rays[s].load();
        l.rays += l.stage_rays[s];
    }
    auto sum = [&](std::initializer_list<const char*> names) {
        int64_t ns = 0;
        for (size_t s = 0; s < kFrameStageCount; ++s)
            for (const char* name : names)
                if (std::string_view(kFrameStages[s].name) == name) ns += l.stage_ns[s];
        return ns;
    };
    l.controller_ns = sum({"controller"});
    l.gait_ns = sum({"gait", "support"});
    l.planner_ns = sum({"hazards", "planner", "swing"});
    l.pelvis_ns = sum({"pelvis"});
    l.ik_ns = sum({"legs", "recovery", "ground", "metrics"});
    l.step_ns = wall.elapsedNs();
    l.steps = 1;
    im.last = l;
    StageTimes& t = im.total;
    t.controller_ns += l.controller_ns;
    t.gait_ns += l.gait_ns;
    t.planner_ns += l.planner_ns;
    t.pelvis_ns += l.pelvis_ns;
    t.ik_ns += l.ik_ns;
    t.rays += l.rays;
    t.step_ns += l.step_ns;
    t.steps += 1;
    for (size_t s = 0; s < kFrameStageCount; ++s) {
        t.stage_ns[s] += l.stage_ns[s];
        t.stage_rays[s] += l.stage_rays[s];
    }
}

size_t Crowd::size() const { return impl_->creatures.size(); }

std::span<const CreatureId> Crowd::ids() const { return impl_->ids; }

PoseView Crowd::pose(CreatureId id) const {
    PoseView v;
    const Creature* c = impl_->find(id);
    if (!c) return v;
    v.body = std::span<const BodyTransform>(impl_->tables.legs(*c).body, c->model->segment_count);
    v.leg_count = c->legCount();
    v.lod = c->lod;
    v.duty_factor = c->duty;
    v.tempo_hz = c->tempo_hz;
    v.velocity_ws = c->ctrl.velocity_ws;
    v.creature_ = c;
    v.tables_ = &impl_->tables;
    return v;
}

// --- Read-only access for exporters (glTF recording) ---
const CreatureDesc* Crowd::description(CreatureId id) const {
    const Creature* c = impl_->find(id);
    return c ? &c->model->desc : nullptr;
}
// --- end of exporter access ---

vec3 Crowd::position(CreatureId id) const {
    const Creature* c = impl_->find(id);
    return c ? impl_->tables.legs(*c).body[0].position_ws : vec3(0.0f);
}

float Crowd::heading(CreatureId id) const {
    const Creature* c = impl_->find(id);
    return c ? c->ctrl.heading_rad : 0.0f;
}

uint64_t Crowd::stepsTaken(CreatureId id) const {
    const Creature* c = impl_->find(id);
    return c ? c->steps : 0;
}

bool Crowd::walkTarget(CreatureId id, vec3* target_ws) const {
    const Creature* c = impl_->find(id);
    if (!c || !target_ws) return false;
    if (c->ctrl.mode == DriveMode::kGoal) {
        *target_ws = c->ctrl.goal_ws;
        return true;
    }
    if (c->ctrl.mode == DriveMode::kPath && !c->path_ws.empty()) {
        *target_ws = c->path_ws.back();
        return true;
    }
    return false;
}

Metrics Crowd::metrics() const { return impl_->metrics.snapshot(); }
void Crowd::resetMetrics() { impl_->metrics.reset(); }
StageTimes Crowd::lastStageTimes() const { return impl_->last; }
StageTimes Crowd::totalStageTimes() const { return impl_->total; }

uint64_t Crowd::poseHash() const {
    const Impl& im = *impl_;
    std::vector<size_t> order(im.creatures.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return im.creatures[a].id < im.creatures[b].id; });
    Hasher h;
    for (size_t i : order) hashCreature(im.creatures[i], im.tables.legs(im.creatures[i]), h);
    return h.digest();
}

size_t Crowd::stateBytes() const {
    const Impl& im = *impl_;
    size_t b = sizeof(Impl) + im.tables.bytes() + im.ids.capacity() * sizeof(CreatureId) +
               im.index_of.capacity() * sizeof(uint32_t) + im.separation.bytes();
    for (const auto& [key, m] : im.models) b += m->bytes();
    return b + im.plausibility.bytes();
}

const CrowdSettings& Crowd::settings() const { return impl_->settings; }

}  // namespace tarsus::loco
