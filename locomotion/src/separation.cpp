#include "separation.h"

#include <algorithm>
#include <cmath>

namespace tarsus::loco {
void SeparationSnapshot::build(const CrowdTables& tables, float g,
                               const world::GroundQuery& ground) {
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
                segment == 0 ? vec3(0.0f)
                             : safeNormalize(projectOnPlane(t.orientation_ws * vec3(0, 0, 1), up),
                                             vec3(0.0f));
            discs.push_back(Disc{centre, core, ring, fwd});
            bound = std::max(
                bound, glm::length(projectOnPlane(centre - e.root_ws, up)) + std::max(core, ring));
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

vec3 SeparationSnapshot::steering(uint32_t i, float dt) {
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

void SeparationSnapshot::limit(uint32_t i, const CreatureModel& m, const vec3& before,
                               float heading_before_rad, float dt, ControllerState& s) const {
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
                        const vec3 side = miss > 1e-6f
                                              ? lat / miss
                                              : glm::cross(up, wh) * (c.id < o.id ? 1.0f : -1.0f);
                        const float ahead = std::abs(glm::dot(d, wh)) -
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

void limitSeparation(const SeparationSnapshot& snapshot, uint32_t index, const CreatureModel& m,
                     const vec3& before, float heading_before_rad, float dt_s, ControllerState& s) {
    snapshot.limit(index, m, before, heading_before_rad, dt_s, s);
}

}  // namespace tarsus::loco
