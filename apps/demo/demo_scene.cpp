#include "demo_scene.h"

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

#include "tarsus/scene/assets.h"
#include "tarsus/scene/scene.h"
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
    const std::string scene_path =
        options_.scene_path.empty() ? *assets + "/scenes/playground.json" : options_.scene_path;
    auto desc = scene::loadScene(scene_path);
    if (!desc) return Error{desc.error()};
    if (!options_.terrain_path.empty()) {
        desc->terrain.mesh_path = options_.terrain_path;
        desc->terrain.up = options_.up == "z" ? world::UpAxis::kZ : world::UpAxis::kY;
        desc->terrain.scale = options_.scale;
        desc->base_dir.assign(1, '.');  // --terrain is relative to the working folder
    }
    // Every obstacle can be dragged in the demo: static ones become user-moved (the world
    // keeps only moving obstacles in its refitted geometries).
    for (scene::SceneObstacle& o : desc->obstacles)
        if (o.motion.kind == world::MotionKind::kStatic) o.motion.kind = world::MotionKind::kUser;
    auto built = scene::buildWorld(*desc);
    if (!built) return Error{built.error()};
    world_ = std::move(built->world);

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
    size_t next = 0;
    for (size_t g = 0; g < desc->spawns.size(); ++g)
        for (int k = 0; k < desc->spawns[g].count && next < ids->size(); ++k, ++next) {
            const loco::CreatureId id = (*ids)[next];
            if (species_of_.size() <= id) species_of_.resize(id + 1, -1);
            species_of_[id] = group_species[g];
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

    // Camera from the scene.
    const vec3 d = desc->camera.position_ws - desc->camera.target_ws;
    camera_.target_ws = desc->camera.target_ws;
    camera_.distance_m = std::max(0.1f, glm::length(d));
    camera_.yaw_rad = std::atan2(d.x, d.z);
    camera_.pitch_rad = std::asin(std::clamp(d.y / camera_.distance_m, -0.99f, 0.99f));
    return {};
}

}  // namespace tarsus::demo
