// The crowd's separation: the snapshot of every creature's extent taken before the
// frame's parallel part, its steering and the velocity limit after the controller.

#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "frame.h"

namespace tarsus::loco {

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
    // A grid cell's key: its three integer coordinates, 21 bits each.
    static uint64_t cellKey(int x, int y, int z) {
        auto u = [](int v) { return uint64_t(uint32_t(v + (1 << 20)) & 0x1FFFFFu); };
        return (u(x) << 42) | (u(y) << 21) | u(z);
    }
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

    void build(const CrowdTables& tables, float g, const world::GroundQuery& ground);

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
    vec3 steering(uint32_t i, float dt);

    void limit(uint32_t i, const CreatureModel& m, const vec3& before, float heading_before_rad,
               float dt, ControllerState& s) const;
};

}  // namespace tarsus::loco
