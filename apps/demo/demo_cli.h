#pragma once
// tarsus-demo's command line, parsed without I/O (see tarsus/apps/cli_support.h), and
// the options the demo runs with. No GL, GLFW or ImGui here: the fuzz target and the
// unit tests link this without a window.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "tarsus/apps/cli_support.h"
#include "tarsus/apps/spawn_arg.h"

namespace tarsus::demo {

/// --spawn NAME[:COUNT] counts are in [1, kMaxSpawnCount]; COUNT defaults to 1.
inline constexpr int kMaxSpawnCount = 100000;

/// The panels --panel can open at start.
inline constexpr const char* kPanelNames[] = {"gait", "spawn", "obstacles", "inspector", "log"};

struct DemoOptions {
    std::string scene_path;  ///< scene file; empty: the default playground scene
    /// A mesh to walk on instead of the scene's terrain; the scene's obstacles and spawns
    /// (placed for its own terrain) are dropped, and a default crowd stands on the mesh.
    std::string terrain_path;
    bool keep_obstacles = false;  ///< with --terrain: keep the scene's obstacles
    std::string up = "y";         ///< the mesh's up axis: "y" or "z"
    float scale = 1.0f;           ///< the mesh's scale: finite, > 0
    std::string assets_dir;       ///< where creatures/ and gaits/ are
    int frames = 0;               ///< > 0: run this many frames headless, then exit. [0, 1e6]
    std::string screenshot;       ///< PNG of the last frame (implies frames = 120 if unset)
    /// --spawn NAME[:COUNT], in order; every count resolved (1 when not given), in [1, 1e5].
    std::vector<apps::SpawnArg> spawns;
    int select = -1;                  ///< creature index to select at start
    std::vector<std::string> panels;  ///< panels to open at start, each one of kPanelNames
    /// Where the panel layout is kept (Dear ImGui's ini file); empty: demo-layout.ini in
    /// the user's config folder ($XDG_CONFIG_HOME/tarsus, or ~/.config/tarsus).
    std::string layout_path;
    bool reset_layout = false;  ///< start from the default layout (the kept one is replaced)
    /// Debug: write the panels' rectangles (Dear ImGui's own window data), the state the
    /// panels show and creatures' screen positions to this JSON file whenever they change.
    std::string dump_ui_path;
    int width = 1280, height = 720;  ///< [64, 8192]
    int threads = 0;                 ///< [0, 256]; 0: all cores
    uint64_t seed = 1;
};

inline constexpr const char* kProgram = "tarsus-demo";

/// Every string option is free of control characters, every name non-empty.
apps::CliOutcome<DemoOptions> parseCommandLine(int argc, const char* const* argv);

}  // namespace tarsus::demo
