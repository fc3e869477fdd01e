#include "tarsus/gltf/scene_export.h"

#include "solids.h"

namespace tarsus::gltf {

namespace {

constexpr uint32_t kTerrainRgba = 0xFF6A8A78u;    // grey green
constexpr uint32_t kWalkableRgba = 0xFF5A82A8u;   // tan
constexpr uint32_t kForbiddenRgba = 0xFF3A3AC0u;  // red

world::TriangleMesh toTriangleMesh(const SolidMesh& s) {
    world::TriangleMesh m;
    m.positions = s.positions;
    m.normals = s.normals;
    for (size_t i = 0; i + 2 < s.indices.size(); i += 3)
        m.triangles.push_back({s.indices[i], s.indices[i + 1], s.indices[i + 2]});
    return m;
}

}  // namespace

world::TriangleMesh obstacleMesh(const scene::SceneObstacle& ob) {
    SolidMesh s;
    switch (ob.shape) {
        case world::ObstacleShape::kSphere:
            s.addEllipsoid(vec3(0.0f), mat3(1.0f), vec3(ob.radius_m), 0, 24, 12);
            break;
        case world::ObstacleShape::kCapsule:
            s.addCapsule(vec3(0.0f, -0.5f * ob.axis_length_m, 0.0f),
                         vec3(0.0f, 0.5f * ob.axis_length_m, 0.0f), ob.radius_m, 0, 24, 6);
            break;
        default: s.addBox(0.5f * ob.size_m, 0); break;
    }
    return toTriangleMesh(s);
}

Status addSceneGeometry(Recorder& rec, const scene::SceneDesc& scene, const scene::SceneWorld& w) {
    if (w.terrain) {
        rec.addStaticMesh("terrain", w.terrain->mesh(), kTerrainRgba);
    } else if (!scene.terrain.mesh_path.empty()) {
        world::MeshLoadSettings ms;
        ms.up = scene.terrain.up;
        ms.scale = scene.terrain.scale;
        const std::string path = scene::resolvePath(scene.base_dir, scene.terrain.mesh_path);
        auto mesh = world::loadMesh(path, ms);
        if (!mesh.ok()) return Error{"terrain: " + mesh.error()};
        rec.addStaticMesh("terrain", mesh->mesh, kTerrainRgba);
    }
    for (size_t i = 0; i < scene.obstacles.size() && i < w.obstacle_ids.size(); ++i) {
        const scene::SceneObstacle& ob = scene.obstacles[i];
        const std::string name =
            "obstacle_" + std::to_string(i) + (ob.name.empty() ? "" : "_" + ob.name);
        rec.addObstacle(name, obstacleMesh(ob), w.obstacle_ids[i],
                        ob.motion.kind != world::MotionKind::kStatic,
                        ob.tag == world::SurfaceTag::kForbidden ? kForbiddenRgba : kWalkableRgba);
    }
    return {};
}

}  // namespace tarsus::gltf
