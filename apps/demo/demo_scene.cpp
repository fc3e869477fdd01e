#include "demo_scene.h"

#include <algorithm>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>

#include "tarsus/scene/assets.h"
#include "tarsus/scene/scene.h"
#include "tarsus/scene/spawn_groups.h"
#include "tarsus/world/mesh_io.h"

namespace tarsus::demo {

Result<Species> loadSpeciesFiles(const std::string& creature_ref, const std::string& assets_dir,
                                 const std::string& gait_ref) {
    Species s;
    auto c = scene::loadCreatureRef(creature_ref, ".", assets_dir);
    if (!c) return Error{c.error()};
    s.creature = std::move(c).value();
    s.creature_path = scene::creaturePath(creature_ref, ".", assets_dir);
    const std::string g_ref = gait_ref.empty() ? s.creature.default_gait : gait_ref;
    auto g = scene::loadGaitRef(g_ref, ".", assets_dir);
    if (!g) return Error{g.error()};
    s.gait = std::move(g).value();
    s.gait_path = scene::gaitPath(g_ref, ".", assets_dir);
    return s;
}

Status DemoApp::loadScene() {
    auto assets = scene::findAssetsDir(options_.assets_dir);
    if (!assets) return Error{assets.error()};
    options_.assets_dir = *assets;
    {
        std::error_code ec;
        const auto canon = std::filesystem::weakly_canonical(*assets, ec);
        shipped_dir_ = ec ? *assets : canon.string();
    }
    const std::string scene_path =
        options_.scene_path.empty() ? *assets + "/scenes/playground.json" : options_.scene_path;
    auto desc = scene::loadScene(scene_path);
    if (!desc) return Error{desc.error()};
    const bool own_terrain = !options_.terrain_path.empty();
    std::vector<scene::SpawnGroup> terrain_groups;
    if (own_terrain) {
        desc->terrain = scene::SceneTerrain{};
        desc->terrain.mesh_path = std::filesystem::absolute(options_.terrain_path).string();
        desc->terrain.up = options_.up == "z" ? world::UpAxis::kZ : world::UpAxis::kY;
        desc->terrain.scale = options_.scale;
        // The scene's obstacles and spawns were placed for its own terrain.
        if (!options_.keep_obstacles) desc->obstacles.clear();
        // Without --spawn, the scene's species, as many as fit on the mesh.
        if (options_.spawns.empty()) terrain_groups = scene::sceneSpecies(*desc, 3);
        desc->spawns.clear();
    }
    // Every obstacle can be dragged in the demo: static ones become user-moved (the world
    // keeps only moving obstacles in its refitted geometries).
    for (scene::SceneObstacle& o : desc->obstacles)
        if (o.motion.kind == world::MotionKind::kStatic) o.motion.kind = world::MotionKind::kUser;
    auto built = scene::buildWorld(*desc);
    if (!built) {
        // A bad --terrain mesh is the user's file, not the scene's: "--terrain FILE: ...".
        const std::string prefix = desc->source + ": terrain.mesh: ";
        if (own_terrain && built.error().rfind(prefix, 0) == 0)
            return Error{"--terrain " + options_.terrain_path + ": " +
                         built.error().substr(prefix.size())};
        return Error{built.error()};
    }
    world_ = std::move(built->world);
    terrain_bounds_ = built->terrain_bounds;
    if (own_terrain && !terrain_groups.empty()) {
        // At the height of the scene's first group (its creatures stand on the ground
        // there, not on a roof above it).
        const float height = desc->spawns.empty() ? std::numeric_limits<float>::quiet_NaN()
                                                  : desc->spawns.front().position_ws.y;
        auto laid = scene::layoutOnTerrain(*desc, terrain_groups, *assets, built->terrain_bounds,
                                           true, height);
        if (!laid) return Error{"--terrain " + options_.terrain_path + ": " + laid.error()};
    }

    // The mesh to draw: the procedural terrain's, or the file's again.
    if (built->terrain) {
        terrain_mesh_ = built->terrain->mesh();
    } else {
        world::MeshLoadSettings ms;
        ms.up = desc->terrain.up;
        ms.scale = desc->terrain.scale;
        auto m = world::loadMesh(scene::resolvePath(desc->base_dir, desc->terrain.mesh_path), ms);
        if (!m) return Error{m.error()};
        terrain_mesh_ = std::move(m->mesh);
    }
    if (terrain_mesh_.normals.size() != terrain_mesh_.positions.size())
        terrain_mesh_.computeNormals();

    for (size_t i = 0; i < desc->obstacles.size() && i < built->obstacle_ids.size(); ++i) {
        const scene::SceneObstacle& so = desc->obstacles[i];
        DemoObstacle o;
        o.geometry_id = built->obstacle_ids[i];
        o.desc.shape = so.shape;
        o.desc.half_extents_m = so.size_m * 0.5f;
        o.desc.radius_m = so.radius_m;
        o.desc.half_height_m = so.axis_length_m * 0.5f;
        o.desc.tag = so.tag;
        o.desc.motion = so.motion;
        o.desc.pose_ws = world_->geometryTransform(o.geometry_id);
        o.frozen_pose_ws = o.desc.pose_ws;
        o.name = so.name.empty() ? "obstacle " + std::to_string(i) : so.name;
        obstacles_.push_back(std::move(o));
    }

    loco::CrowdSettings cs;
    cs.seed = options_.seed != 1 ? options_.seed : desc->seed;
    cs.lod.enabled = true;
    crowd_ = std::make_unique<loco::Crowd>(*world_, cs);

    // Species of every spawn group, in file order (spawnScene spawns them in that order).
    std::vector<int> group_species;
    for (const scene::SceneSpawn& sp : desc->spawns) {
        auto c = scene::loadCreatureRef(sp.creature, desc->base_dir, *assets);
        if (!c) return Error{desc->source + ": " + c.error()};
        int idx = -1;
        for (size_t k = 0; k < species_.size(); ++k)
            if (species_[k].creature.name == c->name) idx = int(k);
        if (idx < 0) {
            Species s;
            s.creature = *c;
            s.creature_path = scene::creaturePath(sp.creature, desc->base_dir, *assets);
            const std::string g_ref = sp.gait.empty() ? c->default_gait : sp.gait;
            auto g = scene::loadGaitRef(g_ref, desc->base_dir, *assets);
            if (!g) return Error{desc->source + ": " + g.error()};
            s.gait = *g;
            s.gait_path = scene::gaitPath(g_ref, desc->base_dir, *assets);
            species_.push_back(std::move(s));
            idx = int(species_.size()) - 1;
        }
        group_species.push_back(idx);
    }
    auto ids = scene::spawnScene(*desc, *crowd_, *world_, *assets);
    if (!ids) return Error{ids.error()};
    // What each creature was sent to do, kept by the demo (to draw it): the group's goal
    // or path plus the creature's offset in its group, as spawnScene gives it; the goal
    // is given again so that what is drawn is exactly what the creature follows.
    size_t next = 0;
    for (size_t g = 0; g < desc->spawns.size(); ++g) {
        const scene::SceneSpawn& sp = desc->spawns[g];
        for (int k = 0; k < sp.count && next < ids->size(); ++k, ++next) {
            const loco::CreatureId id = (*ids)[next];
            if (creatures_.size() <= id) creatures_.resize(id + 1);
            DemoCreature& dc = creatures_[id];
            dc.alive = true;
            dc.species = group_species[g];
            dc.gait = species_[size_t(dc.species)].gait;
            const vec3 at = crowd_->position(id);
            const vec3 offset(at.x - sp.position_ws.x, 0.0f, at.z - sp.position_ws.z);
            if (sp.goal_ws) {
                vec3 goal = *sp.goal_ws + offset;
                // Off the terrain (a wide group at its edge): the group's goal itself.
                if (!world_->groundBelow(goal, vec3(0, 1, 0), 1000.0f, 1000.0f).hit)
                    goal = *sp.goal_ws;
                setGoal(id, goal);
            } else if (!sp.path_ws.empty()) {
                for (const vec3& q : sp.path_ws) dc.path_ws.push_back(q + offset);
                crowd_->setPath(id, dc.path_ws);
            }
        }
    }
    // Every shipped creature can be spawned from the panel.
    for (const char* name :
         {"spider", "ant", "beetle", "crab", "centipede", "harvestman", "robot5", "mite"}) {
        bool have = false;
        for (const Species& s : species_) have |= s.creature.name == name;
        if (!have) {
            auto s = loadSpeciesFiles(name, *assets, "");
            if (s) species_.push_back(std::move(s).value());
        }
    }

    // Camera from the scene, or over a mesh given with --terrain.
    if (own_terrain && !built->terrain_bounds.empty()) {
        const world::Bounds& b = built->terrain_bounds;
        const vec3 c = 0.5f * (b.min_ws + b.max_ws);
        const float size = std::max({b.max_ws.x - b.min_ws.x, b.max_ws.z - b.min_ws.z, 1.0f});
        desc->camera.target_ws = vec3(c.x, b.max_ws.y, c.z);
        desc->camera.position_ws = desc->camera.target_ws + vec3(0.0f, 0.6f, -0.9f) * size;
    }
    const vec3 d = desc->camera.position_ws - desc->camera.target_ws;
    camera_.target_ws = desc->camera.target_ws;
    camera_.distance_m = std::max(0.1f, glm::length(d));
    camera_.yaw_rad = std::atan2(d.x, d.z);
    camera_.pitch_rad = std::asin(std::clamp(d.y / camera_.distance_m, -0.99f, 0.99f));
    return {};
}

}  // namespace tarsus::demo

namespace tarsus::demo {

Status DemoApp::loadSpecies(const std::string& name_or_path) {
    auto loaded = loadSpeciesFiles(name_or_path, options_.assets_dir, "");
    if (!loaded) return Error{loaded.error()};
    species_.push_back(std::move(loaded).value());
    return {};
}

}  // namespace tarsus::demo
