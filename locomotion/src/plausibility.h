#pragma once
// Plausibility measures: what an animator sees that foot precision alone hides. Plain
// functions over plain data (joints, bone frames, constraints, radii, body transforms),
// so that each one is tested alone and called from any frame layout; plausibility_tracker
// feeds them from the crowd's frame and accumulates the results into MetricsBlock.
//
// - Joint limits: how far each bone's local rotation lies outside the ik::JointConstraint
//   the solver uses, in its parent bone's frame (the leg frame for the first bone). The
//   bone's direction comes from the joints (what is drawn), its twist from its frame.
// - Leg-leg contacts: the legs' segments as capsules of their radii; two segments of
//   different legs closer than the sum of their radii touch. Pairs that already touch in
//   the rest pose (neighbouring coxae at the body) count only what they go deeper.
// - Foot order: neighbouring legs of one side whose feet swap order along the body.
// - Body kinematics: tilt rate, vertical acceleration and one-frame height jumps from the
//   front body segment's pose, frame to frame.
// - Crowd interpenetration: body ellipsoids of two creatures overlapping (Perram and
//   Wertheim's contact function, J. Comput. Phys. 58, 1985), a joint inside another
//   creature's body, feet of two creatures touching.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "tarsus/core/math.h"
#include "tarsus/ik/chain.h"

namespace tarsus::loco::plaus {

/// How far a local rotation lies outside a constraint. unit: radian, >= 0 (0 inside)
struct JointExcess {
    /// Bone direction: the angle to the nearest allowed direction (off a hinge's plane or
    /// beyond its range, outside a cone), as ik::constrainDirection projects it.
    float swing_rad = 0.0f;
    /// Twist about the bone beyond [twist_min_rad, twist_max_rad], the shorter way around
    /// the circle (never for hinges, which have no twist freedom, as ik::satisfies).
    float twist_rad = 0.0f;
};

/// The kinds the report counts apart.
enum class LimitKind : uint8_t {
    kCone,   ///< a cone or elliptical cone's direction limit
    kTwist,  ///< a twist limit (cones and free joints)
    kHinge,  ///< a hinge's plane and range
};
inline constexpr int kLimitKinds = 3;

/// The crowd's plausibility metrics are sampled (PlausibilityTracker): each leg's joint
/// limits every kLimitStride-th frame (staggered by leg and creature), each creature's leg
/// contacts and foot order every kContactStride-th (staggered by creature), so that they
/// cost a tenth of a spider-step at most with the quality metrics.
inline constexpr uint32_t kLimitStride = 4;
inline constexpr uint32_t kContactStride = 8;

/// Excess of `local_ls` (conj(parent) * frame) over `c`: the angle to the nearest allowed
/// direction, and the twist beyond its range, each on its own (ik::satisfies compares the
/// in-plane and out-of-plane angles of a hinge and a twist range's ends without wrapping).
JointExcess jointExcess(const ik::JointConstraint& c, const quat& local_ls);

/// A constraint with what a quick test of it needs, computed once per model: a bone
/// within `tolerance_rad` of its limits passes with a few products, no trigonometry.
struct LimitCheck {
    ik::JointConstraint c;
    float tolerance_rad = 0.0f;
    /// Cones: dot(dir, axis) at or above this is inside (an elliptical cone's smaller
    /// half-angle). Hinges: |dot(dir, axis)| at most this is on the plane.
    float cos_inside = -2.0f;
    /// Hinges: the range's middle direction and the cosine of its half width (with the
    /// tolerance): dot(in-plane dir, mid) at or above it is within the range.
    vec3 mid_ps{0.0f, 1.0f, 0.0f};
    float cos_range = -2.0f;
    bool twist = false;                   ///< has a twist limit
    float sin_lo = -1.0f, sin_hi = 1.0f;  ///< sin of half the twist limits (tolerance added)
};

/// The quick test of `c`, passing a bone within `tolerance_rad` of its limits.
LimitCheck makeLimitCheck(const ik::JointConstraint& c, float tolerance_rad);

/// The joint-limit excess of every bone of one leg after its solve. Bone k's direction is
/// joints_ws[k] → joints_ws[k+1]; its frame is frames_ws[k], turned onto that direction
/// (the shortest arc, keeping its twist) when it lags the joints (a pose whose joints were
/// moved after the last frame update is measured as drawn). A direction or twist that
/// passes its check's quick test reads 0 (it is within about the tolerance); the others get
/// jointExcess's. Sizes:
/// N+1 joints, N frames, N checks, N outputs; mismatched sizes write nothing.
void legJointExcess(std::span<const vec3> joints_ws, std::span<const quat> frames_ws,
                    const quat& root_frame_ws, std::span<const LimitCheck> checks,
                    std::span<JointExcess> out);

/// Closest distance between segments [a0, a1] and [b0, b1] (either may be a point). unit: m
float segmentDistance(const vec3& a0, const vec3& a1, const vec3& b0, const vec3& b1);

/// One leg's bones within the creature-wide joint and bone arrays.
struct LegSpan {
    uint32_t joint_begin = 0;  ///< first joint (the hip); the leg has bone_count + 1 joints
    uint32_t bone_begin = 0;   ///< first bone in the radii array
    uint32_t bone_count = 0;
};

/// Pairs of bones of different legs, with their depth in the rest pose.
struct BonePair {
    uint32_t bone_a = 0, bone_b = 0;  ///< creature-wide bone indices, a in an earlier leg
    uint32_t leg_a = 0, leg_b = 0;    ///< their legs
    float rest_depth_m = 0.0f;        ///< (r_a + r_b) - distance at rest, if > 0; else 0
};

/// Every pair of bones of different legs, with its rest depth from the rest joints (all
/// joints of the creature, same layout as `legs`). Writes at most out.size(); returns the
/// number of pairs (so a first call with an empty span sizes the array).
size_t bonePairs(std::span<const vec3> rest_joints, std::span<const LegSpan> legs,
                 std::span<const float> radii_m, std::span<BonePair> out);

struct LegContacts {
    uint32_t pairs = 0;     ///< bone pairs deeper than their rest depth plus the tolerance
    float depth_max_m = 0;  ///< deepest such pair, less its rest depth. unit: meter
};

/// A contact is (r_a + r_b) - distance - rest_depth > kLegContactTolerance * (r_a + r_b):
/// one percent of the two radii, so that capsules merely grazing in float do not count.
inline constexpr float kLegContactTolerance = 0.01f;

/// Leg-leg contacts of one creature's pose: `joints_ws` all its joints, `legs` its legs,
/// `radii_m` every bone's radius, `pairs` from bonePairs. Legs whose bounding boxes
/// (joints widened by their largest radius) are apart are skipped.
LegContacts legLegContacts(std::span<const vec3> joints_ws, std::span<const LegSpan> legs,
                           std::span<const float> radii_m, std::span<const BonePair> pairs);

/// Two legs of one side that are neighbours along the body at rest, `front` ahead.
struct FootPair {
    uint32_t front = 0, back = 0;  ///< leg indices
    float tolerance_m = 0.0f;      ///< how far behind `back` `front`'s foot may be. unit: m
};

/// A swap needs the front foot this fraction of the pair's mean reach behind the back
/// foot along the body's forward axis (feet side by side, or a step's overlap, are not
/// swaps).
inline constexpr float kFootOrderTolerance = 0.05f;

struct FootOrder {
    uint32_t swaps = 0;       ///< pairs whose order is swapped beyond their tolerance
    float swap_max_m = 0.0f;  ///< largest distance of a front foot behind its back foot,
                              ///< less the tolerance. unit: meter
};

/// Foot order of one pose: `feet_ws[leg]` each leg's foot, `forward_ws[leg]` the unit
/// forward axis of the body segment carrying it.
FootOrder footOrder(std::span<const vec3> feet_ws, std::span<const vec3> forward_ws,
                    std::span<const FootPair> pairs);

/// Frame-to-frame body history of one creature.
struct BodyHistory {
    vec3 up_ws{0.0f};        ///< body up last frame
    float height_m[2] = {};  ///< height along the creature's up, last frame and the one before
    uint8_t frames = 0;      ///< frames recorded (0..2)
};

struct BodyKinematics {
    bool has_rate = false;             ///< tilt_rate and height_jump are set (a previous frame)
    bool has_accel = false;            ///< vertical_accel is set (two previous frames)
    float tilt_rate_radps = 0.0f;      ///< angle the body's up turned this frame / dt. unit: rad/s
    float height_jump_m = 0.0f;        ///< |height change| this frame. unit: meter
    float vertical_accel_mps2 = 0.0f;  ///< |second difference of the height| / dt². unit: m/s²
};

/// Advances `h` by one frame of the front segment's pose and returns what it moved.
BodyKinematics bodyKinematics(BodyHistory& h, const vec3& position_ws, const quat& orientation_ws,
                              const vec3& up_ws, float dt_s);

/// An ellipsoid in world space (a body part).
struct Ellipsoid {
    vec3 center_ws{0.0f};
    quat orientation_ws{1.0f, 0.0f, 0.0f, 0.0f};  ///< part axes → world
    vec3 radii_m{0.1f};                           ///< half-extents. unit: meter, > 0
};

/// The ellipsoid's level at `p_ws`: |diag(1/radii) R^T (p - c)|; < 1 inside.
float ellipsoidLevel(const Ellipsoid& e, const vec3& p_ws);

/// Perram and Wertheim's contact scale: the factor by which both ellipsoids, scaled about
/// their centres, would just touch (< 1: they overlap; for spheres distance / (r1 + r2)).
/// Golden-section search of the concave contact function over [0, 1], to 1e-4.
float ellipsoidContactScale(const Ellipsoid& a, const Ellipsoid& b);

/// A depth from a contact scale s or level s (< 1) at centre distance d: d (1/s - 1), the
/// exact overlap of two spheres and the radial depth of a point (s is taken >= 1e-3).
/// unit: meter
float depthFromScale(float scale, float distance_m);

/// What the crowd measures of one creature against another.
struct BodyPose {
    std::span<const Ellipsoid> parts;     ///< body parts, world space
    std::span<const vec3> joints_ws;      ///< every leg joint (empty: legs not measured)
    std::span<const vec3> feet_ws;        ///< every foot (empty: not measured)
    std::span<const float> foot_radii_m;  ///< each foot's last segment radius
};

struct CreatureContacts {
    bool body_overlap = false;   ///< a body part of one overlaps one of the other
    float body_depth_m = 0.0f;   ///< deepest such overlap (depthFromScale). unit: meter
    uint32_t joints_inside = 0;  ///< joints of either inside a body part of the other
    float joint_depth_m = 0.0f;  ///< deepest of them, radially. unit: meter
    bool feet_touch = false;     ///< two feet closer than the sum of their radii
};

/// Body-body, joint-body and foot-foot contacts between two creatures.
CreatureContacts creatureContacts(const BodyPose& a, const BodyPose& b);

/// The crowd pass's broad phase: spheres (centre, radius; unit: meter) sorted into a uniform
/// grid of cells twice the largest finite radius wide, so that two overlapping spheres sit in
/// the same or neighbouring cells. The pairs come cell by cell: each occupied cell pairs its
/// own spheres and those of the 13 neighbours after it (dx, dy, dz lexicographically above
/// zero), so that every pair of neighbouring cells is met once, and any split of the cells
/// into ranges (blocks of a parallel loop) meets every pair once.
class SphereGrid {
public:
    /// Sorts `spheres` into cells; they must stay alive and unchanged while pairs() runs.
    void build(std::span<const vec4> spheres);
    size_t cellCount() const { return runs_.size(); }
    /// Calls f(i, j), i < j, for every pair of finite spheres whose centres are closer than
    /// the sum of their radii and the first of which (in cell order) lies in the occupied
    /// cells [begin, end). A non-finite sphere joins no pair.
    template <class F>
    void pairs(size_t begin, size_t end, F&& f) const;
    size_t bytes() const;

private:
    struct Cell {
        uint64_t key;
        uint32_t begin, end;  // range in grid_
    };
    template <class F>
    void pairIfNear(uint32_t i, uint32_t j, F& f) const;
    template <class F>
    void pairCells(const Cell& a, const Cell& b, F& f) const;
    size_t lowerBound(uint64_t key) const;

    std::span<const vec4> spheres_;
    std::vector<std::pair<uint64_t, uint32_t>> grid_;  // (cell key, sphere), sorted
    std::vector<Cell> runs_;                           // the occupied cells in key order
};

// The cell keys (plausibility.cpp): 21 bits a coordinate, x above y above z, so that sorted
// keys run along z within a row of one x and y; coordinates are clamped to a million cells
// either way, so a neighbour's key (a coordinate one more or less) is the key plus a
// constant, with no carry from one field into the next.
inline constexpr uint64_t kCellKeyX = uint64_t(1) << 42, kCellKeyY = uint64_t(1) << 21;

template <class F>
void SphereGrid::pairIfNear(uint32_t i, uint32_t j, F& f) const {
    if (j < i) std::swap(i, j);
    const vec4 bi = spheres_[i], bj = spheres_[j];  // both finite (build keeps no other)
    if (!(glm::length(vec3(bi) - vec3(bj)) < bi.w + bj.w)) return;
    f(i, j);
}

template <class F>
void SphereGrid::pairCells(const Cell& a, const Cell& b, F& f) const {
    for (uint32_t g = a.begin; g < a.end; ++g)
        for (uint32_t h = b.begin; h < b.end; ++h) pairIfNear(grid_[g].second, grid_[h].second, f);
}

template <class F>
void SphereGrid::pairs(size_t begin, size_t end, F&& f) const {
    // The neighbours after a cell: the next cell along z, and three cells along z in each of
    // the rows (dx, dy) = (0, 1), (1, -1), (1, 0), (1, 1). A row's three cells are one range
    // of keys, starting at the cell's key plus a constant: as the cells go up, each row's
    // cursor in runs_ only moves forward (a search only at the range's start).
    constexpr uint64_t kRowStart[4] = {kCellKeyY - 1, kCellKeyX - kCellKeyY - 1, kCellKeyX - 1,
                                       kCellKeyX + kCellKeyY - 1};
    const size_t nr = runs_.size();
    end = std::min(end, nr);
    if (begin >= end) return;
    size_t cursor[4];
    for (int w = 0; w < 4; ++w) cursor[w] = lowerBound(runs_[begin].key + kRowStart[w]);
    for (size_t k = begin; k < end; ++k) {
        const Cell& run = runs_[k];
        for (uint32_t g = run.begin; g < run.end; ++g)
            for (uint32_t h = g + 1; h < run.end; ++h)
                pairIfNear(grid_[g].second, grid_[h].second, f);
        if (k + 1 < nr && runs_[k + 1].key == run.key + 1) pairCells(run, runs_[k + 1], f);
        for (int w = 0; w < 4; ++w) {
            const uint64_t lo = run.key + kRowStart[w];
            size_t& c = cursor[w];
            while (c < nr && runs_[c].key < lo) ++c;
            for (size_t m = c; m < nr && runs_[m].key <= lo + 2; ++m) pairCells(run, runs_[m], f);
        }
    }
}

}  // namespace tarsus::loco::plaus
