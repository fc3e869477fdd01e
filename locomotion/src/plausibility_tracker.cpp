#include "plausibility_tracker.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "frame.h"

namespace tarsus::loco {
namespace {

using plaus::kContactStride;
using plaus::kLimitStride;
// Stuck: a window of this much creature time in which the body moved less than this
// fraction of what its top speed allows. unit: second
constexpr float kStuckWindow_s = 0.5f;
constexpr float kStuckFraction = 0.1f;
constexpr double kG = 9.80665;
// Body parts and legs of one creature the crowd pass looks at (the rest are ignored).
// Scratch for one creature's pose: as many body parts and feet as a creature may have.
constexpr size_t kMax = std::max(kMaxLegsPerCreature, kMaxBodyParts);

uint64_t fixedPoint(double v, double unit) {
    if (!(v > 0.0)) return 0;
    return uint64_t(std::min(v / unit, 1e18));
}

float planar(const vec3& v, const vec3& up) { return glm::length(projectOnPlane(v, up)); }

}  // namespace

struct PlausibilityTracker::Tables {
    std::vector<plaus::LimitCheck> checks;  ///< every bone's constraint, with its quick test
    std::vector<plaus::LegSpan> legs;
    std::vector<plaus::BonePair> pairs;
    std::vector<plaus::FootPair> feet;
    float body_radius_m = 0.0f;  ///< largest part extent from its segment's origin
};

namespace {

// What identifies a task: the mode, the goal (kGoal), the path's size and ends (setPath
// copies a new path), as raw bytes compared whole (a task changes when any byte does),
// which costs less than hashing them every frame.
struct TaskKey {
    unsigned char bytes[64] = {};
    size_t size = 0;
    template <class T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>, "plain data only");
        std::memcpy(bytes + size, &v, sizeof(T));
        size += sizeof(T);
    }
    bool operator==(const TaskKey& o) const {
        return size == o.size && std::memcmp(bytes, o.bytes, size) == 0;
    }
};
static_assert(sizeof(DriveMode) + sizeof(vec3) * 3 + sizeof(size_t) <= sizeof(TaskKey::bytes));

}  // namespace

struct PlausibilityTracker::History {
    const CreatureModel* model = nullptr;
    const Tables* tables = nullptr;
    plaus::BodyHistory body;
    // Progress of the current task (a goal or a path).
    bool task = false, reached = false;
    DriveMode task_mode = DriveMode::kGoal;
    TaskKey task_key;
    float start_m = 0.0f, last_m = 0.0f, allowed_m = 0.0f;
    vec3 window_start_ws{0.0f};
    float window_s = 0.0f;
};

// Two creatures' poses for creatureContacts (56 kB each at the largest creature), kept
// per thread across frames: filling them costs what a pair uses, building them would cost
// every slot.
struct PlausibilityTracker::CrowdScratch {
    struct Pose {
        plaus::Ellipsoid parts[kMax];
        vec3 feet[kMax];
        float radii[kMax];
    };
    tbb::enumerable_thread_specific<std::pair<Pose, Pose>> per_thread;
};

PlausibilityTracker::PlausibilityTracker() : scratch_(std::make_unique<CrowdScratch>()) {}
PlausibilityTracker::~PlausibilityTracker() = default;

void PlausibilityTracker::add() {
    history_.emplace_back();
    bounds_.emplace_back(0.0f);
}

void PlausibilityTracker::remove(size_t index, size_t last) {
    if (last >= history_.size()) return;
    if (index != last) {
        history_[index] = history_[last];
        bounds_[index] = bounds_[last];
    }
    history_.pop_back();
    bounds_.pop_back();
}

namespace {

std::unique_ptr<PlausibilityTracker::Tables> buildTables(const CreatureModel& m) {
    auto t = std::make_unique<PlausibilityTracker::Tables>();
    for (const ik::JointConstraint& c : m.constraints)
        t->checks.push_back(plaus::makeLimitCheck(c, float(kLimitToleranceDeg * kPi / 180.0)));
    for (const LegModel& l : m.legs) t->legs.push_back({l.joint_begin, l.bone_begin, l.bone_count});
    t->pairs.resize(plaus::bonePairs(m.rest_joints_bs, t->legs, m.radii_m, {}));
    plaus::bonePairs(m.rest_joints_bs, t->legs, m.radii_m, t->pairs);
    // Neighbours of one side along the body at rest: rest feet ordered by their position
    // along the body (a segment k sits k spacings behind the front one).
    for (const float side : {-1.0f, 1.0f}) {
        std::vector<std::pair<float, uint32_t>> order;
        for (uint32_t i = 0; i < m.legs.size(); ++i)
            if (m.legs[i].side == side)
                order.push_back({m.legs[i].rest_foot_bs.z -
                                     float(m.legs[i].body_segment) * m.desc.body.segment_spacing_m,
                                 i});
        std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
            return a.first > b.first || (a.first == b.first && a.second < b.second);
        });
        for (size_t k = 1; k < order.size(); ++k) {
            const LegModel& a = m.legs[order[k - 1].second];
            const LegModel& b = m.legs[order[k].second];
            t->feet.push_back({order[k - 1].second, order[k].second,
                               plaus::kFootOrderTolerance * 0.5f * (a.reach_m + b.reach_m)});
        }
    }
    for (const BodyPartDesc& p : m.desc.body.parts)
        t->body_radius_m =
            std::max(t->body_radius_m,
                     glm::length(p.center_bs) + std::max({p.radii_m.x, p.radii_m.y, p.radii_m.z}));
    return t;
}

}  // namespace

void PlausibilityTracker::prepare(const CrowdTables& tables) {
    const std::span<const Creature> creatures = tables.creatures;
    history_.resize(creatures.size());
    bounds_.resize(creatures.size());
    for (size_t i = 0; i < creatures.size(); ++i) {
        const CreatureModel* m = creatures[i].model.get();
        History& h = history_[i];
        if (h.model == m) continue;
        auto it = tables_.find(m);
        if (it == tables_.end()) {
            it = tables_.emplace(m, buildTables(*m)).first;
            keep_.push_back(creatures[i].model);
        }
        h.model = m;
        h.tables = it->second.get();
    }
}

void PlausibilityTracker::measureCreature(size_t index, const Creature& c, const LegArrays& L,
                                          float dt_s, MetricsBlock& mb) {
    using B = MetricsBlock;
    History& h = history_[index];
    const Tables& t = *h.tables;
    const CreatureModel& m = *c.model;
    const vec3 up = c.ctrl.up_ws;
    const uint64_t dt_us = uint64_t(std::llround(double(dt_s) * 1e6));

    // Progress, at every level of detail. The remaining distance is along the ground plane:
    // to the goal, or to the next waypoint and on along the rest of the path.
    const DriveMode mode = c.ctrl.mode;
    const bool seeking = mode == DriveMode::kGoal || mode == DriveMode::kPath;
    auto remaining = [&](DriveMode md) {
        if (md == DriveMode::kGoal) return planar(c.ctrl.goal_ws - c.ctrl.root_ws, up);
        if (c.path_ws.empty()) return 0.0f;
        const size_t k = std::min<size_t>(c.ctrl.path_index, c.path_ws.size() - 1);
        float r = planar(c.path_ws[k] - c.ctrl.root_ws, up);
        for (size_t j = k + 1; j < c.path_ws.size(); ++j)
            r += planar(c.path_ws[j] - c.path_ws[j - 1], up);
        return r;
    };
    if (seeking) {
        // The task: the goal, or the path (its size and ends; setPath copies a new one).
        TaskKey k;
        k.value(mode);
        if (mode == DriveMode::kGoal) k.value(c.ctrl.goal_ws);
        k.value(c.path_ws.size());
        if (!c.path_ws.empty()) {
            k.value(c.path_ws.front());
            k.value(c.path_ws.back());
        }
        const float left = remaining(mode);
        if (!h.task || !(k == h.task_key)) {
            h.task = true;
            h.reached = false;
            h.task_key = k;
            h.task_mode = mode;
            h.start_m = h.last_m = left;
            h.allowed_m = 0.0f;
            h.window_start_ws = c.ctrl.root_ws;
            h.window_s = 0.0f;
            ++mb.sums[B::kTasks];
        }
        if (!h.reached) {
            const float d = h.last_m - left;
            if (d >= 0.0f)
                mb.sums[B::kMadeGoodGainUm] += fixedPoint(d, 1e-6);
            else
                mb.sums[B::kMadeGoodLossUm] += fixedPoint(-d, 1e-6);
            const float vmax = m.desc.limits.max_speed_mps;
            const float allow = std::min(vmax * dt_s, std::max(0.0f, h.start_m - h.allowed_m));
            h.allowed_m += allow;
            mb.sums[B::kAllowedUm] += fixedPoint(allow, 1e-6);
            mb.sums[B::kActiveUs] += dt_us;
            h.window_s += dt_s;
            if (h.window_s >= kStuckWindow_s) {
                const float moved = planar(c.ctrl.root_ws - h.window_start_ws, up);
                if (moved < kStuckFraction * vmax * h.window_s)
                    mb.sums[B::kStuckUs] += fixedPoint(h.window_s, 1e-6);
                h.window_s = 0.0f;
                h.window_start_ws = c.ctrl.root_ws;
            }
            if (left <= m.controller.arrive_radius_m) {
                h.reached = true;
                ++mb.sums[B::kReached];
            }
        }
        h.last_m = left;
    } else if (h.task) {
        // The task ended: the controller stands once within its arrive radius.
        const float left = remaining(h.task_mode);
        if (!h.reached && left <= 1.5f * m.controller.arrive_radius_m) ++mb.sums[B::kReached];
        h.task = false;
    }

    // Body kinematics of the front segment.
    const BodyTransform& body = L.body[0];
    const plaus::BodyKinematics k =
        plaus::bodyKinematics(h.body, body.position_ws, body.orientation_ws, up, dt_s);
    if (k.has_rate) {
        ++mb.sums[B::kBodyFrames];
        const uint64_t tilt = fixedPoint(glm::degrees(double(k.tilt_rate_radps)), 1e-3);
        mb.max(B::kTiltMdegps, tilt);
        ++mb.tilt_bins[B::binOf(tilt)];
        mb.max(B::kJumpNm, fixedPoint(k.height_jump_m, 1e-9));
        mb.any_body = true;
    }
    if (k.has_accel) {
        const double g = double(k.vertical_accel_mps2) / kG;
        const uint64_t ug = fixedPoint(g, 1e-6);
        ++mb.sums[B::kAccelFrames];
        mb.max(B::kAccelUg, ug);
        ++mb.accel_bins[B::binOf(ug)];
        if (g > 1.0) ++mb.sums[B::kAccelOver1g];
        if (g > 3.0) ++mb.sums[B::kAccelOver3g];
    }

    // Bounding sphere of the body parts and every joint, for the crowd pass.
    const size_t nj = m.joint_count;
    float far2 = 0.0f;
    for (size_t j = 0; j < nj; ++j) {
        const vec3 d = L.joints_ws[j] - body.position_ws;
        far2 = std::max(far2, glm::dot(d, d));
    }
    float radius = std::max(t.body_radius_m, std::sqrt(far2));
    for (uint32_t s = 1; s < m.segment_count; ++s)
        radius = std::max(radius,
                          glm::length(L.body[s].position_ws - body.position_ws) + t.body_radius_m);
    bounds_[index] = vec4(body.position_ws, radius + 0.05f * t.body_radius_m);

    if (c.lod == LodLevel::kOffscreen) return;  // legs at rest, not solved

    // Support: planted feet.
    if (m.legs.size() >= 3) {
        size_t planted = 0;
        for (size_t i = 0; i < m.legs.size(); ++i) planted += (L.flags[i] & kLegSwing) ? 0 : 1;
        ++mb.sums[B::kSupportFrames];
        if (planted < 3) ++mb.sums[B::kFewPlanted];
    }

    // Joint limits of every leg after its final solve.
    constexpr double kTolRad = kLimitToleranceDeg * kPi / 180.0;
    constexpr double k2Rad = 2.0 * kPi / 180.0;
    for (size_t i = 0; i < m.legs.size(); ++i) {
        if ((c.frame + c.id + uint32_t(i)) % kLimitStride != 0) continue;
        const LegModel& l = m.legs[i];
        plaus::JointExcess ex[8];
        const size_t nb = std::min<size_t>(l.bone_count, 8);
        const quat root = L.body[l.body_segment].orientation_ws * l.leg_frame_bs;
        plaus::legJointExcess(
            std::span<const vec3>(L.joints_ws + l.joint_begin, nb + 1),
            std::span<const quat>(L.frames_ws + l.bone_begin, nb), root,
            std::span<const plaus::LimitCheck>(t.checks).subspan(l.bone_begin, nb),
            std::span<plaus::JointExcess>(ex, nb));
        bool violating = false, beyond = false;
        for (size_t b = 0; b < nb; ++b) {
            // A bone within its limits (both parts 0, most of them) adds nothing below.
            if (ex[b].swing_rad == 0.0f && ex[b].twist_rad == 0.0f) continue;
            const ik::ConstraintType type = m.constraints[l.bone_begin + b].type;
            const bool hinge = type == ik::ConstraintType::kHinge;
            if (ex[b].swing_rad > kTolRad) {
                ++mb.sums[hinge ? B::kLimitHinge : B::kLimitCone];
                violating = true;
            }
            if (ex[b].twist_rad > kTolRad) {
                ++mb.sums[B::kLimitTwist];
                violating = true;
            }
            if (ex[b].swing_rad > k2Rad || ex[b].twist_rad > k2Rad) {
                ++mb.sums[B::kLimitBeyond2];
                beyond = true;
            }
            mb.max(hinge ? B::kLimitHingeUdeg : B::kLimitConeUdeg,
                   fixedPoint(glm::degrees(double(ex[b].swing_rad)), 1e-6));
            mb.max(B::kLimitTwistUdeg, fixedPoint(glm::degrees(double(ex[b].twist_rad)), 1e-6));
        }
        ++mb.sums[B::kLimitLegFrames];
        if (violating) ++mb.sums[B::kLimitLegFramesViolating];
        if (beyond) ++mb.sums[B::kLimitLegFramesBeyond2];
    }

    // Leg-leg contacts and foot order, sampled.
    if ((c.frame + c.id) % kContactStride != 0) return;
    ++mb.sums[B::kContactFrames];
    const plaus::LegContacts lc =
        plaus::legLegContacts(std::span<const vec3>(L.joints_ws, nj), t.legs, m.radii_m, t.pairs);
    if (lc.pairs > 0) {
        ++mb.sums[B::kContactHit];
        mb.max(B::kContactNm, fixedPoint(lc.depth_max_m, 1e-9));
    }
    if (!t.feet.empty()) {
        vec3 feet[kMaxLegsPerCreature], forward[kMaxLegsPerCreature];
        const size_t n = m.legs.size();
        for (size_t i = 0; i < n; ++i) {
            const LegModel& l = m.legs[i];
            feet[i] = L.joints_ws[l.joint_begin + l.bone_count];
            forward[i] = L.body[l.body_segment].orientation_ws * vec3(0.0f, 0.0f, 1.0f);
        }
        const plaus::FootOrder fo = plaus::footOrder(std::span<const vec3>(feet, n),
                                                     std::span<const vec3>(forward, n), t.feet);
        if (fo.swaps > 0) {
            ++mb.sums[B::kOrderHit];
            mb.max(B::kOrderNm, fixedPoint(fo.swap_max_m, 1e-9));
        }
    }
}

void PlausibilityTracker::measureCrowd(const CrowdTables& tables, MetricsAccumulator& out) {
    const std::span<const Creature> creatures = tables.creatures;
    const size_t n = creatures.size();
    if (n < 2 || bounds_.size() != n) return;
    grid_.build(bounds_);

    using Scratch = CrowdScratch::Pose;
    auto poseOf = [&tables](const Creature& c, Scratch& s) {
        const CreatureModel& m = *c.model;
        const LegArrays L = tables.legs(c);
        size_t np = 0;
        for (const BodyPartDesc& p : m.desc.body.parts) {
            if (np == kMax) break;
            const BodyTransform& t = L.body[std::min(p.body_segment, m.segment_count - 1)];
            s.parts[np++] = {t.position_ws + t.orientation_ws * p.center_bs, t.orientation_ws,
                             p.radii_m};
        }
        plaus::BodyPose pose;
        pose.parts = std::span<const plaus::Ellipsoid>(s.parts, np);
        if (c.lod == LodLevel::kOffscreen) return pose;  // legs at rest, not solved
        const size_t nf = std::min(m.legs.size(), kMax);
        for (size_t i = 0; i < nf; ++i) {
            const LegModel& l = m.legs[i];
            s.feet[i] = L.joints_ws[l.joint_begin + l.bone_count];
            s.radii[i] = l.clearance_radius_m;
        }
        pose.joints_ws = std::span<const vec3>(L.joints_ws, m.joint_count);
        pose.feet_ws = std::span<const vec3>(s.feet, nf);
        pose.foot_radii_m = std::span<const float>(s.radii, nf);
        return pose;
    };
    auto pair = [&](const plaus::BodyPose& a, size_t j, Scratch& sb, MetricsBlock& mb) {
        using B = MetricsBlock;
        const plaus::CreatureContacts k = plaus::creatureContacts(a, poseOf(creatures[j], sb));
        if (k.body_overlap) {
            ++mb.sums[B::kBodyOverlap];
            mb.max(B::kBodyOverlapNm, fixedPoint(k.body_depth_m, 1e-9));
        }
        if (k.joints_inside > 0) {
            ++mb.sums[B::kJointInsidePairs];
            mb.sums[B::kJointsInside] += k.joints_inside;
            mb.max(B::kJointInsideNm, fixedPoint(k.joint_depth_m, 1e-9));
        }
        if (k.feet_touch) ++mb.sums[B::kFeetContact];
    };
    // Pairs whose bounding spheres overlap, measured with the lower index first (the
    // contact scale's search is not symmetric in float).
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, grid_.cellCount(), 256),
        [&](const tbb::blocked_range<size_t>& r) {
            MetricsBlock mb;
            // Named references, not a structured binding: clang before 16 (the fuzzing
            // build's) cannot capture a structured binding in a lambda.
            auto& scratch = scratch_->per_thread.local();
            CrowdScratch::Pose& sa = scratch.first;
            CrowdScratch::Pose& sb = scratch.second;
            grid_.pairs(r.begin(), r.end(),
                        [&](uint32_t i, uint32_t j) { pair(poseOf(creatures[i], sa), j, sb, mb); });
            out.merge(mb);
        },
        tbb::simple_partitioner());
}

size_t PlausibilityTracker::bytes() const {
    size_t b =
        history_.capacity() * sizeof(History) + bounds_.capacity() * sizeof(vec4) + grid_.bytes() +
        scratch_->per_thread.size() * sizeof(std::pair<CrowdScratch::Pose, CrowdScratch::Pose>);
    for (const auto& [m, t] : tables_)
        b += sizeof(Tables) + t->legs.capacity() * sizeof(plaus::LegSpan) +
             t->pairs.capacity() * sizeof(plaus::BonePair) +
             t->checks.capacity() * sizeof(plaus::LimitCheck) +
             t->feet.capacity() * sizeof(plaus::FootPair);
    return b;
}

}  // namespace tarsus::loco
