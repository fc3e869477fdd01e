#pragma once
// tarsus-sim's command line, parsed without I/O (see tarsus/apps/cli_support.h):
//   tarsus-sim [--scene FILE] [--terrain MESH --up y|z --scale S [--keep-obstacles]]
//              [--spawn NAME[:COUNT]]... [--count N] [--gait NAME|FILE] [--seconds S] [--dt S]
//              [--threads T]
//              [--seed N] [--json REPORT] [--record TRACE.csv] [--assets DIR]
//              [--sample-every S] [--gltf OUT.glb [--gltf-terrain] [--gltf-tolerance-mm MM]
//              [--gltf-fps HZ]] [--rig MODEL.glb [--rig-map MAP.json]]
// Files and names are checked by main() (they need the file system).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tarsus/apps/cli_support.h"
#include "tarsus/apps/spawn_arg.h"

namespace tarsus::sim {

struct Options {
    std::string scene;
    std::string terrain;
    std::string up = "y";         ///< "y" or "z"; given only with --terrain
    float scale = 1.0f;           ///< finite, > 0; given only with --terrain
    bool keep_obstacles = false;  ///< with --terrain: keep the scene's obstacles
    /// --spawn NAME[:COUNT] in order (and the older --creature NAME, as NAME without a
    /// COUNT); counts in [1, kMaxSpawnCount], 0 where not given (then --count, or 3).
    std::vector<apps::SpawnArg> spawns;
    int count = 0;  ///< [1, 1e6]; 0: not given
    std::string gait;
    double seconds = 10.0;   ///< finite, [0, 1e6]
    double dt = 1.0 / 60.0;  ///< finite, [1e-5, 0.1]
    int threads = 0;         ///< [1, 4096]; 0: all cores
    std::optional<uint64_t> seed;
    std::string json;
    std::string record;
    std::string assets;
    double sample_every = 0.0;       ///< finite, [0, 1e6]; 0: a tenth of the run
    std::string gltf;                ///< write the walk to this .glb / .gltf; empty: none
    bool gltf_terrain = false;       ///< with the terrain and obstacles; given only with --gltf
    float gltf_tolerance_mm = 0.0f;  ///< keyframe reduction, finite, [0, 1000]; with --gltf
    float gltf_fps = 0.0f;  ///< animation samples per second, finite, [0, 1000]; 0: every frame
    std::string rig;        ///< a rigged model walked as a creature group; empty: none
    std::string rig_map;    ///< its map file; empty: the auto-map. Given only with --rig
    // Every string above is free of control characters.
};

/// Largest COUNT of a --spawn group.
inline constexpr int kMaxSpawnCount = 1000000;

/// Errors start with this ("tarsus-sim: error: --dt: ...").
inline constexpr const char* kProgram = "tarsus-sim: error";

apps::CliOutcome<Options> parseCommandLine(int argc, const char* const* argv);

}  // namespace tarsus::sim
