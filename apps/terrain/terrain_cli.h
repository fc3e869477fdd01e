#pragma once
// tarsus-terrain's command line, parsed without I/O (see tarsus/apps/cli_support.h):
//   tarsus-terrain info FILE [--up y|z] [--scale S]
//   tarsus-terrain generate KIND [--seed N] [--size M] [--cells N] --out FILE.obj|.ply

#include <cstdint>
#include <string>

#include "tarsus/apps/cli_support.h"
#include "tarsus/world/terrain.h"

namespace tarsus::terrain_app {

enum class Command { kInfo, kGenerate };

struct Options {
    Command command = Command::kInfo;
    // info
    std::string file;     ///< mesh file to inspect (non-empty, no control characters)
    std::string up = "y";  ///< "y" or "z"
    float scale = 1.0f;   ///< finite, > 0
    // generate
    world::TerrainKind kind = world::TerrainKind::kFlat;
    std::string kind_name;  ///< as given (a known kind)
    uint64_t seed = 1;
    float size_m = 64.0f;  ///< finite, > 0 (Terrain::generate checks the upper bound)
    int cells = 256;       ///< [1, 4096]
    std::string out;       ///< ends in .obj or .ply
};

/// The program name errors start with.
inline constexpr const char* kProgram = "tarsus-terrain";

apps::CliOutcome<Options> parseCommandLine(int argc, const char* const* argv);

}  // namespace tarsus::terrain_app
