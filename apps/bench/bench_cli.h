#pragma once
// tarsus-bench's command line, parsed without I/O (see tarsus/apps/cli_support.h):
//   tarsus-bench [--creatures N,N...] [--threads N,N...] [--lod on,off] [--trajectories on,off]
//                [--ik fabrik,fabrik-unconstrained,two-bone] [--spawn NAME[:COUNT]]...
//                [--species NAME|mixed]
//                [--seconds S] [--budget S] [--seed N] [--assets DIR] [--quick]
//                [--json FILE] [--csv FILE] [--plot DIR]

#include <cstdint>
#include <string>
#include <vector>

#include "tarsus/apps/cli_support.h"
#include "tarsus/apps/spawn_arg.h"
#include "tarsus/locomotion/crowd.h"

namespace tarsus::bench {

/// Crowd sizes and thread counts given in lists are in [1, kMaxListCount].
inline constexpr int kMaxListCount = 1000000;

struct Options {
    std::vector<int> counts;  ///< --creatures, each in [1, kMaxListCount]; empty: the default sweep
    std::vector<int> threads;             ///< --threads, each in [1, kMaxListCount]; empty: default
    std::vector<bool> lods;               ///< --lod on/off
    std::vector<bool> trajs;              ///< --trajectories on/off
    std::vector<loco::IkSolverKind> iks;  ///< --ik
    std::string species = "spider";       ///< non-empty, no control characters (checked later)
    /// --spawn NAME[:COUNT]: the crowd's species. Either every one has a COUNT (then the
    /// crowd is exactly those groups and `counts` holds their sum) or none has (then each
    /// crowd size is shared equally among them). Counts in [1, kMaxListCount]; names
    /// distinct. Empty: `species`.
    std::vector<apps::SpawnArg> spawns;
    float seconds = 2.0f;    ///< finite, [0.05, 600]
    float budget_s = 20.0f;  ///< finite, [0, 3600]; 0: no cap
    uint64_t seed = 1;
    bool quick = false;
    std::string json_path, csv_path, plot_dir, assets_dir;  ///< no control characters
};

inline constexpr const char* kProgram = "tarsus-bench";

apps::CliOutcome<Options> parseCommandLine(int argc, const char* const* argv);

}  // namespace tarsus::bench
