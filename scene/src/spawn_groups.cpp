#include "tarsus/scene/spawn_groups.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "tarsus/scene/assets.h"

namespace tarsus::scene {
namespace {

std::string labelOf(const SpawnGroup& g) {
    return g.label.empty() ? "--spawn " + g.creature : g.label;
}

}  // namespace

float groupWidth(const loco::CreatureDesc& creature, int count) {
    const float d = footprintDiameter(creature);
    const int cols = int(std::ceil(std::sqrt(double(std::max(1, count)))));
    return 1.5f * d * float(cols) + d;
}

Status layoutSpawnGroups(SceneDesc& scene, std::span<const SpawnGroup> groups,
                         const std::string& assets_dir, const vec3& anchor_ws,
                         const std::optional<vec3>& goal_ws, std::span<const vec3> path_ws,
                         const vec3& row_dir_ws) {
    std::vector<float> widths;
    float total = 0.0f;
    for (const SpawnGroup& g : groups) {
        auto c = loadCreatureRef(g.creature, ".", assets_dir);
        if (!c.ok()) return Error{labelOf(g) + ": " + c.error()};
        widths.push_back(groupWidth(*c, g.count));
        total += widths.back();
    }
    scene.spawns.clear();
    float x = -0.5f * total;
    for (size_t i = 0; i < groups.size(); ++i) {
        SceneSpawn sp;
        sp.creature = groups[i].creature;
        sp.count = std::max(1, groups[i].count);
        const vec3 offset = row_dir_ws * (x + 0.5f * widths[i]);
        sp.position_ws = anchor_ws + offset;
        if (goal_ws) sp.goal_ws = *goal_ws + offset;
        for (const vec3& p : path_ws) sp.path_ws.push_back(p + offset);
        x += widths[i];
        scene.spawns.push_back(std::move(sp));
    }
    return {};
}

std::vector<SpawnGroup> sceneSpecies(const SceneDesc& scene, int count) {
    std::vector<SpawnGroup> out;
    std::set<std::string> seen;
    for (const SceneSpawn& sp : scene.spawns) {
        const std::string ref =
            isFileReference(sp.creature) ? resolvePath(scene.base_dir, sp.creature) : sp.creature;
        if (seen.insert(ref).second) out.push_back({ref, count, {}});
    }
    if (out.empty()) out.push_back({"spider", count, {}});
    return out;
}

Result<std::vector<SpawnGroup>> layoutOnTerrain(SceneDesc& scene, std::vector<SpawnGroup> groups,
                                                const std::string& assets_dir,
                                                const world::Bounds& bounds, bool fit,
                                                float height_m) {
    if (bounds.empty()) return Error{"the terrain mesh has no extent"};
    const vec3 centre = 0.5f * (bounds.min_ws + bounds.max_ws);
    const vec3 extent = bounds.max_ws - bounds.min_ws;
    const bool along_x = extent.x >= extent.z;
    const vec3 walk =
        along_x ? vec3(extent.x / 3.0f, 0.0f, 0.0f) : vec3(0.0f, 0.0f, extent.z / 3.0f);
    const vec3 row = along_x ? vec3(0.0f, 0.0f, 1.0f) : vec3(1.0f, 0.0f, 0.0f);
    const float across = 0.8f * (along_x ? extent.z : extent.x);
    if (fit) {
        std::vector<float> widths;
        for (const SpawnGroup& g : groups) {
            auto c = loadCreatureRef(g.creature, ".", assets_dir);
            if (!c.ok()) return Error{labelOf(g) + ": " + c.error()};
            widths.push_back(groupWidth(*c, g.count));
        }
        float total = 0.0f;
        for (float w : widths) total += w;
        while (groups.size() > 1 && total > across) {
            total -= widths.back();
            widths.pop_back();
            groups.pop_back();
        }
        // A lone group too wide: fewer creatures, down to one.
        while (!groups.empty() && groups[0].count > 1 && total > across) {
            groups[0].count = std::max(1, groups[0].count / 2);
            auto c = loadCreatureRef(groups[0].creature, ".", assets_dir);
            if (!c.ok()) return Error{labelOf(groups[0]) + ": " + c.error()};
            total = groupWidth(*c, groups[0].count);
        }
    }
    // At `height_m` within the mesh's bounds (spawnScene puts creatures on the ground there,
    // not on the highest surface above it).
    const float y = std::isfinite(height_m) ? std::clamp(height_m, bounds.min_ws.y, bounds.max_ws.y)
                                            : bounds.max_ws.y;
    const vec3 start = vec3(centre.x, y, centre.z) - 0.5f * walk;
    if (Status st = layoutSpawnGroups(scene, groups, assets_dir, start, start + walk, {}, row); !st)
        return Error{st.error()};
    return groups;
}

}  // namespace tarsus::scene
