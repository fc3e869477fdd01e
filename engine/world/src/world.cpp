// World: terrain and obstacles in one Embree scene.
//
// Design note. The top-level scene holds five things, with fixed Embree ids:
//   0  an instance of the terrain's own scene (robust, high quality, built once);
//   1  an instance of the static-obstacle scene: one Embree geometry per static
//      obstacle, baked in world space (rebuilt only when a static obstacle is added);
//   2  the moving boxes and meshes, merged in one triangle geometry;
//   3  the moving spheres and capsule end caps, merged in one sphere-point geometry;
//   4  the moving capsule bodies, merged in one round-linear-curve geometry.
// The merged mover geometries use RTC_BUILD_QUALITY_REFIT: a frame rewrites their
// vertices in place and rtcCommitScene only refits them (the scene is DYNAMIC, so Embree
// keeps one BVH per geometry and leaves the terrain and statics alone). With 100 movers
// a commit costs tens of microseconds; one instance per mover would cost ~1 us per
// instance for the top-level rebuild alone (measured; see bench/results/world-bench.md).
// A refit BVH loosens as movers travel far from their first pose; adding or removing an
// obstacle rebuilds the mover geometries from scratch.
//
// Everything is in world space (both instances are identity), so Embree's geometric
// normals need no transform. Hits map back to tarsus geometry ids through small owner
// tables (primitive -> obstacle). Queries only read and allocate nothing; one Embree
// device serves the whole process (a function-local static, never released).

#include "tarsus/world/world.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

#include <glm/gtx/component_wise.hpp>

#include "ceiling_grid.h"
#include "tarsus/core/log.h"

namespace tarsus::world {
namespace {

void embreeError(void*, RTCError code, const char* message) {
    logWarning(std::string("Embree error ") + std::to_string(int(code)) + ": " +
               (message ? message : ""));
}

RTCDevice device() {
    static RTCDevice dev = [] {
        RTCDevice d = rtcNewDevice(nullptr);
        if (d) rtcSetDeviceErrorFunction(d, embreeError, nullptr);
        return d;
    }();
    return dev;
}

bool validRay(const Ray& r) {
    return isFinite(r.origin_ws) && isFinite(r.direction_ws) && r.t_max_m >= 0.0f &&
           glm::dot(r.direction_ws, r.direction_ws) > 0.0f;
}

bool finiteMat(const mat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

Status validateMesh(const TriangleMesh& m, const char* what) {
    if (m.triangles.empty()) return Error{std::string(what) + ": no triangles"};
    for (size_t i = 0; i < m.positions.size(); ++i)
        if (!isFinite(m.positions[i]))
            return Error{std::string(what) + ": vertex " + std::to_string(i) + " is not finite"};
    for (size_t i = 0; i < m.triangles.size(); ++i)
        for (uint32_t v : m.triangles[i])
            if (v >= m.positions.size())
                return Error{std::string(what) + ": triangle " + std::to_string(i) +
                             " uses vertex " + std::to_string(v) + " of " +
                             std::to_string(m.positions.size())};
    if (!m.tags.empty() && m.tags.size() != m.triangles.size())
        return Error{std::string(what) + ": " + std::to_string(m.tags.size()) + " tags for " +
                     std::to_string(m.triangles.size()) + " triangles"};
    return {};
}

RTCGeometry newTriangleGeometry(RTCDevice dev, const TriangleMesh& m) {
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree reads past the last vertex: its own buffers are padded, OpenMesh's are not.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.positions.size()));
    auto* t = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), m.triangles.size()));
    if (v) std::memcpy(v, m.positions.data(), m.positions.size() * sizeof(vec3));
    if (t) std::memcpy(t, m.triangles.data(), m.triangles.size() * 3 * sizeof(uint32_t));
    return g;
}

RTCGeometry newSpheres(RTCDevice dev, std::initializer_list<vec4> spheres) {
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* v = static_cast<vec4*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, sizeof(vec4), spheres.size()));
    if (v) std::copy(spheres.begin(), spheres.end(), v);
    return g;
}

// Transform of a scripted motion at time t (allocation-free).
mat4 motionPose(const mat4& pose0, const Motion& m, float t) {
    switch (m.kind) {
        case MotionKind::kBackAndForth: {
            const float s = std::sin(kTwoPi * t / m.period_s);
            mat4 out = pose0;
            out[3] += vec4(m.amplitude_ws * s, 0.0f);
            return out;
        }
        case MotionKind::kRotation: {
            const mat4 r = glm::mat4_cast(glm::angleAxis(m.angular_speed_rad_s * t, m.axis_ws));
            mat4 out = r * pose0;
            out[3] = pose0[3];  // about its own origin
            return out;
        }
        case MotionKind::kPath: {
            const size_t n = m.path_ws.size();
            float total = 0.0f;
            for (size_t i = 0; i + 1 < n; ++i)
                total += glm::length(m.path_ws[i + 1] - m.path_ws[i]);
            const float closing = m.loop ? glm::length(m.path_ws[0] - m.path_ws[n - 1]) : 0.0f;
            const float cycle = m.loop ? total + closing : 2.0f * total;
            float s = cycle > 0.0f ? std::fmod(std::max(0.0f, m.speed_m_s * t), cycle) : 0.0f;
            if (!m.loop && s > total) s = cycle - s;  // coming back
            vec3 p = m.path_ws[0];
            const size_t segments = m.loop ? n : n - 1;
            for (size_t i = 0; i < segments; ++i) {
                const vec3 a = m.path_ws[i], b = m.path_ws[(i + 1) % n];
                const float len = glm::length(b - a);
                if (s <= len || i + 1 == segments) {
                    p = len > 0.0f ? a + (b - a) * std::min(1.0f, s / len) : b;
                    break;
                }
                s -= len;
            }
            mat4 out = pose0;
            out[3] = vec4(p, 1.0f);
            return out;
        }
        case MotionKind::kStatic:
        case MotionKind::kUser: break;
    }
    return pose0;
}

// Fixed ids in the top-level scene.
constexpr uint32_t kTerrainInst = 0, kStaticsInst = 1, kMoverTris = 2, kMoverSpheres = 3,
                   kMoverCurves = 4;

RTCScene newScene(RTCDevice dev, RTCSceneFlags flags, RTCBuildQuality quality) {
    RTCScene s = rtcNewScene(dev);
    rtcSetSceneFlags(s, flags);
    rtcSetSceneBuildQuality(s, quality);
    return s;
}

RTCGeometry newInstance(RTCDevice dev, RTCScene of) {
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, of);
    const mat4 id(1.0f);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &id[0][0]);
    rtcCommitGeometry(g);
    return g;
}

float radiusScale(const mat4& m) { return glm::length(vec3(m[0])); }

}  // namespace

struct World::Impl {
    struct Obstacle {
        ObstacleShape shape = ObstacleShape::kBox;
        bool dynamic = false;
        Motion motion;
        mat4 pose0{1.0f};
        TriangleMesh local;  // box or mesh, local coordinates
        float radius_m = 0.0f, half_height_m = 0.0f;
        vec3 bound_center_ls{0.0f};  // bounding sphere in local coordinates
        float bound_radius_ls = 0.0f;
        uint32_t first_vertex = 0, first_sphere = 0, first_curve_vertex = 0;  // in mover buffers
        bool dirty = true;
    };
    RTCScene top = nullptr, terrain = nullptr, statics = nullptr;
    RTCGeometry terrain_inst = nullptr, statics_inst = nullptr;
    RTCGeometry movers[3] = {nullptr, nullptr, nullptr};  // tris, spheres, curves
    vec3* tri_vertices = nullptr;
    vec4* sphere_vertices = nullptr;
    vec4* curve_vertices = nullptr;
    std::vector<Obstacle> obstacles;                             // geometry id - 1
    std::vector<uint32_t> static_owner;                          // statics geomID -> geometry id
    std::vector<uint32_t> tri_owner, sphere_owner, curve_owner;  // mover primID -> geometry id
    bool statics_dirty = false, layout_dirty = false, scene_dirty = true;
    // The broad phase of boxClear: the static geometry's ceiling over x-z, the static
    // obstacles' world bounds (to rebuild it with a new terrain), and the bounds of every
    // moving obstacle's bounding sphere at the last commit.
    CeilingGrid ceiling;
    std::vector<vec3> static_lo, static_hi;
    std::vector<vec3> mover_lo, mover_hi;   // each moving obstacle's world bounds
    vec3 movers_lo{0.0f}, movers_hi{0.0f};  // and theirs together
    bool any_movers = false;

    ~Impl() {
        for (RTCGeometry g : {terrain_inst, statics_inst, movers[0], movers[1], movers[2]})
            if (g) rtcReleaseGeometry(g);
        for (RTCScene s : {top, terrain, statics})
            if (s) rtcReleaseScene(s);
    }
    void rebuildMovers(RTCDevice dev);
    void writeMover(const Obstacle& o, const mat4& xfm);
};

void World::Impl::rebuildMovers(RTCDevice dev) {
    for (uint32_t k = 0; k < 3; ++k)
        if (movers[k]) {
            rtcDetachGeometry(top, kMoverTris + k);
            rtcReleaseGeometry(movers[k]);
            movers[k] = nullptr;
        }
    tri_owner.clear();
    sphere_owner.clear();
    curve_owner.clear();
    size_t nv = 0, ns = 0, nc = 0;
    for (size_t i = 0; i < obstacles.size(); ++i) {
        Obstacle& o = obstacles[i];
        if (!o.dynamic) continue;
        const auto id = uint32_t(i + 1);
        o.dirty = true;
        o.first_vertex = uint32_t(nv);
        o.first_sphere = uint32_t(ns);
        o.first_curve_vertex = uint32_t(nc);
        if (o.shape == ObstacleShape::kBox || o.shape == ObstacleShape::kMesh) {
            nv += o.local.positions.size();
            tri_owner.insert(tri_owner.end(), o.local.triangles.size(), id);
        } else if (o.shape == ObstacleShape::kSphere) {
            ns += 1;
            sphere_owner.push_back(id);
        } else {
            ns += 2;
            sphere_owner.insert(sphere_owner.end(), 2, id);
            if (o.half_height_m > 0.0f) {
                nc += 2;
                curve_owner.push_back(id);
            }
        }
    }
    auto attach = [&](uint32_t k, RTCGeometry g) {
        rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_REFIT);
        movers[k] = g;
        rtcAttachGeometryByID(top, g, kMoverTris + k);
    };
    if (!tri_owner.empty()) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        tri_vertices = static_cast<vec3*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, sizeof(vec3), nv));
        auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), tri_owner.size()));
        size_t t = 0;
        for (const Obstacle& o : obstacles)
            if (o.dynamic && !o.local.triangles.empty())
                for (const auto& tri : o.local.triangles)
                    for (uint32_t v : tri) idx[t++] = o.first_vertex + v;
        attach(0, g);
    }
    if (!sphere_owner.empty()) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
        sphere_vertices = static_cast<vec4*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, sizeof(vec4), ns));
        attach(1, g);
    }
    if (!curve_owner.empty()) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
        curve_vertices = static_cast<vec4*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, sizeof(vec4), nc));
        auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(uint32_t), curve_owner.size()));
        size_t c = 0;
        for (const Obstacle& o : obstacles)
            if (o.dynamic && o.shape == ObstacleShape::kCapsule && o.half_height_m > 0.0f)
                idx[c++] = o.first_curve_vertex;
        attach(2, g);
    }
    layout_dirty = false;
}

// Writes one mover's world-space primitives into the merged buffers.
void World::Impl::writeMover(const Obstacle& o, const mat4& m) {
    switch (o.shape) {
        case ObstacleShape::kBox:
        case ObstacleShape::kMesh:
            for (size_t i = 0; i < o.local.positions.size(); ++i)
                tri_vertices[o.first_vertex + i] = vec3(m * vec4(o.local.positions[i], 1.0f));
            break;
        case ObstacleShape::kSphere:
            sphere_vertices[o.first_sphere] = vec4(vec3(m[3]), o.radius_m * radiusScale(m));
            break;
        case ObstacleShape::kCapsule: {
            const float r = o.radius_m * radiusScale(m);
            const vec4 a(vec3(m * vec4(0.0f, -o.half_height_m, 0.0f, 1.0f)), r);
            const vec4 b(vec3(m * vec4(0.0f, o.half_height_m, 0.0f, 1.0f)), r);
            sphere_vertices[o.first_sphere] = a;
            sphere_vertices[o.first_sphere + 1] = b;
            if (o.half_height_m > 0.0f) {
                curve_vertices[o.first_curve_vertex] = a;
                curve_vertices[o.first_curve_vertex + 1] = b;
            }
            break;
        }
    }
}

World::World() : impl_(std::make_unique<Impl>()) {
    if (RTCDevice dev = device()) {
        // ROBUST: watertight mover triangles (rays through box edges do not slip through).
        impl_->top = newScene(dev, RTCSceneFlags(RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST),
                              RTC_BUILD_QUALITY_LOW);
        impl_->statics = newScene(dev, RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_HIGH);
    }
    xfm_.emplace_back(1.0f);  // terrain slot
    tag_.push_back(SurfaceTag::kWalkable);
    moves_.push_back(0);
    commit();
}

World::~World() = default;

Status World::setTerrain(const TriangleMesh& mesh) {
    ++static_version_;
    RTCDevice dev = device();
    if (!dev || !impl_->top) return Error{"world: Embree could not create a device"};
    if (Status st = validateMesh(mesh, "terrain mesh"); !st) return st;
    if (impl_->terrain_inst) {
        rtcDetachGeometry(impl_->top, kTerrainInst);
        rtcReleaseGeometry(impl_->terrain_inst);
        rtcReleaseScene(impl_->terrain);
    }
    impl_->terrain = newScene(dev, RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = newTriangleGeometry(dev, mesh);
    rtcCommitGeometry(g);
    rtcAttachGeometry(impl_->terrain, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(impl_->terrain);
    impl_->terrain_inst = newInstance(dev, impl_->terrain);
    rtcAttachGeometryByID(impl_->top, impl_->terrain_inst, kTerrainInst);
    terrain_tags_ = mesh.tags;
    impl_->scene_dirty = true;
    CeilingGrid& cg = impl_->ceiling;
    cg.reset(mesh.positions);
    for (const auto& t : mesh.triangles)
        cg.addTriangle(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
    for (size_t i = 0; i < impl_->static_lo.size(); ++i)
        cg.addBox(impl_->static_lo[i], impl_->static_hi[i]);
    return {};
}

Result<uint32_t> World::addObstacle(const ObstacleDesc& d) {
    if (d.motion.kind == MotionKind::kStatic) ++static_version_;
    RTCDevice dev = device();
    if (!dev) return Error{"world: Embree could not create a device"};
    auto bad = [](const std::string& m) { return Error{"obstacle: " + m}; };
    if (!finiteMat(d.pose_ws)) return bad("pose_ws is not finite");
    if (std::abs(glm::determinant(mat3(d.pose_ws))) < 1e-12f) return bad("pose_ws is singular");
    const Motion& m = d.motion;
    if (m.kind == MotionKind::kBackAndForth && (!(m.period_s > 0.0f) || !isFinite(m.amplitude_ws)))
        return bad("back-and-forth motion needs period_s > 0 and a finite amplitude_ws");
    if (m.kind == MotionKind::kRotation &&
        (!std::isfinite(m.angular_speed_rad_s) || !(glm::length(m.axis_ws) > 1e-6f) ||
         !isFinite(m.axis_ws)))
        return bad("rotation motion needs a non-zero axis_ws and a finite angular_speed_rad_s");
    if (m.kind == MotionKind::kPath) {
        if (m.path_ws.size() < 2) return bad("path motion needs at least 2 points in path_ws");
        if (!(m.speed_m_s >= 0.0f) || !std::isfinite(m.speed_m_s))
            return bad("path speed_m_s must be >= 0");
        for (const vec3& p : m.path_ws)
            if (!isFinite(p)) return bad("path_ws has a non-finite point");
    }
    Impl::Obstacle o;
    o.shape = d.shape;
    o.dynamic = m.kind != MotionKind::kStatic;
    o.motion = m;
    if (m.kind == MotionKind::kRotation) o.motion.axis_ws = glm::normalize(m.axis_ws);
    o.pose0 = d.pose_ws;
    o.radius_m = d.radius_m;
    o.half_height_m = d.half_height_m;
    switch (d.shape) {
        case ObstacleShape::kBox:
            if (!(glm::min(d.half_extents_m.x, glm::min(d.half_extents_m.y, d.half_extents_m.z)) >
                  0.0f) ||
                !isFinite(d.half_extents_m))
                return bad("half_extents_m must be > 0");
            o.local = makeBoxMesh(d.half_extents_m);
            break;
        case ObstacleShape::kSphere:
            if (!(d.radius_m > 0.0f) || !std::isfinite(d.radius_m))
                return bad("radius_m must be > 0");
            break;
        case ObstacleShape::kCapsule:
            if (!(d.radius_m > 0.0f) || !std::isfinite(d.radius_m))
                return bad("radius_m must be > 0");
            if (!(d.half_height_m >= 0.0f) || !std::isfinite(d.half_height_m))
                return bad("half_height_m must be >= 0");
            break;
        case ObstacleShape::kMesh:
            if (Status st = validateMesh(d.mesh, "obstacle mesh"); !st) return Error{st.error()};
            o.local.positions = d.mesh.positions;
            o.local.triangles = d.mesh.triangles;
            break;
    }
    const auto id = uint32_t(xfm_.size());
    if (o.dynamic) {
        impl_->layout_dirty = true;
        switch (o.shape) {
            case ObstacleShape::kBox: o.bound_radius_ls = glm::length(d.half_extents_m); break;
            case ObstacleShape::kSphere: o.bound_radius_ls = o.radius_m; break;
            case ObstacleShape::kCapsule: o.bound_radius_ls = o.radius_m + o.half_height_m; break;
            case ObstacleShape::kMesh: {
                vec3 lo(1e30f), hi(-1e30f);
                for (const vec3& v : o.local.positions) {
                    lo = glm::min(lo, v);
                    hi = glm::max(hi, v);
                }
                o.bound_center_ls = 0.5f * (lo + hi);
                o.bound_radius_ls = 0.5f * glm::length(hi - lo);
                break;
            }
        }
        MovingHazard h;
        h.geometry_id = id;
        h.tag = d.tag;
        hazards_.push_back(h);
        hazard_last_xfm_.push_back(d.pose_ws);
    } else {
        // Baked in world space into the static scene: one Embree geometry per obstacle.
        RTCGeometry g = nullptr;
        const mat4& p = d.pose_ws;
        vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
        if (o.shape == ObstacleShape::kBox || o.shape == ObstacleShape::kMesh) {
            TriangleMesh w = o.local;
            w.transform(p);
            for (const vec3& v : w.positions) {
                lo = glm::min(lo, v);
                hi = glm::max(hi, v);
            }
            g = newTriangleGeometry(dev, w);
        } else {
            const float r = o.radius_m * radiusScale(p);
            const vec3 a = vec3(p * vec4(0.0f, -o.half_height_m, 0.0f, 1.0f));
            const vec3 b = vec3(p * vec4(0.0f, o.half_height_m, 0.0f, 1.0f));
            lo = glm::min(a, b) - vec3(r);
            hi = glm::max(a, b) + vec3(r);
            if (o.shape == ObstacleShape::kSphere) {
                g = newSpheres(dev, {vec4(vec3(p[3]), r)});
            } else {
                g = newSpheres(dev, {vec4(a, r), vec4(b, r)});
                if (o.half_height_m > 0.0f) {  // the body as a second geometry of the same owner
                    RTCGeometry c = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
                    auto* v = static_cast<vec4*>(rtcSetNewGeometryBuffer(
                        c, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, sizeof(vec4), 2));
                    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
                        c, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(uint32_t), 1));
                    v[0] = vec4(a, r);
                    v[1] = vec4(b, r);
                    idx[0] = 0;
                    rtcCommitGeometry(c);
                    impl_->static_owner.resize(rtcAttachGeometry(impl_->statics, c) + 1, 0);
                    impl_->static_owner.back() = id;
                    rtcReleaseGeometry(c);
                }
            }
        }
        rtcCommitGeometry(g);
        const uint32_t gid = rtcAttachGeometry(impl_->statics, g);
        rtcReleaseGeometry(g);
        if (impl_->static_owner.size() <= gid) impl_->static_owner.resize(gid + 1, 0);
        impl_->static_owner[gid] = id;
        impl_->statics_dirty = true;
        impl_->static_lo.push_back(lo);
        impl_->static_hi.push_back(hi);
        impl_->ceiling.addBox(lo, hi);
    }
    impl_->obstacles.push_back(std::move(o));
    xfm_.push_back(d.pose_ws);
    tag_.push_back(d.tag);
    moves_.push_back(d.motion.kind != MotionKind::kStatic);
    return id;
}

Status World::setTransform(uint32_t id, const mat4& pose_ws) {
    if (id == kTerrainId || id >= xfm_.size())
        return Error{"world: setTransform: no obstacle with geometry id " + std::to_string(id)};
    Impl::Obstacle& o = impl_->obstacles[id - 1];
    if (!o.dynamic)
        return Error{"world: setTransform: obstacle " + std::to_string(id) +
                     " is static (baked); create it with MotionKind::kUser to move it by hand"};
    if (!finiteMat(pose_ws) || std::abs(glm::determinant(mat3(pose_ws))) < 1e-12f)
        return Error{"world: setTransform: pose of obstacle " + std::to_string(id) +
                     " is not finite or singular"};
    xfm_[id] = pose_ws;
    o.dirty = true;
    return {};
}

namespace {

// The rotation part of an affine pose, orthonormalised (Gram-Schmidt).
mat3 rotationPart(const mat4& m) {
    const vec3 x = safeNormalize(vec3(m[0]), vec3(1, 0, 0));
    vec3 y = vec3(m[1]) - x * glm::dot(x, vec3(m[1]));
    y = safeNormalize(y, anyPerpendicular(x));
    return mat3(x, y, glm::cross(x, y));
}

// Angular velocity of the rotation from pose a to pose b over dt. unit: radian/second
vec3 angularVelocity(const mat4& a, const mat4& b, float dt) {
    quat q = glm::normalize(glm::quat_cast(rotationPart(b) * glm::transpose(rotationPart(a))));
    if (q.w < 0.0f) q = -q;
    const vec3 v(q.x, q.y, q.z);
    const float s = glm::length(v);
    if (!(s > 1e-9f) || !(dt > 0.0f)) return vec3(0.0f);
    return v / s * (2.0f * std::atan2(s, q.w) / dt);
}

}  // namespace

void World::update(float t_s) {
    for (uint32_t id = 1; id < xfm_.size(); ++id) {
        Impl::Obstacle& o = impl_->obstacles[id - 1];
        if (o.motion.kind == MotionKind::kStatic || o.motion.kind == MotionKind::kUser) continue;
        xfm_[id] = motionPose(o.pose0, o.motion, t_s);
        o.dirty = true;
    }
    // Velocities: scripted motions by a central difference at t_s, hand-moved ones between
    // this update and the last.
    constexpr float kH = 1e-3f;  // unit: second
    const float since = updated_ ? t_s - last_update_s_ : 0.0f;
    for (size_t k = 0; k < hazards_.size(); ++k) {
        MovingHazard& h = hazards_[k];
        const Impl::Obstacle& o = impl_->obstacles[h.geometry_id - 1];
        const vec3 c = o.bound_center_ls;
        mat4 a = hazard_last_xfm_[k], b = xfm_[h.geometry_id];
        float dt = since;
        if (o.motion.kind != MotionKind::kUser) {
            a = motionPose(o.pose0, o.motion, t_s - kH);
            b = motionPose(o.pose0, o.motion, t_s + kH);
            dt = 2.0f * kH;
        }
        h.velocity_ws = vec3(0.0f);
        h.angular_velocity_ws = vec3(0.0f);
        if (dt > 0.0f && std::isfinite(dt)) {
            const vec3 v = (vec3(b * vec4(c, 1.0f)) - vec3(a * vec4(c, 1.0f))) / dt;
            const vec3 w = angularVelocity(a, b, dt);
            if (isFinite(v) && isFinite(w)) {
                h.velocity_ws = v;
                h.angular_velocity_ws = w;
            }
        }
        hazard_last_xfm_[k] = xfm_[h.geometry_id];
    }
    last_update_s_ = t_s;
    updated_ = true;
}

void World::commit() {
    Impl& im = *impl_;
    im.any_movers = !hazards_.empty();
    im.movers_lo = vec3(std::numeric_limits<float>::max());
    im.movers_hi = -im.movers_lo;
    im.mover_lo.resize(hazards_.size());
    im.mover_hi.resize(hazards_.size());
    for (size_t k = 0; k < hazards_.size(); ++k) {
        MovingHazard& h = hazards_[k];
        const Impl::Obstacle& o = im.obstacles[h.geometry_id - 1];
        const mat4& x = xfm_[h.geometry_id];
        h.center_ws = vec3(x * vec4(o.bound_center_ls, 1.0f));
        h.radius_m = o.bound_radius_ls * std::max({glm::length(vec3(x[0])), glm::length(vec3(x[1])),
                                                   glm::length(vec3(x[2]))});
        // For boxClear, the world bounds of the local bounding cube, which hold under any
        // affine pose (a sheared one stretches points past the sphere above).
        const vec3 r = o.bound_radius_ls *
                       (glm::abs(vec3(x[0])) + glm::abs(vec3(x[1])) + glm::abs(vec3(x[2])));
        im.mover_lo[k] = h.center_ws - r;
        im.mover_hi[k] = h.center_ws + r;
        im.movers_lo = glm::min(im.movers_lo, im.mover_lo[k]);
        im.movers_hi = glm::max(im.movers_hi, im.mover_hi[k]);
    }
    RTCDevice dev = device();
    if (!im.top || !dev) return;
    bool changed = im.scene_dirty;
    if (im.statics_dirty) {
        rtcCommitScene(im.statics);
        if (!im.statics_inst) {
            im.statics_inst = newInstance(dev, im.statics);
            rtcAttachGeometryByID(im.top, im.statics_inst, kStaticsInst);
        } else {
            rtcCommitGeometry(im.statics_inst);
        }
        im.statics_dirty = false;
        changed = true;
    }
    const bool fresh = im.layout_dirty;
    if (im.layout_dirty) im.rebuildMovers(dev);
    bool moved[3] = {fresh, fresh, fresh};
    for (uint32_t id = 1; id < xfm_.size(); ++id) {
        Impl::Obstacle& o = im.obstacles[id - 1];
        if (!o.dynamic || !o.dirty) continue;
        im.writeMover(o, xfm_[id]);
        o.dirty = false;
        const bool tris = o.shape == ObstacleShape::kBox || o.shape == ObstacleShape::kMesh;
        moved[0] |= tris;
        moved[1] |= !tris;
        moved[2] |= o.shape == ObstacleShape::kCapsule;
    }
    for (uint32_t k = 0; k < 3; ++k)
        if (moved[k] && im.movers[k]) {
            rtcUpdateGeometryBuffer(im.movers[k], RTC_BUFFER_TYPE_VERTEX, 0);
            rtcCommitGeometry(im.movers[k]);
            changed = true;
        }
    if (changed) rtcCommitScene(im.top);
    im.scene_dirty = false;
}

SurfaceTag World::geometryTag(uint32_t id) const {
    return id < tag_.size() ? tag_[id] : SurfaceTag::kWalkable;
}

bool World::hasTerrain() const { return impl_->terrain_inst != nullptr; }

void World::fillHit(const Ray& ray, float tfar, uint32_t inst, uint32_t geom, uint32_t prim,
                    vec3 ng, RayHit& out) const {
    out = RayHit{};
    const Impl& im = *impl_;
    uint32_t id = kNoGeometry;
    auto owner = [](const std::vector<uint32_t>& table, uint32_t i) {
        return i < table.size() ? table[i] : kNoGeometry;
    };
    if (inst == kTerrainInst)
        id = kTerrainId;
    else if (inst == kStaticsInst)
        id = owner(im.static_owner, geom);
    else if (geom == kMoverTris)
        id = owner(im.tri_owner, prim);
    else if (geom == kMoverSpheres)
        id = owner(im.sphere_owner, prim);
    else if (geom == kMoverCurves)
        id = owner(im.curve_owner, prim);
    if (id >= xfm_.size()) return;
    out.hit = true;
    out.distance_m = tfar;
    out.point_ws = ray.origin_ws + ray.direction_ws * tfar;
    vec3 n = safeNormalize(ng, -ray.direction_ws);
    if (glm::dot(n, ray.direction_ws) > 0.0f) n = -n;
    out.normal_ws = n;
    out.geometry_id = id;
    out.tag = id == kTerrainId
                  ? (prim < terrain_tags_.size() ? terrain_tags_[prim] : SurfaceTag::kWalkable)
                  : tag_[id];
}

RayHit World::raycast(const Ray& ray) const {
    RayHit out;
    if (!impl_->top || !validRay(ray)) return out;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = ray.origin_ws.x;
    rh.ray.org_y = ray.origin_ws.y;
    rh.ray.org_z = ray.origin_ws.z;
    rh.ray.dir_x = ray.direction_ws.x;
    rh.ray.dir_y = ray.direction_ws.y;
    rh.ray.dir_z = ray.direction_ws.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = ray.t_max_m;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->top, &ctx, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
        fillHit(ray, rh.ray.tfar, rh.hit.instID[0], rh.hit.geomID, rh.hit.primID,
                vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), out);
    return out;
}

namespace {
template <int N, class Packet>
void intersectN(RTCScene scene, const int* valid, RTCIntersectContext* ctx, Packet* p) {
    if constexpr (N == 4) rtcIntersect4(valid, scene, ctx, p);
    if constexpr (N == 8) rtcIntersect8(valid, scene, ctx, p);
    if constexpr (N == 16) rtcIntersect16(valid, scene, ctx, p);
}
}  // namespace

template <int N, class Packet>
void World::intersectPacket(const Ray* rays, RayHit* out, int count) const {
    alignas(64) Packet p;
    alignas(64) int valid[N];
    for (int i = 0; i < N; ++i) {
        const bool ok = i < count && validRay(rays[i]);
        valid[i] = ok ? -1 : 0;
        const Ray& r = rays[i < count ? i : 0];
        p.ray.org_x[i] = ok ? r.origin_ws.x : 0.0f;
        p.ray.org_y[i] = ok ? r.origin_ws.y : 0.0f;
        p.ray.org_z[i] = ok ? r.origin_ws.z : 0.0f;
        p.ray.dir_x[i] = ok ? r.direction_ws.x : 0.0f;
        p.ray.dir_y[i] = ok ? r.direction_ws.y : -1.0f;
        p.ray.dir_z[i] = ok ? r.direction_ws.z : 0.0f;
        p.ray.tnear[i] = 0.0f;
        p.ray.tfar[i] = ok ? r.t_max_m : 0.0f;
        p.ray.time[i] = 0.0f;
        p.ray.mask[i] = 0xFFFFFFFFu;
        p.ray.id[i] = unsigned(i);
        p.ray.flags[i] = 0;
        p.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        p.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // batches are clustered candidates
    intersectN<N>(impl_->top, valid, &ctx, &p);
    for (int i = 0; i < count; ++i) {
        out[i] = RayHit{};
        if (valid[i] && p.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID)
            fillHit(rays[i], p.ray.tfar[i], p.hit.instID[0][i], p.hit.geomID[i], p.hit.primID[i],
                    vec3(p.hit.Ng_x[i], p.hit.Ng_y[i], p.hit.Ng_z[i]), out[i]);
    }
}

void World::raycastBatch(std::span<const Ray> rays, std::span<RayHit> out) const {
    const size_t n = std::min(rays.size(), out.size());
    if (!impl_->top) {
        for (size_t i = 0; i < n; ++i) out[i] = RayHit{};
        return;
    }
    if (n <= 2) {
        // One or two rays are traced alone: a packet of four costs more than two rays.
        for (size_t i = 0; i < n; ++i) out[i] = raycast(rays[i]);
        return;
    }
    size_t i = 0;
    for (; i + 8 < n; i += 16)
        intersectPacket<16, RTCRayHit16>(&rays[i], &out[i], int(std::min<size_t>(16, n - i)));
    if (i + 4 < n)
        intersectPacket<8, RTCRayHit8>(&rays[i], &out[i], int(n - i));
    else if (i < n)
        intersectPacket<4, RTCRayHit4>(&rays[i], &out[i], int(n - i));
}

Clearance World::segmentClearance(const vec3& a_ws, const vec3& b_ws, float radius_m) const {
    Clearance c;
    Ray rays[kCapsuleRays];
    const int n = capsuleRays(a_ws, b_ws, radius_m, rays);
    RayHit hits[kCapsuleRays];
    raycastBatch(std::span<const Ray>(rays, size_t(n)), std::span<RayHit>(hits, size_t(n)));
    const float len = rays[0].t_max_m;
    for (const RayHit& h : std::span<const RayHit>(hits, size_t(n))) {
        if (!h.hit) continue;
        const float f = len > 0.0f ? h.distance_m / len : 0.0f;
        if (c.clear || f < c.hit_fraction) {
            c.clear = false;
            c.hit_fraction = f;
            c.tag = h.tag;
            c.geometry_id = h.geometry_id;
        }
    }
    return c;
}

bool World::boxClear(const vec3& lo_in, const vec3& hi_in) const {
    const Impl& im = *impl_;
    if (!im.top) return true;  // no scene: nothing is ever hit
    // Grown by what the bounds and Embree's hits round away (a surface within a float step
    // of the box counts as inside it).
    const vec3 grow(1e-4f +
                    1e-6f * std::max(glm::compMax(glm::abs(lo_in)), glm::compMax(glm::abs(hi_in))));
    const vec3 lo_ws = lo_in - grow, hi_ws = hi_in + grow;
    const auto overlaps = [&](const vec3& lo, const vec3& hi) {
        return glm::all(glm::lessThanEqual(lo, hi_ws)) && glm::all(glm::lessThanEqual(lo_ws, hi));
    };
    // Bounds that are not finite overlap everything.
    const auto finite = [](const vec3& lo, const vec3& hi) { return isFinite(lo) && isFinite(hi); };
    if (im.any_movers &&
        (!finite(im.movers_lo, im.movers_hi) || overlaps(im.movers_lo, im.movers_hi))) {
        for (size_t k = 0; k < im.mover_lo.size(); ++k)
            if (!finite(im.mover_lo[k], im.mover_hi[k]) || overlaps(im.mover_lo[k], im.mover_hi[k]))
                return false;
    }
    return im.ceiling.boxClear(lo_ws, hi_ws);
}

bool World::segmentClear(const vec3& a_ws, const vec3& b_ws, float radius_m) const {
    if (!impl_->top) return true;
    Ray rays[kCapsuleRays];
    const int n = capsuleRays(a_ws, b_ws, radius_m, rays);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (n == 1) {
        // An axis alone (radius 0): one ray, traced alone (a packet would carry seven
        // idle lanes through the traversal).
        if (!validRay(rays[0])) return true;
        RTCRay r;
        r.org_x = rays[0].origin_ws.x;
        r.org_y = rays[0].origin_ws.y;
        r.org_z = rays[0].origin_ws.z;
        r.dir_x = rays[0].direction_ws.x;
        r.dir_y = rays[0].direction_ws.y;
        r.dir_z = rays[0].direction_ws.z;
        r.tnear = 0.0f;
        r.tfar = rays[0].t_max_m;
        r.time = 0.0f;
        r.mask = 0xFFFFFFFFu;
        r.id = 0;
        r.flags = 0;
        rtcOccluded1(impl_->top, &ctx, &r);
        return !(r.tfar < 0.0f);
    }
    static_assert(kCapsuleRays <= 8, "a capsule's rays fit one packet of 8");
    alignas(32) RTCRay8 p;
    alignas(32) int valid[8];
    for (int i = 0; i < 8; ++i) {
        const bool ok = i < n && validRay(rays[i]);
        valid[i] = ok ? -1 : 0;
        const Ray& r = rays[i < n ? i : 0];
        p.org_x[i] = ok ? r.origin_ws.x : 0.0f;
        p.org_y[i] = ok ? r.origin_ws.y : 0.0f;
        p.org_z[i] = ok ? r.origin_ws.z : 0.0f;
        p.dir_x[i] = ok ? r.direction_ws.x : 0.0f;
        p.dir_y[i] = ok ? r.direction_ws.y : -1.0f;
        p.dir_z[i] = ok ? r.direction_ws.z : 0.0f;
        p.tnear[i] = 0.0f;
        p.tfar[i] = ok ? r.t_max_m : 0.0f;
        p.time[i] = 0.0f;
        p.mask[i] = 0xFFFFFFFFu;
        p.id[i] = unsigned(i);
        p.flags[i] = 0;
    }
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // parallel rays around one axis
    rtcOccluded8(valid, impl_->top, &ctx, &p);
    // Embree marks an occluded ray by setting its tfar to -inf.
    for (int i = 0; i < n; ++i)
        if (valid[i] && p.tfar[i] < 0.0f) return false;
    return true;
}

mat4 World::geometryTransform(uint32_t id) const {
    return id < xfm_.size() ? xfm_[id] : mat4(1.0f);
}

bool World::geometryMoves(uint32_t id) const { return id < moves_.size() && moves_[id] != 0; }

}  // namespace tarsus::world
