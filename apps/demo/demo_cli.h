#pragma once
// tarsus-demo's command line, parsed without I/O (see tarsus/apps/cli_support.h), and
// the options the demo runs with. No GL, GLFW or ImGui here: the fuzz target and the
// unit tests link this without a window.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "tarsus/apps/cli_support.h"

namespace tarsus::demo {

/// --spawn NAME:COUNT counts are in [1, kMaxSpawnCount].
inline constexpr int kMaxSpawnCount = 100000;

struct DemoOptions {
    std::string scene_path;    ///< scene file; empty: the default playground scene
    std::string terrain_path;  ///< a mesh to walk on instead of the scene's terrain
    std::string up = "y";      ///< the mesh's up axis: "y" or "z"
    float scale = 1.0f;        ///< the mesh's scale: finite, > 0
    std::string assets_dir;    ///< where creatures/ and gaits/ are
    int frames = 0;            ///< > 0: run this many frames headless, then exit. [0, 1e6]
    std::string screenshot;    ///< PNG of the last frame (implies frames = 120 if unset)
    std::vector<std::pair<std::string, int>> spawns;  ///< --spawn NAME:COUNT, COUNT in [1, 1e5]
    int select = -1;                                  ///< creature index to select at start
    std::string panel;  ///< panel to open at start: "", "gait", "spawn" or "obstacles"
    int width = 1280, height = 720;  ///< [64, 8192]
    int threads = 0;                 ///< [0, 256]; 0: all cores
    uint64_t seed = 1;
};

inline constexpr const char* kProgram = "tarsus-demo";

/// Every string option is free of control characters, every name non-empty.
apps::CliOutcome<DemoOptions> parseCommandLine(int argc, const char* const* argv);

}  // namespace tarsus::demo
