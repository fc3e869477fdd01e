#pragma once
// Scene files (assets/scenes/*.json): terrain, obstacles, spawns and camera, as
// documented in docs/file-formats.md. A scene is plain data (SceneDesc); buildWorld()
// turns its terrain and obstacles into an Embree-backed world::World, and
// spawnScene() loads the creature and gait files its spawns name and spawns them into
// a loco::Crowd.
//
// Paths inside a scene (a terrain mesh, a creature or gait given as a file) resolve
// relative to the scene file; creature and gait *names* resolve in the assets folder
// (assets/creatures/NAME.json, assets/gaits/NAME.json), see tarsus/scene/assets.h.
//
// Usage:
//   auto scene = scene::loadScene("assets/scenes/playground.json");
//   auto world = scene::buildWorld(*scene);
//   loco::Crowd crowd(**world, settings);
//   auto ids = scene::spawnScene(*scene, crowd, **world, assets_dir);

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tarsus/core/math.h"
#include "tarsus/core/result.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/scene/json_file.h"
#include "tarsus/world/mesh_io.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

namespace tarsus::scene {

/// The ground: a procedural terrain, or a mesh file.
struct SceneTerrain {
    /// Procedural kind, seed, size and parameters; used when mesh_path is empty.
    world::TerrainSettings procedural;
    /// Mesh file as written in the scene (relative to the scene file, or absolute);
    /// empty for a procedural terrain.
    std::string mesh_path;
    world::UpAxis up = world::UpAxis::kY;  ///< the mesh file's up axis. default y
    float scale = 1.0f;                    ///< multiplies mesh coordinates; > 0. default 1
};

struct SceneObstacle {
    std::string name;  ///< for messages and the demo; may be empty
    /// kBox, kSphere or kCapsule (mesh obstacles are not part of the file format).
    world::ObstacleShape shape = world::ObstacleShape::kBox;
    vec3 size_m{1.0f};           ///< box: full extents along x, y, z. unit: meter; > 0
    float radius_m = 0.5f;       ///< sphere and capsule radius. unit: meter; > 0
    float axis_length_m = 1.0f;  ///< capsule: length of its axis (along local y) between
                                 ///< the cap centres. unit: meter; >= 0
    vec3 position_ws{0.0f};      ///< centre at t = 0. unit: meter
    float yaw_rad = 0.0f;        ///< rotation about world +y at t = 0. unit: radian
    world::SurfaceTag tag = world::SurfaceTag::kWalkable;  ///< walkable or forbidden
    /// Scripted motion (static, back and forth, rotation or path); path points in world
    /// space. default static
    world::Motion motion;
};

struct SceneSpawn {
    /// A creature name (assets/creatures/NAME.json) or a .json file (relative to the
    /// scene file).
    std::string creature;
    /// A gait name or file; empty: the creature's default_gait.
    std::string gait;
    /// Where the group stands. With place_on_ground, on the top-most surface under x, z at
    /// most max(1 m, twice the longest leg's reach) above y (so not on a roof or an
    /// overhang above a street), or the lowest one above that when there is none. unit: m
    vec3 position_ws{0.0f};
    bool place_on_ground = true;  ///< false: position_ws.y is used as given
    /// Heading of every creature of the group (see loco::SpawnDesc); when absent, each
    /// faces its goal or first waypoint, or +z. unit: radian
    std::optional<float> heading_rad;
    int count = 1;  ///< creatures in the group, arranged on a grid around position_ws; >= 1
    /// Grid spacing; 0 picks 1.5 × the creature's rest footprint diameter. unit: meter; >= 0
    float spacing_m = 0.0f;
    /// Walk to this point (each creature offset by its place in the grid). unit: meter
    std::optional<vec3> goal_ws;
    /// Or walk along these waypoints (offset likewise). unit: meter
    std::vector<vec3> path_ws;
};

struct SceneCamera {
    vec3 position_ws{0.0f, 8.0f, -12.0f};  ///< unit: meter
    vec3 target_ws{0.0f};                  ///< point looked at. unit: meter
};

struct SceneDesc {
    std::string name;   ///< default: the file name
    uint64_t seed = 1;  ///< the crowd's seed unless a program overrides it. default 1
    SceneTerrain terrain;
    std::vector<SceneObstacle> obstacles;
    std::vector<SceneSpawn> spawns;
    SceneCamera camera;
    /// Folder of the scene file, where its relative paths resolve (set by loadScene,
    /// not saved). default "."
    std::string base_dir = ".";
    /// The file it was loaded from, for messages (not saved).
    std::string source = "scene";
};

/// Parses scene JSON text; `label` names it in messages and gives base_dir and the
/// default name.
Result<SceneDesc> parseScene(std::string_view json_text, const std::string& label,
                             Warnings* warnings = nullptr);
/// Reads and parses a scene file (at most kMaxJsonFileBytes).
Result<SceneDesc> loadScene(const std::string& path, Warnings* warnings = nullptr);
/// The file text of a scene (pretty JSON, final newline).
std::string sceneToJson(const SceneDesc& scene);
/// Saves atomically; refuses (leaving the old file) a scene that would not load again.
Status saveScene(const SceneDesc& scene, const std::string& path);
/// Field-by-field equality (floats compared with ==; base_dir and source ignored).
bool sameScene(const SceneDesc& a, const SceneDesc& b);

/// The world of a scene: its terrain and obstacles, committed.
struct SceneWorld {
    std::unique_ptr<world::World> world;
    /// Geometry id of each scene obstacle, in file order.
    std::vector<uint32_t> obstacle_ids;
    /// The procedural terrain, when the scene has one (exact heights for tools).
    std::optional<world::Terrain> terrain;
    /// Bounds of the terrain mesh, in world axes. unit: meter
    world::Bounds terrain_bounds;
};

/// Generates or loads the terrain, adds the obstacles and commits. Errors are
/// "SCENE: terrain...: ..." or "SCENE: obstacles[2]: ...".
Result<SceneWorld> buildWorld(const SceneDesc& scene, Warnings* warnings = nullptr);

/// Diameter of the ground a creature covers standing at rest (legs, body parts and the
/// length of a segmented body): the default spacing unit of spawn groups. unit: meter
float footprintDiameter(const loco::CreatureDesc& creature);

/// Loads every spawn's creature and gait (names from `assets_dir`, files relative to
/// the scene) and spawns the groups, in file order, with their goals or paths.
/// `gait_override`, when not empty, replaces every spawn's gait (a name or a file
/// relative to the working folder). Errors name the spawn: "SCENE: spawns[1].creature:
/// assets/creatures/nope.json: cannot open: No such file or directory". A creature whose
/// max_speed_mps its gait cannot reach gets one warning (emitWarning) per creature and gait:
/// "FILE: limits.max_speed_mps: 0.4 m/s is more than gait metachronal reaches, 0.144 m/s
/// (...)".
Result<std::vector<loco::CreatureId>> spawnScene(const SceneDesc& scene, loco::Crowd& crowd,
                                                 const world::GroundQuery& ground,
                                                 const std::string& assets_dir,
                                                 const std::string& gait_override = {},
                                                 Warnings* warnings = nullptr);

}  // namespace tarsus::scene
