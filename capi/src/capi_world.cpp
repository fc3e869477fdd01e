// The C API's worlds: terrain from triangles, a mesh file or a procedural kind;
// obstacles added, moved and scripted; raycasts (tarsus/c/tarsus.h).

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

#include "capi_internal.h"
#include "tarsus/world/mesh_io.h"
#include "tarsus/world/terrain.h"

using namespace tarsus;
using capi::fail;
using capi::guard;

namespace {

static_assert(TARSUS_TAG_FORBIDDEN == int(world::SurfaceTag::kForbidden));
static_assert(TARSUS_SHAPE_MESH == int(world::ObstacleShape::kMesh));
static_assert(TARSUS_MOTION_USER == int(world::MotionKind::kUser));
static_assert(TARSUS_UP_Z == int(world::UpAxis::kZ));

constexpr size_t kObstacleDescMin = TARSUS_SIZE_THROUGH(tarsus_obstacle_desc, loop);
constexpr size_t kRayHitMin = TARSUS_SIZE_THROUGH(tarsus_ray_hit, normal_ws);

tarsus_status newWorld(const char* fn, const world::TriangleMesh& mesh, tarsus_world** out) {
    auto state = std::make_shared<capi::WorldState>();
    if (Status s = state->world.setTerrain(mesh); !s)
        return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, s.error());
    state->dirty = true;
    *out = new tarsus_world{std::move(state)};
    return TARSUS_OK;
}

// Local -> world from a position and a quaternion (x y z w), or an error message.
std::string poseOf(const float* position, const float* rotation, mat4& out) {
    if (!capi::finite(position, 3))
        return "position_ws: must be finite, got " + capi::formatVec(position, 3);
    if (!capi::finite(rotation, 4))
        return "rotation_ws: must be finite, got " + capi::formatVec(rotation, 4);
    const quat q(rotation[3], rotation[0], rotation[1], rotation[2]);  // glm: w first
    const float len = glm::length(q);
    if (!(len > 1e-6f))
        return "rotation_ws: must be a non-zero quaternion, got " + capi::formatVec(rotation, 4);
    out = glm::translate(mat4(1.0f), capi::toVec3(position)) * glm::mat4_cast(q / len);
    return {};
}

tarsus_obstacle_desc defaultObstacleDesc() {
    const world::ObstacleDesc d;
    tarsus_obstacle_desc c{};
    c.struct_size = sizeof c;
    c.shape = int32_t(d.shape);
    c.tag = int32_t(d.tag);
    c.motion = int32_t(d.motion.kind);
    capi::fromVec3(d.half_extents_m, c.half_extents_m);
    c.radius_m = d.radius_m;
    c.half_height_m = d.half_height_m;
    capi::fromVec3(vec3(d.pose_ws[3]), c.position_ws);
    capi::fromQuat(glm::quat_cast(mat3(d.pose_ws)), c.rotation_ws);
    capi::fromVec3(d.motion.amplitude_ws, c.amplitude_ws);
    c.period_s = d.motion.period_s;
    capi::fromVec3(d.motion.axis_ws, c.axis_ws);
    c.angular_speed_rad_s = d.motion.angular_speed_rad_s;
    c.speed_m_s = d.motion.speed_m_s;
    c.loop = d.motion.loop ? 1 : 0;
    return c;
}

}  // namespace

extern "C" {

tarsus_status tarsus_world_create(const float* positions, uint32_t vertex_count,
                                  const uint32_t* indices, uint32_t triangle_count,
                                  const uint8_t* tags, tarsus_world** out) {
    constexpr const char* fn = "tarsus_world_create";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        if (!positions && vertex_count > 0)
            return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "positions is NULL");
        if (!indices && triangle_count > 0)
            return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "indices is NULL");
        world::TriangleMesh mesh;
        mesh.positions.resize(vertex_count);
        for (uint32_t i = 0; i < vertex_count; ++i)
            mesh.positions[i] = capi::toVec3(positions + 3 * i);
        mesh.triangles.resize(triangle_count);
        for (uint32_t i = 0; i < triangle_count; ++i)
            mesh.triangles[i] = {indices[3 * i], indices[3 * i + 1], indices[3 * i + 2]};
        if (tags) {
            mesh.tags.resize(triangle_count);
            for (uint32_t i = 0; i < triangle_count; ++i) {
                if (tags[i] > TARSUS_TAG_FORBIDDEN)
                    return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn,
                                "tags[" + std::to_string(i) + "]: must be TARSUS_TAG_WALKABLE or " +
                                    "TARSUS_TAG_FORBIDDEN, got " + std::to_string(tags[i]));
                mesh.tags[i] = world::SurfaceTag(tags[i]);
            }
        }
        // No normals: the world does not use them (and the indices are not checked yet).
        return newWorld(fn, mesh, out);
    });
}

tarsus_status tarsus_world_load(const char* path, int32_t up_axis, float scale,
                                tarsus_world** out) {
    constexpr const char* fn = "tarsus_world_load";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        if (!path) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "path is NULL");
        if (up_axis != TARSUS_UP_Y && up_axis != TARSUS_UP_Z)
            return fail(
                TARSUS_ERROR_INVALID_ARGUMENT, fn,
                "up_axis: must be TARSUS_UP_Y or TARSUS_UP_Z, got " + std::to_string(up_axis));
        if (!std::isfinite(scale) || !(scale > 0.0f))
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn,
                        "scale: must be finite and > 0, got " + capi::formatFloat(scale));
        world::MeshLoadSettings settings;
        settings.up = world::UpAxis(up_axis);
        settings.scale = scale;
        auto mesh = world::loadMesh(path, settings);
        if (!mesh) return fail(TARSUS_ERROR_BAD_FILE, fn, mesh.error());
        return newWorld(fn, mesh->mesh, out);
    });
}

tarsus_status tarsus_world_generate(const char* kind, uint64_t seed, float size_m, int32_t cells,
                                    tarsus_world** out) {
    constexpr const char* fn = "tarsus_world_generate";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        if (!kind) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "kind is NULL");
        const auto k = world::parseTerrainKind(kind);
        if (!k)
            return fail(
                TARSUS_ERROR_INVALID_ARGUMENT, fn,
                "kind: unknown terrain kind \"" + std::string(kind) +
                    "\" (expected flat, hills, ramp, stairs, boulders, gaps or playground)");
        world::TerrainSettings settings = world::defaultTerrainSettings(*k);
        settings.seed = seed;
        settings.size_m = size_m;
        settings.cells = cells;
        auto terrain = world::Terrain::generate(settings);
        if (!terrain) return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, terrain.error());
        return newWorld(fn, terrain->mesh(), out);
    });
}

void tarsus_world_destroy(tarsus_world* world) { delete world; }

tarsus_status tarsus_obstacle_desc_init(tarsus_obstacle_desc* desc, size_t struct_size) {
    constexpr const char* fn = "tarsus_obstacle_desc_init";
    return guard(fn, [&] {
        return capi::initSized(fn, desc, struct_size, kObstacleDescMin, defaultObstacleDesc());
    });
}

tarsus_status tarsus_world_add_obstacle(tarsus_world* world, const tarsus_obstacle_desc* desc,
                                        uint32_t* out_id) {
    constexpr const char* fn = "tarsus_world_add_obstacle";
    return guard(fn, [&]() -> tarsus_status {
        if (!world) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "world is NULL");
        tarsus_obstacle_desc c = defaultObstacleDesc();
        if (tarsus_status s = capi::readSized(fn, "desc", desc, kObstacleDescMin, c); s) return s;
        auto bad = [&](const std::string& m) {
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, "desc." + m);
        };
        if (c.shape < TARSUS_SHAPE_BOX || c.shape > TARSUS_SHAPE_MESH)
            return bad("shape: must be a TARSUS_SHAPE_*, got " + std::to_string(c.shape));
        if (c.tag != TARSUS_TAG_WALKABLE && c.tag != TARSUS_TAG_FORBIDDEN)
            return bad("tag: must be a TARSUS_TAG_*, got " + std::to_string(c.tag));
        if (c.motion < TARSUS_MOTION_STATIC || c.motion > TARSUS_MOTION_USER)
            return bad("motion: must be a TARSUS_MOTION_*, got " + std::to_string(c.motion));
        world::ObstacleDesc d;
        d.shape = world::ObstacleShape(c.shape);
        d.tag = world::SurfaceTag(c.tag);
        d.half_extents_m = capi::toVec3(c.half_extents_m);
        d.radius_m = c.radius_m;
        d.half_height_m = c.half_height_m;
        if (std::string m = poseOf(c.position_ws, c.rotation_ws, d.pose_ws); !m.empty())
            return bad(m);
        if (d.shape == world::ObstacleShape::kMesh) {
            if (!c.mesh_positions && c.mesh_vertex_count > 0)
                return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "desc.mesh_positions is NULL");
            if (!c.mesh_indices && c.mesh_triangle_count > 0)
                return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "desc.mesh_indices is NULL");
            for (uint32_t i = 0; i < c.mesh_vertex_count; ++i)
                d.mesh.positions.push_back(capi::toVec3(c.mesh_positions + 3 * i));
            for (uint32_t i = 0; i < c.mesh_triangle_count; ++i)
                d.mesh.triangles.push_back(
                    {c.mesh_indices[3 * i], c.mesh_indices[3 * i + 1], c.mesh_indices[3 * i + 2]});
        }
        d.motion.kind = world::MotionKind(c.motion);
        d.motion.amplitude_ws = capi::toVec3(c.amplitude_ws);
        d.motion.period_s = c.period_s;
        d.motion.axis_ws = capi::toVec3(c.axis_ws);
        d.motion.angular_speed_rad_s = c.angular_speed_rad_s;
        if (d.motion.kind == world::MotionKind::kPath) {
            if (!c.path_ws && c.path_point_count > 0)
                return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "desc.path_ws is NULL");
            for (uint32_t i = 0; i < c.path_point_count; ++i)
                d.motion.path_ws.push_back(capi::toVec3(c.path_ws + 3 * i));
        }
        d.motion.speed_m_s = c.speed_m_s;
        d.motion.loop = c.loop != 0;
        auto id = world->state->world.addObstacle(d);
        if (!id) return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, id.error());
        world->state->dirty = true;
        if (out_id) *out_id = *id;
        return TARSUS_OK;
    });
}

tarsus_status tarsus_world_move_obstacle(tarsus_world* world, uint32_t id,
                                         const float position_ws[3], const float rotation_ws[4]) {
    constexpr const char* fn = "tarsus_world_move_obstacle";
    return guard(fn, [&]() -> tarsus_status {
        if (!world) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "world is NULL");
        if (!position_ws) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "position_ws is NULL");
        if (!rotation_ws) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "rotation_ws is NULL");
        world::World& w = world->state->world;
        if (id == world::World::kTerrainId || id >= w.geometryCount())
            return fail(TARSUS_ERROR_UNKNOWN_ID, fn,
                        "id: no obstacle " + std::to_string(id) +
                            (w.geometryCount() > 1 ? " (obstacles are 1 to " +
                                                         std::to_string(w.geometryCount() - 1) + ")"
                                                   : std::string(" (the world has no obstacles)")));
        if (!w.geometryMoves(id))
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn,
                        "id: obstacle " + std::to_string(id) +
                            " is static (baked); add it with motion TARSUS_MOTION_USER to move it "
                            "by hand");
        mat4 pose;
        if (std::string m = poseOf(position_ws, rotation_ws, pose); !m.empty())
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, m);
        if (Status s = w.setTransform(id, pose); !s)
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, s.error());
        world->state->dirty = true;
        return TARSUS_OK;
    });
}

tarsus_status tarsus_world_update(tarsus_world* world, double t_s) {
    constexpr const char* fn = "tarsus_world_update";
    return guard(fn, [&]() -> tarsus_status {
        if (!world) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "world is NULL");
        if (!std::isfinite(t_s))
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, "t_s: must be finite");
        world->state->world.update(float(t_s));
        world->state->dirty = true;
        return TARSUS_OK;
    });
}

tarsus_status tarsus_world_raycast(tarsus_world* world, const float origin_ws[3],
                                   const float direction_ws[3], float max_distance_m,
                                   tarsus_ray_hit* out) {
    constexpr const char* fn = "tarsus_world_raycast";
    return guard(fn, [&]() -> tarsus_status {
        if (!world) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "world is NULL");
        if (!origin_ws) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "origin_ws is NULL");
        if (!direction_ws) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "direction_ws is NULL");
        if (!capi::finite(origin_ws, 3))
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn,
                        "origin_ws: must be finite, got " + capi::formatVec(origin_ws, 3));
        const vec3 dir = capi::toVec3(direction_ws);
        if (!isFinite(dir) || !(glm::length(dir) > 1e-12f))
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn,
                        "direction_ws: must be finite and non-zero, got " +
                            capi::formatVec(direction_ws, 3));
        if (std::isnan(max_distance_m) || !(max_distance_m > 0.0f))
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn,
                        "max_distance_m: must be > 0, got " + capi::formatFloat(max_distance_m));
        world->state->commitIfDirty();
        world::Ray ray;
        ray.origin_ws = capi::toVec3(origin_ws);
        ray.direction_ws = glm::normalize(dir);
        ray.t_max_m = max_distance_m;
        const world::RayHit h = world->state->world.raycast(ray);
        tarsus_ray_hit c{};
        c.hit = h.hit ? 1 : 0;
        c.tag = int32_t(h.tag);
        c.geometry_id = h.geometry_id;
        c.distance_m = h.distance_m;
        capi::fromVec3(h.point_ws, c.point_ws);
        capi::fromVec3(h.normal_ws, c.normal_ws);
        return capi::writeSized(fn, "out", out, kRayHitMin, c);
    });
}

}  // extern "C"
