#include "demo_scene.h"

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

#include "tarsus/io/assets.h"
#include "tarsus/io/scene.h"
#include "tarsus/world/mesh_io.h"

namespace tarsus::demo {

Result<Species> loadSpeciesFiles(const std::string& creature_ref, const std::string& assets_dir,
                                 const std::string& gait_ref) {
    Species s;
    auto c = io::loadCreatureRef(creature_ref, ".", assets_dir);
    if (!c) return Error{c.error()};
    s.creature = std::move(c).value();
    s.creature_path = io::creaturePath(creature_ref, ".", assets_dir);
    const std::string g_ref = gait_ref.empty() ? s.creature.default_gait : gait_ref;
    auto g = io::loadGaitRef(g_ref, ".", assets_dir);
    if (!g) return Error{g.error()};
    s.gait = std::move(g).value();
    s.gait_path = io::gaitPath(g_ref, ".", assets_dir);
    return s;
}

Status DemoApp::loadScene() {
    auto assets = io::findAssetsDir(options_.assets_dir);
    if (!assets) return Error{assets.error()};
    options_.assets_dir = *assets;
    const std::string scene_path =
        options_.scene_path.empty() ? *assets + "/scenes/playground.json" : options_.scene_path;
    auto scene = io::loadScene(scene_path);
    if (!scene) return Error{scene.error()};
    if (!options_.terrain_path.empty()) {
        scene->terrain.mesh_path = options_.terrain_path;
        scene->terrain.up = options_.up == "z" ? world::UpAxis::kZ : world::UpAxis::kY;
        scene->terrain.scale = options_.scale;
        scene->base_dir.assign(1, '.');  // --terrain is relative to the working folder
    }
    // Every obstacle can be dragged in the demo: static ones become user-moved (the world
    // keeps only moving obstacles in its refitted geometries).
    for (io::SceneObstacle& o : scene->obstacles)
        if (o.motion.kind == world::MotionKind::kStatic) o.motion.kind = world::MotionKind::kUser;
    auto built = io::buildWorld(*scene);
    if (!built) return Error{built.error()};
    world_ = std::move(built->world);

    // The mesh to draw: the procedural terrain's, or the file's again.
    if (built->terrain) {
        terrain_mesh_ = built->terrain->mesh();
    } else {
        world::MeshLoadSettings ms;
        ms.up = scene->terrain.up;
        ms.scale = scene->terrain.scale;
        auto m = world::loadMesh(io::resolvePath(scene->base_dir, scene->terrain.mesh_path), ms);
        if (!m) return Error{m.error()};
        terrain_mesh_ = std::move(m->mesh);
    }
    if (terrain_mesh_.normals.size() != terrain_mesh_.positions.size())
        terrain_mesh_.computeNormals();

    for (size_t i = 0; i < scene->obstacles.size() && i < built->obstacle_ids.size(); ++i) {
        const io::SceneObstacle& so = scene->obstacles[i];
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
    cs.seed = options_.seed != 1 ? options_.seed : scene->seed;
    cs.lod.enabled = true;
    crowd_ = std::make_unique<loco::Crowd>(*world_, cs);

    // Species of every spawn group, in file order (spawnScene spawns them in that order).
    std::vector<int> group_species;
    for (const io::SceneSpawn& sp : scene->spawns) {
        auto c = io::loadCreatureRef(sp.creature, scene->base_dir, *assets);
        if (!c) return Error{scene->source + ": " + c.error()};
        int idx = -1;
        for (size_t k = 0; k < species_.size(); ++k)
            if (species_[k].creature.name == c->name) idx = int(k);
        if (idx < 0) {
            Species s;
            s.creature = *c;
            s.creature_path = io::creaturePath(sp.creature, scene->base_dir, *assets);
            const std::string g_ref = sp.gait.empty() ? c->default_gait : sp.gait;
            auto g = io::loadGaitRef(g_ref, scene->base_dir, *assets);
            if (!g) return Error{scene->source + ": " + g.error()};
            s.gait = *g;
            s.gait_path = io::gaitPath(g_ref, scene->base_dir, *assets);
            species_.push_back(std::move(s));
            idx = int(species_.size()) - 1;
        }
        group_species.push_back(idx);
    }
    auto ids = io::spawnScene(*scene, *crowd_, *world_, *assets);
    if (!ids) return Error{ids.error()};
    size_t next = 0;
    for (size_t g = 0; g < scene->spawns.size(); ++g)
        for (int k = 0; k < scene->spawns[g].count && next < ids->size(); ++k, ++next) {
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
    const vec3 d = scene->camera.position_ws - scene->camera.target_ws;
    camera_.target_ws = scene->camera.target_ws;
    camera_.distance_m = std::max(0.1f, glm::length(d));
    camera_.yaw_rad = std::atan2(d.x, d.z);
    camera_.pitch_rad = std::asin(std::clamp(d.y / camera_.distance_m, -0.99f, 0.99f));
    return {};
}

}  // namespace tarsus::demo
