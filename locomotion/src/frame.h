#pragma once
// Internal: the data the frame runs over and the frame's stages, in order.
//
// The crowd keeps its creatures in tables (CrowdTables): one contiguous array of
// per-creature state, and one array per leg field over every leg of the crowd, creature
// after creature (structure of arrays), with the joints, bone frames, body segments and
// trail samples in arrays of their own. Models (CreatureModel) are immutable and shared by
// every creature of one description. A stage is a function over a block of creatures
// (a range of rows) and the frame's context; Crowd::step runs the stages of
// kFrameStages in order over each block. docs/architecture.md has the stage table (who
// writes what), the data layout and the recovery ladder.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "tarsus/core/debug_draw.h"
#include "tarsus/core/hash.h"
#include "tarsus/core/rng.h"
#include "tarsus/ik/chain.h"
#include "tarsus/ik/leg.h"
#include "tarsus/locomotion/controller.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/locomotion/leg_ik.h"
#include "tarsus/locomotion/metrics.h"
#include "tarsus/locomotion/pelvis.h"
#include "tarsus/locomotion/planner.h"

namespace tarsus::loco {

// ---------------------------------------------------------------------------------------
// Models

struct LegModel {
    uint32_t body_segment = 0;                  ///< body segment carrying the hip
    float side = 0.0f;                          ///< -1 left, 0 center, +1 right
    vec3 hip_bs{0.0f};                          ///< unit: meter
    vec3 rest_foot_bs{0.0f};                    ///< unit: meter
    vec3 bend_hint_bs{0.0f, 1.0f, 0.0f};        ///< unit vector
    quat leg_frame_bs{1.0f, 0.0f, 0.0f, 0.0f};  ///< leg frame → body
    float reach_m = 0.0f;                       ///< sum of segment lengths. unit: meter
    float foot_radius_m = 0.0f;                 ///< foot circle. unit: meter
    float clearance_radius_m = 0.0f;            ///< last segment's radius. unit: meter
    uint32_t bone_begin = 0;   ///< first bone of the leg within its creature's bones
    uint32_t bone_count = 0;   ///< kMinSegmentsPerLeg..kMaxSegmentsPerLeg
    uint32_t joint_begin = 0;  ///< first joint within its creature's joints (bone_begin + leg)
};

/// Everything derived once from a validated CreatureDesc.
struct CreatureModel {
    CreatureDesc desc;
    std::vector<LegModel> legs;
    std::vector<float> lengths_m;                  ///< every bone, leg after leg
    std::vector<float> radii_m;                    ///< every bone, leg after leg
    std::vector<ik::JointConstraint> constraints;  ///< every bone
    std::vector<vec3> rest_joints_bs;              ///< every joint (N+1 per leg)
    std::vector<quat> rest_frames_bs;              ///< every bone
    /// Every leg as the ik leg solver's model (validated once; legs of a shape it does not
    /// take are kGeneral and keep the general constrained FABRIK).
    std::vector<ik::LegModel> ik_legs;
    /// The legs as one batch of the leg solver, when they all have one planar shape (same
    /// bone count, hip and cone kind): solved eight at a time. Their joints and frames lie
    /// leg after leg (joint_begin = leg × (N+1)), as the batch reads them.
    std::optional<ik::LegGroup> leg_group;
    uint32_t joint_count = 0, bone_count = 0, segment_count = 1;
    float leg_span_m = 0.1f;     ///< mean horizontal hip → rest foot. unit: meter
    float turn_radius_m = 0.1f;  ///< mean horizontal body origin → rest foot. unit: meter
    /// Footprint radius for crowd separation: the farthest rest foot from its own
    /// segment's origin, across up (one segment's, whatever the body's length). unit: meter
    float radius_m = 0.1f;
    float half_length_m = 0.05f;   ///< half the front segment's length. unit: meter
    float trail_spacing_m = 0.0f;  ///< distance between trail samples. unit: meter
    uint32_t trail_capacity = 0;   ///< trail samples for the segmented body
    /// Obstacle avoidance: corridor half-width, climb height, feeler length (the probe
    /// height and feeler count are set per frame from the gait and the LOD).
    AvoidanceSettings avoidance;
    ControllerLimits controller;
    PelvisSettings pelvis;
    size_t bytes() const;
};

/// Builds a model; validates the description first (errors name the field).
Result<std::shared_ptr<const CreatureModel>> buildCreatureModel(const CreatureDesc& desc);

// ---------------------------------------------------------------------------------------
// Level of detail as a table: what each level does in each stage.

struct LodProfile {
    PlannerEffort planner;          ///< the footstep search
    int plans_per_frame = 4;        ///< lift-off plans a creature makes in one frame, >= 1
    bool planner_retry = false;     ///< a failed coarse plan retries with the reduced search
    bool legs = true;               ///< legs step, plan and are solved at all
    int feelers = 1;                ///< avoidance feelers per frame (they scan the pattern in turn)
    uint32_t feeler_period = 1;     ///< feelers cast every this many frames (staggered)
    int body_samples = 3;           ///< points under the body's axis the pelvis reads (1..3)
    int body_rays = 1;              ///< of them cast per frame (the others kept), >= 1
    uint32_t body_ray_period = 1;   ///< cast every this many frames
    bool stance_feet_plane = true;  ///< the pelvis fits the stance feet too
    /// The leg solve: the crowd's solver, or two-bone (FABRIK for other legs) instead of
    /// constrained FABRIK, with its iterations divided by ik_iteration_divisor.
    bool two_bone = false;
    int ik_iteration_divisor = 1;
    /// Legs solved every this many frames (staggered by creature); the frames between
    /// move the joints with the target, interpolated along the leg.
    uint32_t solve_period = 1;
    bool ground_contact = true;  ///< interior joints kept out of the ground
    /// A joint clear of the ground at its last probe is probed again once it has moved by
    /// this fraction of the reach (or half its clearance, or after kMaxProbeAge frames).
    /// The half-clearance rule keeps out ground up to 45° steep; this bounds how far a joint
    /// goes unseen past a wall beside it that no plan has met (near walls the plans have
    /// met, the allowance is the joint's margin over the ground: stage_ground.cpp).
    float ground_probe_travel = 0.15f;
    bool swing_recheck = true;    ///< swing targets re-checked against the world
    bool swing_path_test = true;  ///< and the rest of their arc, every 8th frame
    bool quality_probes = true;   ///< penetration probes for the quality metrics
};

/// The profile of a level (a constant table; the crowd's trajectory_tests setting is
/// applied on top of it by the planner).
const LodProfile& lodProfile(LodLevel level);

// ---------------------------------------------------------------------------------------
// Per-leg state

/// Leg state bits. Each bit says whether a field holds a value (no float sentinels).
enum LegFlag : uint32_t {
    kLegSwing = 1u << 0,          ///< swinging (else planted)
    kLegPlantedMoving = 1u << 1,  ///< planted on a moving geometry (planted_ls authoritative)
    kLegTargetMoving = 1u << 2,   ///< swing target on a moving geometry (target_ls authoritative)
    kLegLiftRequest = 1u << 3,    ///< the gait asked for a lift-off this frame
    kLegHeld = 1u << 4,           ///< lift-off delayed for static support
    kLegIkConverged = 1u << 5,    ///< last solve within tolerance (allows skipping)
    /// The constrained solve stalled lately: the limits are retried every 8th frame, then
    /// (while the retries keep stalling) every 16th, 32nd and 64th frame.
    kLegLimitsStalled = 1u << 6,
    /// A joint of the planted leg is inside the ground and cannot be lifted out with the
    /// foot where it is: the leg asks to step early.
    kLegBlocked = 1u << 7,
    kLegHasHipFloor = 1u << 8,   ///< hip_floor_m holds the last ground-aware solve's floor
    kLegHasClearHip = 1u << 9,   ///< clear_hip_ws holds this stance's last clear hip
    kLegPinned = 1u << 10,       ///< pin_hip_ws holds where the body must keep the hip
    kLegSolved = 1u << 11,       ///< prev_target_ws holds the last solve
    kLegSolveDue = 1u << 12,     ///< the legs stage solved the leg this frame
    kLegReached = 1u << 13,      ///< this frame's solve is within tolerance (solve_error_m)
    kLegWantsLift = 1u << 14,    ///< the gait stage wants the leg to lift this frame
    kLegUrgentLift = 1u << 15,   ///< ... now, without a support check (out of reach)
    kLegPlannedNow = 1u << 16,   ///< its swing was planned this frame (no re-check yet)
    kLegTriedLimits = 1u << 17,  ///< this frame's solve was the constrained one
    kLegGroundKnown = 1u << 18,  ///< probe_ws / probe_clear_m hold a probe that found it clear
};

/// Solve tolerance of a planted foot (swinging ones take ten times it). unit: meter
inline constexpr float kIkTolerance = 1e-5f;

/// Where a leg's last footstep plan met relief (FootstepPlan::relief_lo_ws): empty (lo
/// above hi) when it met none. unit: meter, world
struct ReliefBox {
    vec3 lo_ws{std::numeric_limits<float>::infinity()};
    vec3 hi_ws{-std::numeric_limits<float>::infinity()};
};

/// One creature's rows of the leg tables: a view (pointers) into CrowdTables, valid
/// until the tables grow or are compacted.
struct LegArrays {
    uint32_t* flags = nullptr;        ///< LegFlag bits
    uint8_t* stall_level = nullptr;   ///< 0..3: limits retried every (8 << level) frames
    float* offset_from = nullptr;     ///< gait phase offset before a change, [0, 1)
    float* offset_to = nullptr;       ///< gait phase offset after it, [0, 1)
    float* stance_cycles = nullptr;   ///< cycles since touch-down
    float* swing_progress = nullptr;  ///< [0, 1]
    float* swing_cycles = nullptr;    ///< swing duration in cycles
    float* retry_cycles = nullptr;    ///< wait before retrying a failed plan, in cycles
    /// Height along up of the ground under the leg's first interior joint plus that
    /// joint's clearance, from the last ground-aware solve (kLegHasHipFloor). The pelvis
    /// keeps the hip at least this high. unit: meter
    float* hip_floor_m = nullptr;
    uint32_t* planted_geom = nullptr;
    uint32_t* target_geom = nullptr;
    vec3* planted_ws = nullptr;      ///< planted foot (stance). unit: meter
    vec3* planted_ls = nullptr;      ///< planted foot in its moving geometry's frame
    vec3* target_ls = nullptr;       ///< swing target in its moving geometry's frame
    SwingCurve* curve = nullptr;     ///< current swing trajectory
    vec3* ik_target_ws = nullptr;    ///< this frame's IK target. unit: meter
    vec3* prev_target_ws = nullptr;  ///< last solved target (kLegSolved). unit: meter
    /// Hip at the last stance solve that kept every joint out of the ground
    /// (kLegHasClearHip). unit: meter
    vec3* clear_hip_ws = nullptr;
    /// Where the body must hold this planted leg's hip (kLegPinned): set when a joint
    /// pressed against the ground has no room left to rise (the sub-chains on both sides
    /// of it straight), or the leg is blocked. unit: meter
    vec3* pin_hip_ws = nullptr;
    float* solve_error_m = nullptr;  ///< foot to target after this frame's solve. unit: meter
    /// GroundQuery::staticVersion() when the swing was planned: while it holds, nothing
    /// static under the swing has changed.
    uint32_t* plan_version = nullptr;
    ik::LegState* bend = nullptr;      ///< the leg solver's bend plane (its warm start)
    RejectCounts* rejected = nullptr;  ///< the last plan's refused candidates, by reason
    ReliefBox* relief = nullptr;       ///< where the last plan met relief
    /// Per joint (joint rows; interior joints only): where it was at its last probe, how
    /// far above its floor it stood then (kLegGroundKnown; unit: meter), and how many
    /// frames ago that was.
    vec3* probe_ws = nullptr;
    float* probe_clear_m = nullptr;
    uint8_t* probe_age = nullptr;
    /// The leg chain's root frame (its body segment's orientation times the leg frame) and
    /// its bend hint's pole, both in world space: derived from the body segment's
    /// transform, and recomputed by updateBody each time it moves the body of a creature
    /// whose level of detail solves legs, so that every stage's legChain reads them
    /// instead of rebuilding them.
    quat* chain_root_ws = nullptr;
    vec3* pole_ws = nullptr;
    vec3* joints_ws = nullptr;      ///< every joint of the creature (LegModel::joint_begin)
    quat* frames_ws = nullptr;      ///< every bone frame (LegModel::bone_begin)
    BodyTransform* body = nullptr;  ///< one per body segment
    vec3* trail_ws = nullptr;       ///< past front-segment positions (ring)
    vec3* trail_up_ws = nullptr;    ///< their body up
};

// ---------------------------------------------------------------------------------------
// Per-creature state

struct Creature {
    std::shared_ptr<const CreatureModel> model;
    CreatureId id = kNoCreature;
    uint64_t seed = 1;  ///< this creature's random choices derive from it
    // Rows of this creature in the crowd-wide tables.
    uint32_t leg_begin = 0, joint_begin = 0, bone_begin = 0, segment_begin = 0, trail_begin = 0;
    ControllerState ctrl;
    std::vector<vec3> path_ws;  ///< waypoints of DriveMode::kPath
    GaitParams gait_from, gait_to;
    float gait_blend = 1.0f;  ///< [0, 1]: progress of a gait change, in cycles
    float phase = 0.0f;       ///< global cycle phase, [0, 1)
    float tempo_hz = 0.0f;
    float duty = 0.65f;
    bool walking = false;
    bool riding = false;  ///< the body was carried by a moving platform this frame
    PelvisState pelvis;
    LodLevel lod = LodLevel::kFull;
    uint32_t frame = 0;
    uint32_t trail_head = 0, trail_count = 0;
    vec3 steering_ws{0.0f};
    AvoidanceState avoid;
    /// Where the controller last found ground under the body (stage_controller.cpp);
    /// have_support says it has.
    vec3 support_ws{0.0f};
    bool have_support = false;
    // The ground under the body's axis, sampled in turn by the pelvis (stage_pelvis.cpp):
    // heights along up and normals; bit k of body_ground_valid says sample k is known.
    std::array<float, 3> body_ground_h{};
    std::array<vec3, 3> body_ground_n{};
    uint8_t body_ground_valid = 0, body_ground_next = 0;
    uint64_t steps = 0, failures = 0;
    // Derived once per frame by the gait stage, read by the later stages.
    GaitParams gait;              ///< the blended gait parameters of this frame
    float swing_tempo_hz = 1.0f;  ///< tempo swings advance at (never below tempo_min)

    size_t legCount() const { return model->legs.size(); }
};

/// Every creature of a crowd and the rows of its legs. A removed creature's place in
/// `creatures` is taken by the last one; its rows stay until compact() packs the tables
/// (the crowd does when they hold many dead rows), so that removing many creatures costs
/// one pass.
struct CrowdTables {
    std::vector<Creature> creatures;
    // One row per leg of the crowd.
    std::vector<uint32_t> flags;
    std::vector<uint8_t> stall_level;
    std::vector<float> offset_from, offset_to, stance_cycles, swing_progress, swing_cycles,
        retry_cycles, hip_floor_m, solve_error_m;
    std::vector<uint32_t> planted_geom, target_geom;
    std::vector<uint32_t> plan_version;
    std::vector<uint8_t> probe_age;
    std::vector<ik::LegState> bend;
    std::vector<RejectCounts> rejected;
    std::vector<ReliefBox> relief;
    std::vector<vec3> planted_ws, planted_ls, target_ls, ik_target_ws, prev_target_ws, clear_hip_ws,
        pin_hip_ws, pole_ws;
    std::vector<quat> chain_root_ws;
    std::vector<SwingCurve> curve;
    // One row per joint, bone, body segment and trail sample.
    std::vector<vec3> joints_ws, probe_ws;
    std::vector<float> probe_clear_m;
    std::vector<quat> frames_ws;
    std::vector<BodyTransform> body;
    std::vector<vec3> trail_ws, trail_up_ws;
    size_t dead_legs = 0;  ///< leg rows of removed creatures still in the tables

    /// Appends rows for a creature of `c.model` and sets its row offsets.
    void append(Creature& c);
    /// Removes creatures[index] (the last creature takes its place).
    void remove(size_t index);
    /// Drops the rows of removed creatures.
    void compact();
    LegArrays legs(const Creature& c);
    LegArrays legs(const Creature& c) const { return const_cast<CrowdTables*>(this)->legs(c); }
    size_t bytes() const;  ///< memory held by the tables. unit: byte
};

/// The ik chain of one leg in a creature's rows.
ik::ChainView legChain(const Creature& c, const LegArrays& L, size_t leg);
/// Recomputes every leg's chain_root_ws and pole_ws from the body segments' transforms.
void updateLegRoots(const Creature& c, const LegArrays& L);

// ---------------------------------------------------------------------------------------
// Helpers shared by the stages

inline vec3 bodyPoint(const BodyTransform& t, const vec3& p_bs) {
    return t.position_ws + t.orientation_ws * p_bs;
}
inline vec3 transformPoint(const mat4& m, const vec3& p) { return vec3(m * vec4(p, 1.0f)); }
/// Rest foot of a leg in world space for a body transform, feet spacing applied.
inline vec3 restFoot(const LegModel& l, const BodyTransform& t, float spacing) {
    const vec3 d = l.rest_foot_bs - l.hip_bs;
    return bodyPoint(t, l.hip_bs + vec3(d.x * spacing, d.y, d.z * spacing));
}
inline vec3 hipOf(const LegModel& l, const LegArrays& L) {
    return bodyPoint(L.body[l.body_segment], l.hip_bs);
}
/// Swing duration in cycles of an urgent step (a foot that must lift now).
inline float urgentSwingCycles(float duty) { return std::max(0.05f, 0.8f * (1.0f - duty)); }
/// Time left in a swing at the creature's swing tempo. unit: second
inline float swingTimeLeft(const Creature& c, const LegArrays& L, size_t i) {
    return (1.0f - L.swing_progress[i]) * L.swing_cycles[i] / c.swing_tempo_hz;
}
/// Random stream of one creature's leg in one frame (independent of stage order).
inline Rng legRng(const Creature& c, size_t leg) {
    return Rng(c.seed + uint64_t(c.frame) * 0xA24BAED4963EE407ull +
               uint64_t(leg) * 0x9FB21C651E98DF25ull);
}

// 2D coordinates in the plane perpendicular to up.
struct PlaneBasis {
    vec3 e1, e2;
    explicit PlaneBasis(const vec3& up) : e1(anyPerpendicular(up)), e2(glm::cross(up, e1)) {}
    vec2 operator()(const vec3& p) const { return vec2(glm::dot(p, e1), glm::dot(p, e2)); }
};

using Rung = RecoveryRung;

/// One leg's pose (joints and bone frames), to keep and restore between rungs.
struct LegPose {
    std::array<vec3, kMaxSegmentsPerLeg + 1> joints;
    std::array<quat, kMaxSegmentsPerLeg> frames;
    uint32_t bones = 0;
    void save(const ik::ChainView& ch);
    void restore(const ik::ChainView& ch) const;
};

/// Scratch of one worker for one block: sized once (to the largest creature), reused.
struct FrameScratch {
    std::vector<vec2> feet2;  ///< planted feet in the plane (support tests)
    std::vector<vec2> all2;
    std::vector<vec3> feet3;  ///< planted feet (pelvis plane)
    std::vector<OtherFoot> others;
    std::vector<world::Ray> rays;
    std::vector<world::RayHit> hits;
    std::vector<float> above;
    std::vector<uint32_t> first_probe;  ///< per leg: its first probe's hits in probe_hits (or ~0)
    std::vector<uint32_t> probe_mask;   ///< per leg: the interior joints probed (bit k: joint k)
    std::vector<world::RayHit> probe_hits;  ///< per probed leg, one per interior joint
    std::vector<ReliefBox> relief;          ///< where a creature's last plans met relief
    std::vector<LegArrays> views;           ///< the block's creatures' views (Block::legs)
    std::vector<LegPose> warm;           ///< each leg's pose before this frame's solve (block rows)
    std::vector<uint32_t> warm_begin;    ///< per creature of the block: its first warm start
    uint32_t warm_first = 0;             ///< the block's first creature (warm_begin[0])
    std::vector<ik::LegGoal> leg_goals;  ///< one creature's legs (batch solve)
    std::vector<ik::SolveResult> leg_results;
};

/// updateController (controller.h), the creature facing its travel with the steering
/// included when `face_steering`: a segmented body, which walks only where its head faces
/// (limitSeparation), turns its head away from another instead of sliding sideways into
/// a bent trail.
void updateController(const ControllerLimits& lim, std::span<const vec3> path,
                      const vec3& steering_ws, float dt_s, ControllerState& state,
                      bool face_steering);

/// The crowd's separation snapshot (separation.h): where every creature stood before the
/// frame and its extent (body parts, legs' reach), in a hashed uniform grid. Built before
/// the frame's parallel part, read-only during it.
struct SeparationSnapshot;

/// Clips the velocity the controller gave creature `index` this frame (and undoes its
/// turn if need be) so that none of its body parts closes more than half its gap to
/// another creature's, less what platforms carry them together, braking within the
/// acceleration limit (off a platform that carries a body in faster, it steps aside); a
/// segmented body's velocity stays along its head. Root and velocity are set again from
/// `before` (the root at the frame's start).
void limitSeparation(const SeparationSnapshot& snapshot, uint32_t index, const CreatureModel& m,
                     const vec3& before, float heading_before_rad, float dt_s, ControllerState& s);

/// Everything a stage needs besides the tables.
struct StageContext {
    const world::GroundQuery* ground = nullptr;
    const CrowdSettings* settings = nullptr;
    float dt_s = 0.0f;
    MetricsBlock* metrics = nullptr;
    uint64_t* rays = nullptr;
    DebugDraw* draw = nullptr;  ///< null unless debug drawing is on (serial steps only)
    FrameScratch* scratch = nullptr;
    /// Null without separation (one creature, or a gain of 0).
    const SeparationSnapshot* separation = nullptr;
    void countRays(uint64_t n) const {
        if (rays) *rays += n;
    }
    void count(Rung r) const {
        if (metrics) ++metrics->recovery[size_t(r)];
    }
    /// The pose rung r made is the one kept (Metrics::recovery_wins).
    void win(Rung r) const {
        if (metrics) ++metrics->recovery_wins[size_t(r)];
    }
    void failure(Creature& c) const {
        ++c.failures;
        if (metrics) ++metrics->failures;
    }
};

/// A block of creatures: rows [begin, end) of the tables, with each one's view of its rows
/// (`legs[k - begin]`, made once a frame by makeBlock: the stages read it instead of
/// rebuilding it, which cost about a hundred instructions a stage a creature).
struct Block {
    CrowdTables* tables = nullptr;
    uint32_t begin = 0, end = 0;
    const LegArrays* legs = nullptr;
    const LegArrays& legsOf(uint32_t k) const { return legs[k - begin]; }
};

/// The block of creatures [begin, end) of `t`, their views kept in `views` (resized; valid
/// while the tables neither grow nor are compacted).
Block makeBlock(CrowdTables& t, uint32_t begin, uint32_t end, std::vector<LegArrays>& views);

// ---------------------------------------------------------------------------------------
// Creatures outside the frame (body.cpp)

/// Places a new creature standing at rest. `c.model`, `c.id` and `c.seed` must be set and
/// its rows appended.
void initCreature(Creature& c, const LegArrays& L, const GaitDesc& gait, const SpawnDesc& at,
                  const world::GroundQuery& ground);
/// Applies a new level of detail; leaving off-screen re-plants every foot at rest.
void setCreatureLod(Creature& c, const LegArrays& L, LodLevel level,
                    const world::GroundQuery& ground);
/// Starts a blended change to a new (validated) gait.
void changeGait(Creature& c, const LegArrays& L, const GaitDesc& gait);
/// The front segment's transform from the controller and pelvis, and the segments behind
/// it from its trail.
void updateBody(Creature& c, const LegArrays& L, const quat& orientation);
/// The pose on the front segment's path `behind_m` behind the head (negative: ahead of
/// it, extrapolated along the current velocity).
BodyTransform trailPose(const Creature& c, const LegArrays& L, float behind_m);
/// Where body segment `segment` will be `ahead_s` from now, from the controller's
/// prediction (predictPose): the front segment moved and turned with it, a segment behind
/// it where the front segment's path will then be that segment's spacing behind the
/// head. Every stage that asks where a hip will be (at touch-down, at the end of a
/// stance) asks this one prediction.
BodyTransform predictSegment(const Creature& c, const LegArrays& L, uint32_t segment,
                             float ahead_s);
/// Leg l's hip `ahead_s` from now (predictSegment).
inline vec3 hipAhead(const Creature& c, const LegArrays& L, const LegModel& l, float ahead_s) {
    return bodyPoint(predictSegment(c, L, l.body_segment, ahead_s), l.hip_bs);
}

// ---------------------------------------------------------------------------------------
// The frame's stages, in order. Each has its own file and a test that calls it alone.

void stageController(const Block& b, const StageContext& ctx);     // stage_controller.cpp
void stageGait(const Block& b, const StageContext& ctx);           // stage_gait.cpp
void stageSupport(const Block& b, const StageContext& ctx);        // stage_support.cpp
void stageHazards(const Block& b, const StageContext& ctx);        // stage_hazards.cpp
void stagePlanner(const Block& b, const StageContext& ctx);        // stage_planner.cpp
void stageSwing(const Block& b, const StageContext& ctx);          // stage_swing.cpp
void stagePelvis(const Block& b, const StageContext& ctx);         // stage_pelvis.cpp
void stageLegs(const Block& b, const StageContext& ctx);           // stage_legs.cpp
void stageRecovery(const Block& b, const StageContext& ctx);       // stage_recovery.cpp
void stageGroundContact(const Block& b, const StageContext& ctx);  // stage_ground.cpp
void stageMetrics(const Block& b, const StageContext& ctx);        // stage_metrics.cpp
void stageDebugDraw(const Block& b, const StageContext& ctx);      // debug_draw.cpp

struct Stage {
    const char* name;
    void (*run)(const Block&, const StageContext&);
};
/// The frame: Crowd::step runs these over every block, in this order.
inline constexpr Stage kFrameStages[] = {
    {"controller", stageController}, {"gait", stageGait},       {"support", stageSupport},
    {"hazards", stageHazards},       {"planner", stagePlanner}, {"swing", stageSwing},
    {"pelvis", stagePelvis},         {"legs", stageLegs},       {"recovery", stageRecovery},
    {"ground", stageGroundContact},  {"metrics", stageMetrics}, {"debug", stageDebugDraw},
};
static_assert(std::size(kFrameStages) == kFrameStageCount);

/// Could a moving obstacle reach any part of this creature within `horizon_s`? (Bounding
/// spheres, no rays; stage_hazards.cpp.)
bool hazardNearCreature(const Creature& c, const LegArrays& L,
                        std::span<const world::MovingHazard> hazards, float horizon_s);
/// Will a moving obstacle run over planted leg i's foot or last segment before it could
/// lift out of the way? (stage_hazards.cpp; the planner asks too, after a failed plan.)
bool legThreatened(const Creature& c, const LegArrays& L, size_t i, const StageContext& ctx);

/// Plans leg i's step from `start` (footstep.cpp): the footstep request from the body
/// predicted at touch-down, mid-stance and the stance's end, at the LOD's effort; a
/// relaxed plan takes the full search without foot circles and a little more reach.
FootstepPlan planLeg(Creature& c, const LegArrays& L, size_t i, const vec3& start,
                     float swing_cycles, bool relaxed, Rng& rng, const StageContext& ctx);
/// After a failed plan for a leg about to overextend (`extension`, of its planted foot or
/// swing target, in reaches): a relaxed plan is better than a dragged foot; out of reach
/// with nowhere valid to step, the foot swings to the ground below its rest foot (or is
/// held up over it when that is forbidden). Either counts as a footstep failure. With
/// `only_clear` (a leg that could stay) the rescue step is taken only over an arc that
/// clears; otherwise the plan stays failed (an arc through a boulder put a harvestman's
/// foot 0.23 m inside it).
void rescueLeg(Creature& c, const LegArrays& L, size_t i, const vec3& start, float swing_cycles,
               float extension, FootstepPlan& p, Rng& rng, const StageContext& ctx,
               bool only_clear = false);
/// Starts leg i's swing along a plan.
void acceptPlan(const LegArrays& L, size_t i, const FootstepPlan& p, float swing_cycles,
                const world::GroundQuery& ground);

/// The solver of a creature's legs at its level of detail (stage_legs.cpp).
LegSolve primaryLegSolve(const Creature& c, const CrowdSettings& settings);
/// One leg solved within its joint limits, never giving them up: in its bend plane for
/// the planar shape (a hip, then parallel hinges; `bend` is its plane state, a fresh one
/// when null), by the general constrained FABRIK otherwise.
ik::SolveResult solveWithinLimits(const CreatureModel& m, size_t leg, const ik::FabrikSettings& fs,
                                  const ik::ChainView& ch, const vec3& target_ws,
                                  const vec3& hip_ws, ik::LegState* bend = nullptr);
/// FABRIK settings of a creature's legs at its level of detail (stage_legs.cpp).
ik::FabrikSettings legFabrikSettings(const Creature& c, const CrowdSettings& settings);

/// Height above a joint from which the ground under it is probed. unit: meter
float probeAbove(const LegModel& l);
/// Is a joint with a surface `depth_m` straight above it under an overhang (the ray cast
/// up from it meets an underside first) rather than inside solid ground? One ray.
bool underOverhang(const world::GroundQuery& g, const vec3& joint, const vec3& up, float depth_m,
                   uint64_t* rays);
/// How deep a joint `depth_m` below the surface straight above it is inside the solid:
/// the shortest way out found by four rays sideways (at most depth_m).
float depthInside(const world::GroundQuery& g, const vec3& joint, const vec3& up, float depth_m,
                  uint64_t* rays);

/// Debug geometry of one creature's current state.
void drawCreature(const Creature& c, const LegArrays& L, DebugDraw& draw,
                  const DebugDrawOptions& options = {});
/// Adds the creature's pose to a hash.
void hashCreature(const Creature& c, const LegArrays& L, Hasher& h);

}  // namespace tarsus::loco
