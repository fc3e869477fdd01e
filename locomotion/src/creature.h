#pragma once
// Internal. A creature: its immutable model (shared by every creature of the same description)
// and its per-frame state, with leg data in contiguous per-field arrays (SoA) carved
// from one allocation. The stage functions run the frame of DESIGN.md on one creature;
// Crowd calls them over blocks of creatures, stage by stage.
//
// State size of an 8-leg spider: about 3 KB (see Crowd::stateBytes()).

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "tarsus/core/debug_draw.h"
#include "tarsus/core/hash.h"
#include "tarsus/core/rng.h"
#include "tarsus/ik/chain.h"
#include "tarsus/locomotion/controller.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/locomotion/leg_ik.h"
#include "tarsus/locomotion/metrics.h"
#include "tarsus/locomotion/pelvis.h"
#include "tarsus/locomotion/planner.h"

namespace tarsus::loco {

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
    uint32_t bone_begin = 0;                    ///< first bone in the model's bone arrays
    uint32_t bone_count = 0;                    ///< 2..6
    uint32_t joint_begin = 0;  ///< first joint in the joint arrays (bone_begin + leg index)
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

/// Leg state flags.
enum LegFlag : uint8_t {
    kLegSwing = 1,          ///< swinging (else planted)
    kLegPlantedMoving = 2,  ///< planted on a moving geometry (planted_ls is authoritative)
    kLegTargetMoving = 4,   ///< swing target on a moving geometry (target_ls authoritative)
    kLegLiftRequest = 8,    ///< the gait asked for a lift-off this frame
    kLegHeld = 16,          ///< lift-off delayed for static support
    kLegIkConverged = 32,   ///< last solve within tolerance (allows skipping)
    /// The constrained solve stalled lately: the limits are retried every 8th frame, then
    /// (while the retries keep stalling) every 16th, 32nd and 64th frame.
    kLegLimitsStalled = 64,
    /// A joint of the planted leg is inside the ground and cannot be lifted out with the
    /// foot where it is: the leg asks to step early.
    kLegBlocked = 128,
};

/// Per-leg data of one creature, one array per field (SoA), carved from one block.
struct LegArrays {
    uint8_t* flags = nullptr;
    uint8_t* stall_level = nullptr;   ///< 0..3: limits retried every (8 << level) frames
    float* offset_from = nullptr;     ///< gait phase offset before a change, [0, 1)
    float* offset_to = nullptr;       ///< gait phase offset after it, [0, 1)
    float* stance_cycles = nullptr;   ///< cycles since touch-down
    float* swing_progress = nullptr;  ///< [0, 1]
    float* swing_cycles = nullptr;    ///< swing duration in cycles
    float* retry_cycles = nullptr;    ///< wait before retrying a failed plan, in cycles
    /// Height along up of the ground under the leg's first interior joint plus that
    /// joint's clearance, from the last ground-aware solve (-1e30: unknown). The pelvis
    /// keeps the hip at least this high. unit: meter
    float* hip_floor_m = nullptr;
    uint32_t* planted_geom = nullptr;
    uint32_t* target_geom = nullptr;
    vec3* planted_ws = nullptr;      ///< planted foot (stance). unit: meter
    vec3* planted_ls = nullptr;      ///< planted foot in its moving geometry's frame
    vec3* target_ls = nullptr;       ///< swing target in its moving geometry's frame
    SwingCurve* curve = nullptr;     ///< current swing trajectory
    vec3* ik_target_ws = nullptr;    ///< this frame's IK target. unit: meter
    vec3* prev_hip_ws = nullptr;     ///< last solved hip. unit: meter
    vec3* prev_target_ws = nullptr;  ///< last solved target. unit: meter
    vec3* joints_ws = nullptr;       ///< every joint (model joint_begin offsets)
    quat* frames_ws = nullptr;       ///< every bone frame (model bone_begin offsets)
    BodyTransform* body = nullptr;   ///< one per body segment
    vec3* trail_ws = nullptr;        ///< past front-segment positions (ring)
    vec3* trail_up_ws = nullptr;     ///< their body up
    /// Hip at the last stance solve that kept every joint out of the ground (x = 1e30:
    /// none this stance). unit: meter
    vec3* clear_hip_ws = nullptr;
    /// Where the body must hold this planted leg's hip (x = 1e30: free): set when a joint
    /// pressed against the ground has no room left to rise (the sub-chains on both sides
    /// of it straight), or the leg is blocked. unit: meter
    vec3* pin_hip_ws = nullptr;
    size_t bytes = 0;
    std::unique_ptr<std::byte[]> storage;

    void allocate(const CreatureModel& m);
};

struct Creature {
    std::shared_ptr<const CreatureModel> model;
    CreatureId id = kNoCreature;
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
    uint64_t seed = 1;  ///< this creature's random choices derive from it
    uint32_t trail_head = 0, trail_count = 0;
    vec3 steering_ws{0.0f};
    AvoidanceState avoid;
    uint64_t steps = 0, failures = 0;
    LegArrays legs;

    size_t legCount() const { return model->legs.size(); }
    ik::ChainView chain(size_t leg) const;
};

/// Everything a stage needs besides the creature.
struct StageContext {
    const world::GroundQuery* ground = nullptr;
    const CrowdSettings* settings = nullptr;
    float dt_s = 0.0f;
    MetricsBlock* metrics = nullptr;
    uint64_t* rays = nullptr;
    DebugDraw* draw = nullptr;  ///< null unless debug drawing is on (serial steps only)
};

/// Places a new creature standing at rest. `c.model`, `c.id` and `c.seed` must be set.
void initCreature(Creature& c, const GaitDesc& gait, const SpawnDesc& at,
                  const world::GroundQuery& ground);
/// Applies a new level of detail; leaving off-screen re-plants every foot at rest.
void setCreatureLod(Creature& c, LodLevel level, const world::GroundQuery& ground);
/// Starts a blended change to a new (validated) gait.
void changeGait(Creature& c, const GaitDesc& gait);

void stageController(Creature& c, const StageContext& ctx);
void stageGait(Creature& c, const StageContext& ctx);
void stagePlanner(Creature& c, const StageContext& ctx);
void stagePelvis(Creature& c, const StageContext& ctx);
void stageIk(Creature& c, const StageContext& ctx);

/// Debug geometry of one creature's current state.
void drawCreature(const Creature& c, DebugDraw& draw, const DebugDrawOptions& options = {});
/// Adds the creature's pose to a hash.
void hashCreature(const Creature& c, Hasher& h);

}  // namespace tarsus::loco
