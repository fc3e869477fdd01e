#pragma once
// Crowd: owns creatures of any mix and runs the frame (docs/architecture.md) for all of them
// (controller → gait → footstep planner → pelvis → FABRIK legs), in parallel over
// blocks of creatures with oneTBB. Deterministic: the same seed and inputs give
// bitwise-identical poses whatever the number of worker threads.
//
// Usage:
//   world::AnalyticGround ground = world::AnalyticGround::plane();
//   loco::Crowd crowd(ground, loco::CrowdSettings{});
//   auto id = crowd.spawn(spider, tripod, {vec3(0), 0.0f, vec3(0, 1, 0)});
//   if (!id) fail(id.error());
//   crowd.setGoal(*id, vec3(20, 0, 0));
//   for (...) crowd.step(1.0f / 60.0f);
//
// The ground must outlive the crowd and must not change during step() (move obstacles
// between steps).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "tarsus/core/debug_draw.h"
#include "tarsus/core/math.h"
#include "tarsus/core/result.h"
#include "tarsus/locomotion/gait_desc.h"
#include "tarsus/locomotion/lod.h"
#include "tarsus/locomotion/metrics.h"
#include "tarsus/locomotion/morphology.h"
#include "tarsus/locomotion/planner.h"
#include "tarsus/world/ground_query.h"

namespace tarsus::loco {

struct Creature;     // internal: one creature's state (locomotion/src/frame.h)
struct CrowdTables;  // internal: every creature's rows

/// Stable creature handle; never reused within one Crowd.
using CreatureId = uint32_t;
inline constexpr CreatureId kNoCreature = 0xFFFFFFFFu;

/// Where a creature appears.
struct SpawnDesc {
    vec3 position_ws{0.0f};  ///< a point on (or near) the ground under the body. unit: meter
    /// Heading about up_ws. 0 faces the reference forward: +z projected on the plane
    /// perpendicular to up_ws (or +x when up_ws is along z); positive turns toward the
    /// body's +x, the creature's right (the side of its R legs): heading pi/2 with up +y
    /// faces +x. It is a right-handed rotation about up. unit: radian
    float heading_rad = 0.0f;
    vec3 up_ws{0.0f, 1.0f, 0.0f};  ///< the creature's own up; unit vector. default +y
};

/// Which solver the legs use (for the benchmark's feature sweep).
enum class IkSolverKind : uint8_t {
    kConstrainedFabrik,    ///< FABRIK with the joint limits of the creature file (default)
    kUnconstrainedFabrik,  ///< FABRIK with bend hint only
    kTwoBone,              ///< analytic two-bone for 2-segment legs, else unconstrained FABRIK
};

struct CrowdSettings {
    uint64_t seed = 1;       ///< seeds every creature's random choices (spawn order also counts)
    LodSettings lod;         ///< level of detail by camera distance; disabled by default
    int ik_iterations = 10;  ///< FABRIK iterations at full detail, >= 1. default 10
    bool trajectory_tests = true;  ///< test swing trajectories for clearance. default true
    IkSolverKind ik_solver = IkSolverKind::kConstrainedFabrik;  ///< default constrained FABRIK
    /// Measure stance slide, penetration and IK error. Penetration costs rays: the joints
    /// of every leg are probed every 16th frame, legs staggered (see Metrics), but for those
    /// the ground's broad phase finds nothing above. default true
    bool quality_metrics = true;
    /// With quality_metrics, also measure plausibility: joint limits, leg-leg contacts, foot
    /// order, body kinematics, support, progress, and between creatures body overlaps,
    /// joints inside other bodies and feet touching (see Metrics). default true
    bool plausibility_metrics = true;
    /// Strength of the separation steering between creatures, >= 0 (0 = off). default 1
    float separation_gain = 1.0f;
    /// Creatures per parallel block, >= 1. Results never depend on it. default 64
    int block_size = 64;
    /// Recovery ladder budgets (docs/architecture.md): after a leg's solve misses its
    /// target, at most this many of the ladder's solve rungs (unconstrained fallback, cold
    /// restart, long stance solve) run for that leg in one frame, >= 0. default 3
    int recovery_rungs_per_leg = 3;
    /// ... and at most this many for all the legs of one creature in one frame, >= 0.
    /// default 256
    int recovery_rungs_per_creature = 256;
};

/// What Crowd::drawDebug draws (the demo's toggles).
struct DebugDrawOptions {
    bool lod = true;      ///< a sphere and a label coloured by LOD level. default true
    bool support = true;  ///< support polygon of the planted feet and the fitted plane normal
    bool planned = true;  ///< chosen footprints and swing trajectories of swinging legs
};

/// A body segment's pose: body space → world space.
struct BodyTransform {
    vec3 position_ws{0.0f};  ///< origin of the segment's body space. unit: meter
    quat orientation_ws{1.0f, 0.0f, 0.0f, 0.0f};  ///< body → world rotation
};

/// One leg of a creature's pose, valid until the next step(), spawn() or remove().
struct LegPoseView {
    std::span<const vec3> joints_ws;  ///< N+1 joints, hip first, foot last. unit: meter
    std::span<const quat> frames_ws;  ///< N bone frames (ik conventions: +Y along the bone)
    quat root_frame_ws{1.0f, 0.0f, 0.0f, 0.0f};  ///< the leg frame at the hip (parent of bone 0)
    vec3 target_ws{0.0f};   ///< IK target this frame: planted foot or swing sample. unit: meter
    bool in_stance = true;  ///< foot planted (stance) or swinging
    float phase = 0.0f;     ///< leg phase in [0, 1): stance in [0, duty), swing after
    float swing_progress = 0.0f;  ///< in [0, 1] while swinging, 0 in stance
    /// Why the candidates of this leg's last footstep plan were refused, by reason (all
    /// zero before its first plan).
    RejectCounts last_plan_rejected;
    /// Local rotation of bone `bone` relative to its parent (conj(parent) * frame).
    quat localRotation(size_t bone) const;
};

/// A creature's pose, valid until the next step(), spawn() or remove().
struct PoseView {
    std::span<const BodyTransform> body;  ///< one per body segment, front first
    size_t leg_count = 0;
    LodLevel lod = LodLevel::kFull;  ///< level used in the last step
    float duty_factor = 0.0f;        ///< current duty factor in (0, 1)
    float tempo_hz = 0.0f;           ///< current cycle frequency. unit: Hz
    vec3 velocity_ws{0.0f};          ///< body velocity. unit: m/s
    LegPoseView leg(size_t i) const;

    // Internal: the creature whose legs leg() reads (null for an unknown id), and the
    // tables holding its rows.
    const Creature* creature_ = nullptr;
    const CrowdTables* tables_ = nullptr;
};

class Crowd {
public:
    Crowd(const world::GroundQuery& ground, const CrowdSettings& settings);
    ~Crowd();
    Crowd(const Crowd&) = delete;
    Crowd& operator=(const Crowd&) = delete;

    /// Validates both descriptions (errors name the field) and places the creature
    /// standing in its rest stance on the ground under `at`. A rest foot whose ground lies
    /// beyond its leg's reach (over a ledge's drop) stays at rest, in the air, and finds
    /// ground with its first step.
    Result<CreatureId> spawn(const CreatureDesc& creature, const GaitDesc& gait,
                             const SpawnDesc& at);
    /// Removes a creature; unknown ids are ignored.
    void remove(CreatureId id);
    bool contains(CreatureId id) const;

    /// Walk to a point and stop there. Unknown ids are ignored (as for every setter).
    void setGoal(CreatureId id, const vec3& goal_ws);
    /// Walk along waypoints (copied), stopping at the last one. An empty path stops.
    void setPath(CreatureId id, std::span<const vec3> waypoints_ws);
    /// Keyboard driving: velocity (projected on the creature's ground plane, clamped to
    /// its speed limit) and a heading to face (radians, as SpawnDesc::heading_rad).
    void setDesiredVelocity(CreatureId id, const vec3& velocity_ws, float heading_rad);
    /// Stand still (settles into the rest stance).
    void stop(CreatureId id);
    /// Live gait change, blended over one cycle. Errors name the field.
    Status setGait(CreatureId id, const GaitDesc& gait);
    /// Live change of a creature's description keeping its pose and planted feet: limits
    /// (speed, turn rate, slope), standing height, body shape, joint limits, rest stance.
    /// The leg structure (legs, segments per leg, body segments) must stay the same;
    /// otherwise remove and spawn again. Errors name the field.
    Status setCreature(CreatureId id, const CreatureDesc& creature);

    /// Live changes of the settings (the demo's LOD and solver sliders).
    void setLodSettings(const LodSettings& lod);
    /// FABRIK iterations at full detail, clamped to [1, 1000].
    void setIkIterations(int iterations);
    void setTrajectoryTests(bool on);

    /// Camera position for the level of detail.
    void setCamera(const vec3& camera_ws);
    /// Optional sink for debug geometry, drawn during step() for creatures at full
    /// detail (candidates, chosen footprints, trajectories, support polygon, plane).
    /// Not thread-safe itself: step() serialises calls into it. nullptr disables.
    void setDebugDraw(DebugDraw* draw);
    /// Draws the current state of every creature (support polygons, fitted planes,
    /// planned footprints and trajectories, LOD colour). Call between steps.
    void drawDebug(DebugDraw& draw, const DebugDrawOptions& options = {}) const;

    /// One frame for all creatures, in parallel. dt is clamped to (0, 0.1]. unit: second
    void step(float dt_s);

    size_t size() const;
    /// Ids in internal (dense) order.
    std::span<const CreatureId> ids() const;
    /// Pose of one creature. Precondition: contains(id).
    PoseView pose(CreatureId id) const;
    /// Pelvis (front body segment) position and heading. Precondition: contains(id).
    vec3 position(CreatureId id) const;
    float heading(CreatureId id) const;
    /// Footstep failures and steps of one creature so far.
    uint64_t stepsTaken(CreatureId id) const;

    // --- Read-only access for exporters (glTF recording) ---
    /// The description a creature walks with (as given to spawn() or setCreature()),
    /// valid until the next spawn(), remove() or setCreature(); nullptr for an unknown id.
    const CreatureDesc* description(CreatureId id) const;
    // --- end of exporter access ---
    // Read-only, for recording runs (tarsus-sim --record) and measuring progress outside.
    /// Where the creature is walking now: its goal (setGoal) or the last waypoint of its
    /// path (setPath). False when it stands (arrived, or stopped) or is driven by velocity.
    bool walkTarget(CreatureId id, vec3* target_ws) const;

    /// Quality metrics accumulated since construction (or resetMetrics()).
    Metrics metrics() const;
    void resetMetrics();
    /// Stage times and rays of the last step, and accumulated over all steps.
    StageTimes lastStageTimes() const;
    StageTimes totalStageTimes() const;

    /// Hash of every creature's final pose (body transforms, joints, leg states), in
    /// creature-id order: independent of thread count and block size.
    uint64_t poseHash() const;
    /// Simulation state memory of all creatures (per-creature state and leg arrays,
    /// shared models counted once). unit: byte
    size_t stateBytes() const;

    const CrowdSettings& settings() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tarsus::loco
