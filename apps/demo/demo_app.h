#pragma once
// The interactive demo: a scene (terrain, obstacles, creatures), the crowd running it,
// a camera, the renderer and the ImGui panels. main.cpp parses the command line
// (demo_cli.cpp) and runs it, in a window or headless for a fixed number of frames.
//
// Split by subject: demo_app.cpp (creation, the frame loop, simulation time, spawning),
// demo_scene.cpp (loading), demo_input.cpp (modes, picking, camera, keys),
// demo_draw.cpp (the 3D scene, goals, highlights), demo_ui.cpp (toolbar, stats, spawn,
// obstacles, log, diagram), demo_gait_panel.cpp (the selected creature's gait, files,
// undo), demo_inspector.cpp (per-leg state), demo_panels.cpp (layout, ini, --dump-ui).
//
// Per-creature state the panels show is kept here, not asked of the crowd: each creature
// has its own gait (what it was last given), its goal or path, and its species.

#include <array>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "demo_cli.h"
#include "demo_layout.h"
#include "tarsus/gltf/recorder.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/render/camera.h"
#include "tarsus/render/debug_draw_gl.h"
#include "tarsus/render/renderer.h"
#include "tarsus/render/window.h"
#include "tarsus/world/world.h"

namespace tarsus::demo {

// DemoOptions: demo_cli.h.

/// A loaded species: its description, its default gait, and where they came from.
struct Species {
    loco::CreatureDesc creature;
    loco::GaitDesc gait;        ///< the species default every creature starts from
    std::string creature_path;  ///< the file it was loaded from
    std::string gait_path;      ///< the file the default gait was loaded from
};

/// What the demo knows of one creature (by id).
struct DemoCreature {
    bool alive = false;
    int species = -1;
    loco::GaitDesc gait;          ///< its own gait: the species' plus its overrides
    std::optional<vec3> goal_ws;  ///< the goal it was sent to (none: standing or driven)
    std::vector<vec3> path_ws;    ///< or the waypoints it was sent along
    bool driving = false;         ///< keyboard-driven right now
    std::string gait_file;        ///< the file its gait was last saved to / opened from
    loco::GaitDesc gait_saved;    ///< the gait as in that file (for "modified")
};

/// An obstacle as the demo knows it (for drawing and dragging).
struct DemoObstacle {
    uint32_t geometry_id = 0;
    world::ObstacleDesc desc;
    std::string name;
    bool motion_enabled = true;
    mat4 frozen_pose_ws{1.0f};  ///< pose kept while motion is off (or after a drag)
};

/// One undoable gait edit: creatures' gaits and maybe the species default, before and
/// after.
struct GaitEdit {
    std::string what;  ///< e.g. "pattern of spider #2"
    std::vector<std::pair<loco::CreatureId, loco::GaitDesc>> before, after;
    int species = -1;  ///< >= 0: the species default changed too
    loco::GaitDesc species_before, species_after;
};

/// Left-click modes (toolbar, keys 1-5).
enum class ClickMode : int { kSelect, kSpawn, kGoal, kDrag, kCrate };
inline constexpr int kClickModeCount = 5;
/// "select", "spawn", "set goal", "drag obstacle", "add crate".
const char* clickModeName(ClickMode m);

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
    // demo_scene.cpp
    Status loadScene();
    Status loadSpecies(const std::string& name);
    // demo_app.cpp
    int speciesIndex(const std::string& name, std::string* error);
    Result<loco::CreatureId> spawnOne(int species, const vec3& at_ws, float heading);
    Status spawnMany(int species, const vec3& center_ws, int count);
    void removeCreature(loco::CreatureId id);
    void removeAll();
    void setGoal(loco::CreatureId id, const vec3& goal_ws);
    void advance(float wall_dt_s);
    void simulate(float dt_s);
    void recordGaitHistory();
    void log(const std::string& line);
    DemoCreature* creature(loco::CreatureId id);
    float span(int species) const;
    // demo_input.cpp
    void handleKeys();
    void handleMouse();
    void handleDriving(float dt_s);
    void zoomAt(float factor, float x_px, float y_px);
    void keepCameraAboveGround();
    void frameSelected();
    void select(loco::CreatureId id);
    std::optional<world::RayHit> pickTerrain(float x_px, float y_px) const;
    loco::CreatureId pickCreature(float x_px, float y_px) const;
    int pickObstacle(float x_px, float y_px) const;
    void addCrate(const vec3& at_ws);
    // demo_draw.cpp
    void drawScene();
    void drawGoals();
    void drawRing(const vec3& at_ws, float radius_m, Color color);
    // demo_ui.cpp
    void drawUi();
    void uiToolbar();
    void uiStats();
    void uiSpawn();
    void uiObstacles();
    void uiLog();
    void uiGaitDiagram();
    // demo_gait_panel.cpp
    void uiGait();
    void uiGaitFiles(DemoCreature& dc);
    void applyGaitEdit(GaitEdit edit, bool record);
    void undo();
    void redo();
    void applyToSpecies(loco::CreatureId id);
    void revertToSpecies(loco::CreatureId id);
    void uiPathPrompt();
    void uiOverwritePrompt();
    // demo_inspector.cpp
    void uiInspector();
    // demo_panels.cpp
    bool beginPanel(Panel p, int flags = 0);
    void endPanel();
    void loadLayout();
    void saveLayoutIfNeeded(bool force);
    void registerSettingsHandler();
    void noteItem(const std::string& name);
    void dumpUi();

    DemoOptions options_;
    std::unique_ptr<render::Window> window_;
    std::unique_ptr<render::Renderer> renderer_;
    render::GlDebugDraw debug_;
    render::OrbitCamera camera_;
    std::unique_ptr<world::World> world_;
    world::TriangleMesh terrain_mesh_;
    world::Bounds terrain_bounds_;
    std::unique_ptr<loco::Crowd> crowd_;
    // The toolbar's record toggle: every creature's walk as glTF 2.0, written on stop (and
    // at exit) into the working folder, at 30 Hz (memory grows by about 16 bytes per moving
    // bone per recorded frame).
    gltf::Recorder recorder_{gltf::ExportSettings{30.0f, 0.0f, 0}};
    void toggleRecording();
    std::vector<Species> species_;
    std::vector<DemoCreature> creatures_;  // by creature id
    std::vector<DemoObstacle> obstacles_;
    std::string shipped_dir_;  // the assets folder, absolute (saving there asks first)

    // Interaction state.
    ClickMode click_mode_ = ClickMode::kSelect;
    int spawn_species_ = 0;
    int spawn_count_ = 1;
    loco::CreatureId selected_ = loco::kNoCreature;
    loco::CreatureId hovered_ = loco::kNoCreature;  // under the cursor, or in a list
    int hovered_obstacle_ = -1;
    bool follow_ = false;
    int dragged_obstacle_ = -1;
    bool crate_forbidden_ = false;

    // Time: the simulation advances by wall time × time_scale_, in steps of at most
    // kMaxStep, at most kMaxStepsPerFrame per frame (beyond that it runs slower than asked,
    // and the stats say so).
    bool paused_ = false;
    bool step_once_ = false;
    float time_scale_ = 1.0f;
    double sim_time_s_ = 0.0;
    double wall_time_s_ = 0.0;
    double sim_debt_s_ = 0.0;  // simulated time asked for but not run yet
    std::deque<std::pair<double, double>> time_samples_;  // (wall, sim) of the last 2 s
    std::deque<double> frame_times_;                      // wall time of the last 1 s of frames
    int pause_toggles_ = 0;                               // for --dump-ui
    int key_presses_ = 0;                                 // presses handled (for --dump-ui)

    // Panels.
    std::array<bool, kPanelCount> show_{};
    std::array<PanelRect, kPanelCount> panel_rect_{};  // as ImGui placed them last frame
    std::array<bool, kPanelCount> panel_seen_{};
    float layout_w_ = 0.0f, layout_h_ = 0.0f;  // viewport the rectangles belong to
    bool reset_layout_ = false;
    bool reanchor_ = false;
    float old_w_ = 0.0f, old_h_ = 0.0f;
    std::string layout_path_;
    double last_layout_save_s_ = 0.0;
    // Debug toggles.
    bool draw_candidates_ = false;
    bool draw_chosen_ = true;
    bool draw_support_ = false;
    bool draw_goals_ = true;
    bool color_lod_ = false;
    // Gait diagram: (simulated time, one byte per leg: 1 = stance) of the selected creature.
    std::deque<std::pair<double, std::vector<uint8_t>>> gait_history_;
    // Undo / redo of gait edits.
    std::vector<GaitEdit> undo_, redo_;
    std::optional<GaitEdit> pending_edit_;  // a slider being dragged
    // Statuses next to the control that caused them; every line also goes to the log.
    std::string spawn_status_, gait_status_, gait_file_status_, obstacle_status_, scene_status_;
    std::deque<std::string> log_;
    // File prompts.
    enum class PromptKind { kNone, kSaveGait, kOpenGait, kSaveCreature };
    PromptKind prompt_ = PromptKind::kNone;
    bool prompt_open_request_ = false;
    int prompt_serial_ = 0;  // a fresh path field each time the prompt opens
    std::string prompt_dir_, prompt_path_;
    std::string overwrite_path_;  // a shipped asset about to be written: asks first
    PromptKind overwrite_kind_ = PromptKind::kNone;
    // Stats.
    double render_ms_ = 0.0;
    double sim_ms_ = 0.0;
    // --dump-ui: named item rectangles of this frame, and the last text written.
    std::vector<std::pair<std::string, PanelRect>> items_;
    std::string last_dump_;
    double last_dump_s_ = -1.0;
    // Scratch instance buffers, reused every frame.
    std::vector<render::CapsuleInstance> capsules_;
    std::vector<render::MeshInstance> ellipsoids_;
    std::vector<render::MeshInstance> boxes_;
};

}  // namespace tarsus::demo
