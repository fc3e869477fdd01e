#pragma once
// The crowd scalability benchmark: how many creatures, how fast, and what each
// feature costs. One configuration = a crowd of N creatures walking toward goals on
// the playground terrain (with crates and moving obstacles), stepped at 60 Hz after a
// warm-up; each step is timed, and the crowd's stage timers, ray counter and quality
// metrics are read.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "tarsus/locomotion/crowd.h"

namespace tarsus::bench {

struct BenchConfig {
    int creatures = 100;             ///< crowd size, >= 1
    int threads = 1;                 ///< TBB worker limit (global_control), >= 1
    bool lod = false;                ///< level of detail on, camera as in the demo
    std::string species = "spider";  ///< a creature name, or "mixed" (all shipped ones)
    /// When not empty, the crowd's species instead (names or creature files) with their
    /// weights (>= 1): creature i is of the species furthest below its share, so a crowd
    /// of the weights' sum holds exactly that many of each. `species` is then its label.
    std::vector<std::pair<std::string, int>> mix;
    bool trajectories = true;  ///< swing trajectory clearance tests in the planner
    loco::IkSolverKind ik = loco::IkSolverKind::kConstrainedFabrik;
    float seconds = 2.0f;         ///< simulated time measured (after warm-up). unit: s
    float warmup_seconds = 0.5f;  ///< simulated, not measured. unit: s
    /// Wall-time budget of the measured steps: big crowds stop measuring once it is
    /// spent (after at least min_steps), so a full sweep stays within minutes. <= 0
    /// disables the cap. unit: s
    float max_wall_seconds = 20.0f;
    int min_steps = 20;  ///< measured steps whatever the budget, >= 3
    /// Wall-time budget of the warm-up (at least 3 warm-up steps). unit: s
    float max_warmup_wall_seconds = 6.0f;
    uint64_t seed = 1;
};

struct StageUs {
    double controller = 0, gait = 0, planner = 0, pelvis = 0, ik = 0;  ///< per step. unit: µs
};

struct BenchResult {
    BenchConfig config;
    double step_ms_median = 0, step_ms_p95 = 0;  ///< wall time per step. unit: ms
    double us_per_creature = 0;                  ///< median step / creatures. unit: µs
    StageUs stages_us;                           ///< CPU time per step, summed over threads
    /// Each stage of the frame (loco::frameStageName): CPU time and rays per step.
    std::array<double, loco::kFrameStageCount> frame_stage_us{}, frame_stage_rays{};
    double rays_per_step = 0;
    loco::Metrics metrics;
    double peak_rss_mb = 0;               ///< process peak resident set so far. unit: MiB
    double state_bytes_per_creature = 0;  ///< Crowd::stateBytes() / creatures. unit: byte
    int steps = 0;                        ///< measured steps
    int warmup_steps = 0;                 ///< warm-up steps run before them
    double wall_s = 0;  ///< wall time of the whole configuration (setup included). unit: s
    int lod_counts[4] = {0, 0, 0, 0};  ///< creatures per LOD level at the end
};

/// The shipped creature names a "mixed" crowd cycles through.
std::vector<std::string> shippedCreatures(const std::string& assets_dir);

/// Runs one configuration. Errors name the missing or bad asset.
Result<BenchResult> runBench(const BenchConfig& config, const std::string& assets_dir);

const char* ikName(loco::IkSolverKind k);

}  // namespace tarsus::bench
