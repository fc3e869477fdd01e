#pragma once
// Spawn groups given on a program's command line (--spawn NAME[:COUNT]) instead of a
// scene's own: laid side by side in a row, each group on the scene's grid, all walking
// the same way. And the default crowd for a terrain mesh that replaced the scene's
// (--terrain MESH alone): the scene's species, fitted onto the mesh so that every
// creature stands on it.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tarsus/core/math.h"
#include "tarsus/core/result.h"
#include "tarsus/scene/scene.h"
#include "tarsus/world/triangle_mesh.h"

namespace tarsus::scene {

/// One group to spawn.
struct SpawnGroup {
    std::string creature;  ///< a creature name, or a file relative to the working folder
    int count = 3;         ///< creatures in the group, >= 1
    /// What the user wrote, for messages ("--spawn ant:3"); empty: "--spawn CREATURE".
    std::string label;
};

/// Replaces `scene.spawns` by `groups`, side by side along `row_dir_ws` (horizontal unit
/// vector) with the row centred on `anchor_ws`; each group walks to `goal_ws` plus its
/// offset in the row, or along `path_ws` plus that offset. Errors name the group's label.
Status layoutSpawnGroups(SceneDesc& scene, std::span<const SpawnGroup> groups,
                         const std::string& assets_dir, const vec3& anchor_ws,
                         const std::optional<vec3>& goal_ws, std::span<const vec3> path_ws,
                         const vec3& row_dir_ws = vec3(1.0f, 0.0f, 0.0f));

/// Width of a group across the row (a square grid at 1.5 footprint diameters, plus a
/// diameter of margin). unit: meter
float groupWidth(const loco::CreatureDesc& creature, int count);

/// The scene's species in file order, each once, as groups of `count`.
std::vector<SpawnGroup> sceneSpecies(const SceneDesc& scene, int count);

/// Lays `groups` across the middle of a terrain of `bounds` (world axes, y up): the row
/// across the mesh's shorter side, every group walking a third of its longer side. With
/// `fit`, groups that do not fit in 80 % of the shorter side are dropped (the last first)
/// and a lone group too wide is made smaller, so that every creature stands on the mesh;
/// without, the groups are laid as given. The row starts at `height_m` along y, clamped
/// into the bounds (NaN: the top), where spawnScene finds the ground under it. Returns the
/// groups laid.
Result<std::vector<SpawnGroup>> layoutOnTerrain(SceneDesc& scene, std::vector<SpawnGroup> groups,
                                                const std::string& assets_dir,
                                                const world::Bounds& bounds, bool fit,
                                                float height_m);

}  // namespace tarsus::scene
