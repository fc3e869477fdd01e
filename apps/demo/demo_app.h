#pragma once
// The interactive demo: a scene (terrain, obstacles, creatures), the crowd running it,
// a camera, the renderer and the ImGui panels. main.cpp parses the command line
// (demo_cli.cpp) and runs it, in a window or headless for a fixed number of frames.

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "demo_cli.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/render/camera.h"
#include "tarsus/render/debug_draw_gl.h"
#include "tarsus/render/renderer.h"
#include "tarsus/render/window.h"
#include "tarsus/world/world.h"

namespace tarsus::demo {

// DemoOptions: demo_cli.h.

/// A loaded species: its description, its gait, and where they came from.
struct Species {
    loco::CreatureDesc creature;
    loco::GaitDesc gait;
    std::string creature_path;
    std::string gait_path;
};

/// An obstacle as the demo knows it (for drawing and dragging).
struct DemoObstacle {
    uint32_t geometry_id = 0;
    world::ObstacleDesc desc;
    bool motion_enabled = true;
    mat4 frozen_pose_ws{1.0f};  ///< pose kept while motion is off (or after a drag)
};

class DemoApp {
public:
    /// Loads the scene and the creatures (a bad file or argument sets *exit_code = 2),
    /// then opens the window (a failure there sets 1).
    static Result<std::unique_ptr<DemoApp>> create(const DemoOptions& options, int* exit_code);
    ~DemoApp();
    /// Runs until the window closes (interactive) or for options.frames frames.
    Status run();

private:
    DemoApp() = default;
    Status loadScene();
    Status loadSpecies(const std::string& name);
    int speciesIndex(const std::string& name);
    Result<loco::CreatureId> spawnOne(int species, const vec3& at_ws, float heading);
    void spawnMany(int species, const vec3& center_ws, int count);
    void simulate(float dt_s);
    void handleInput(float dt_s);
    void drawScene();
    void drawUi();
    void uiSpawn();
    void uiGait();
    void uiDebug();
    void uiStats();
    void uiObstacles();
    void uiGaitDiagram();
    void recordGaitHistory();
    std::optional<world::RayHit> pickTerrain(float x_px, float y_px) const;
    loco::CreatureId pickCreature(float x_px, float y_px) const;
    void select(loco::CreatureId id);

    DemoOptions options_;
    std::unique_ptr<render::Window> window_;
    std::unique_ptr<render::Renderer> renderer_;
    render::GlDebugDraw debug_;
    render::OrbitCamera camera_;
    std::unique_ptr<world::World> world_;
    world::TriangleMesh terrain_mesh_;
    std::unique_ptr<loco::Crowd> crowd_;
    std::vector<Species> species_;
    std::vector<int> species_of_;  // by creature id
    std::vector<DemoObstacle> obstacles_;

    // Interaction state.
    enum class ClickMode { kSelect, kSpawn, kGoal, kCrate, kDrag };
    ClickMode click_mode_ = ClickMode::kSelect;
    int spawn_species_ = 0;
    int spawn_count_ = 1;
    loco::CreatureId selected_ = loco::kNoCreature;
    bool follow_ = false;
    bool driving_ = false;
    int dragged_obstacle_ = -1;
    bool crate_forbidden_ = false;
    bool paused_ = false;
    bool step_once_ = false;
    float time_scale_ = 1.0f;
    double sim_time_s_ = 0.0;
    bool show_gait_panel_ = true;
    bool show_spawn_panel_ = true;
    bool show_stats_ = true;
    bool show_obstacles_panel_ = false;
    bool show_diagram_ = true;
    // Debug toggles.
    bool draw_candidates_ = false;
    bool draw_chosen_ = true;
    bool draw_support_ = false;
    bool color_lod_ = false;
    // Gait diagram: per frame, one byte per leg (1 = stance) of the selected creature.
    std::deque<std::vector<uint8_t>> gait_history_;
    // Stats.
    double render_ms_ = 0.0;
    double sim_ms_ = 0.0;
    std::string status_line_;
    // Scratch instance buffers, reused every frame.
    std::vector<render::CapsuleInstance> capsules_;
    std::vector<render::MeshInstance> ellipsoids_;
    std::vector<render::MeshInstance> boxes_;
};

}  // namespace tarsus::demo
