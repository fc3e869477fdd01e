#pragma once
// tarsus-sim's outputs: the JSON report (creatures, frames, seconds_simulated,
// wall_seconds, pose_hash and the quality metrics) and the pose record, a CSV with every
// body segment and joint in every frame. Both are written atomically.

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "tarsus/core/result.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/metrics.h"
#include "tarsus/world/ground_query.h"
#include "tarsus/world/triangle_mesh.h"

namespace tarsus::sim {

/// One point of a run's timeline (tarsus-sim --sample-every).
struct SimSample {
    double t_s = 0.0;        ///< simulated time. unit: second
    double wall_s = 0.0;     ///< wall time since the stepping loop started. unit: second
    int64_t rss_kb = -1;     ///< resident set size then (-1: unknown). unit: KiB
    size_t lost = 0;         ///< creatures lost then (see countLostCreatures)
    uint64_t nan_count = 0;  ///< metrics.nan_count so far
};

/// Creatures that are lost: a body position or joint that is not finite, a body more
/// than 1 m outside the terrain's bounds sideways or below them or more than 100 m above
/// them, or sunk: every foot inside the terrain by more than a tenth of the creature's
/// extent (an odd number of terrain surfaces straight above that point, and no terrain
/// surface just below it). A body dipping into a bump, or standing in a crevasse with its
/// centre inside a steep wall, keeps its feet on the surface and is not lost; nor is one
/// standing under an overhang or a roof of the terrain; obstacles above (a bridge, a crate
/// held up) do not count. The world's up is +y (loaders convert).
size_t countLostCreatures(const loco::Crowd& crowd, const world::GroundQuery& ground,
                          const world::Bounds& terrain_bounds, uint32_t terrain_geometry_id);

/// Why a creature counts as lost (see countLostCreatures).
enum class LostReason : uint8_t {
    kNotFinite,  ///< a body position or joint is NaN or infinite
    kOutside,    ///< the body is outside the terrain's bounds (sideways, below, far above)
    kSunk,       ///< every foot is inside the terrain
};
const char* lostReasonName(LostReason reason);  ///< "not_finite", "outside", "sunk"

/// One lost creature: which, why, and where its body is.
struct LostCreature {
    loco::CreatureId id{};
    LostReason reason = LostReason::kOutside;
    vec3 position_ws{0.0f};  ///< front body segment (may be non-finite). unit: m
};

/// The lost creatures themselves, in the crowd's order; countLostCreatures is its size.
std::vector<LostCreature> findLostCreatures(const loco::Crowd& crowd,
                                            const world::GroundQuery& ground,
                                            const world::Bounds& terrain_bounds,
                                            uint32_t terrain_geometry_id);

struct SimReport {
    std::string scene;               ///< scene name (or "command line")
    size_t creatures = 0;            ///< creatures simulated
    uint64_t frames = 0;             ///< crowd steps taken
    double seconds_simulated = 0.0;  ///< frames × dt. unit: second
    double wall_seconds = 0.0;       ///< wall time of the stepping loop. unit: second
    uint64_t pose_hash = 0;  ///< Crowd::poseHash() after the last frame; written as 16 hex digits
    double dt_s = 0.0;       ///< time step. unit: second
    int threads = 0;         ///< worker threads allowed
    uint64_t seed = 0;       ///< crowd seed
    loco::Metrics metrics;   ///< quality metrics over the whole run
    loco::StageTimes stage_times;     ///< summed over the run (CPU time per stage, rays)
    std::vector<SimSample> timeline;  ///< samples over the run, the last at its end
    int64_t peak_rss_kb = -1;         ///< peak resident set size of the process. unit: KiB
    /// The creatures lost at the end (findLostCreatures), with the creature each one is
    /// (its spawn's creature name or file; may be empty).
    struct Lost {
        LostCreature creature;
        std::string name;
    };
    std::vector<Lost> lost;
};

/// The report as pretty JSON (final newline). Keys: scene, creatures, frames,
/// seconds_simulated, wall_seconds, pose_hash, dt_s, threads, seed, metrics{...},
/// stages{controller_ms, gait_ms, planner_ms, pelvis_ms, ik_ms, step_ms, rays},
/// lost_count (creatures lost at the end), lost[{id, creature, reason, position}] (the
/// first 100 of them; a non-finite position is written as null), peak_rss_kb and
/// timeline[{t_s, wall_s, rss_kb, lost, nan_count}].
std::string reportToJson(const SimReport& report);
/// Writes reportToJson atomically.
Status writeReport(const SimReport& report, const std::string& path);

/// Records the whole pose of every creature in every frame into a CSV (see
/// docs/file-formats.md, "Record"), with which every metric can be recomputed:
///   frame,time_s,creature,name,row,leg,joint,x,y,z,qw,qx,qy,qz,phase,stance,goal_x,goal_y,goal_z
/// Per creature and frame: one `body` row per body segment (leg = segment index, x y z and
/// the quaternion its pose; on segment 0 the goal it walks to, empty when none), then one
/// `joint` row per joint of each leg (joint 0 the hip, the last the foot; the quaternion is
/// the frame of the bone that starts there, empty on the foot; the leg's phase and stance).
/// Rows stream to a temporary file beside the target (a long run of many creatures is
/// gigabytes), which save() renames over it: a record that is not saved, or fails, leaves
/// the target as it was.
class PoseRecord {
public:
    static constexpr const char* kHeader =
        "frame,time_s,creature,name,row,leg,joint,x,y,z,qw,qx,qy,qz,phase,stance,goal_x,goal_y,"
        "goal_z";
    PoseRecord() = default;
    ~PoseRecord();
    PoseRecord(const PoseRecord&) = delete;
    PoseRecord& operator=(const PoseRecord&) = delete;
    /// Creates the temporary file for `path` and writes the header. Errors name the path.
    Status open(const std::string& path);
    /// Appends one frame of the crowd's current poses; `name` gives each creature's name
    /// (its spawn's creature name or file).
    void addFrame(uint64_t frame, double time_s, const loco::Crowd& crowd,
                  const std::function<std::string(loco::CreatureId)>& name);
    /// Rows recorded so far (excluding the header).
    uint64_t rows() const { return rows_; }
    /// Flushes, closes and renames the file over the target; reports any write error.
    Status save();

private:
    void flush();
    std::string path_, tmp_, buffer_, error_;
    std::FILE* file_ = nullptr;
    uint64_t rows_ = 0;
};

}  // namespace tarsus::sim
