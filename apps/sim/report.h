#pragma once
// tarsus-sim's outputs: the JSON report (issue 5: creatures, frames, seconds_simulated,
// wall_seconds, pose_hash and the quality metrics) and the foot trace, a CSV with every
// foot's position in every frame. Both are written atomically.

#include <cstdint>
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
/// them, or sunk: every foot under the terrain (its geometry straight above the foot, by
/// more than a tenth of the creature's extent). A body dipping into a bump, or standing
/// in a crevasse with its centre inside a steep wall, keeps its feet on the surface and
/// is not lost; obstacles above (a bridge, a crate held up) do not count. The world's up
/// is +y (loaders convert).
size_t countLostCreatures(const loco::Crowd& crowd, const world::GroundQuery& ground,
                          const world::Bounds& terrain_bounds, uint32_t terrain_geometry_id);

/// Why a creature counts as lost (see countLostCreatures).
enum class LostReason : uint8_t {
    kNotFinite,  ///< a body position or joint is NaN or infinite
    kOutside,    ///< the body is outside the terrain's bounds (sideways, below, far above)
    kSunk,       ///< every foot is under the terrain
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

/// Collects every foot's world position in every frame, then saves it as CSV:
///   frame,time_s,creature,leg,x,y,z,stance
/// with one row per foot per frame (creature is the CreatureId, leg the leg index).
class FootTrace {
public:
    /// Appends one frame of the crowd's current poses.
    void addFrame(uint64_t frame, double time_s, const loco::Crowd& crowd);
    /// Rows recorded so far (excluding the header).
    uint64_t rows() const { return rows_; }
    const std::string& text() const { return text_; }
    /// Writes the CSV atomically.
    Status save(const std::string& path) const;

private:
    std::string text_ = "frame,time_s,creature,leg,x,y,z,stance\n";
    uint64_t rows_ = 0;
};

}  // namespace tarsus::sim
