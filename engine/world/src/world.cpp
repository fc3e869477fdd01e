// World: terrain and obstacles in one Embree scene.
//
// Design note. Every geometry lives in its own small Embree scene (a "prototype") and
// is placed in the top-level scene by an instance whose Embree geometry id is the tarsus
// geometry id (rtcAttachGeometryByID). The terrain is a static, robust (watertight)
// triangle BVH built once; a moving obstacle only changes its instance transform, so a
// frame's rtcCommitScene rebuilds nothing but the top-level BVH over ~100 instances
// (low build quality, dynamic scene): microseconds instead of the 65-120 ms a full
// rebuild of a 520k-triangle terrain costs (DEPENDENCIES.md). Spheres are Embree
// sphere points; capsules a round linear curve plus a sphere point at each end (the
// union is a capsule whatever the curve's end-cap convention).
//
// Embree reports geometric normals in the instance's local space: fillHit() maps them
// with the instance's normal matrix, kept beside its transform in plain arrays read by
// every query. Queries allocate nothing and only read; one Embree device serves the
// whole process (a function-local static, never released).

#include "tarsus/world/world.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cstring>
#include <string>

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

// A scene holding one or more geometries, committed.
RTCScene newPrototype(RTCDevice dev, std::initializer_list<RTCGeometry> geoms, bool robust) {
    RTCScene s = rtcNewScene(dev);
    if (robust) rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    for (RTCGeometry g : geoms) {
        rtcCommitGeometry(g);
        rtcAttachGeometry(s, g);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(s);
    return s;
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

}  // namespace

struct World::Impl {
    struct Slot {
        RTCScene proto = nullptr;    // the geometry's own scene
        RTCGeometry inst = nullptr;  // its instance in the top scene
        mat4 pose0{1.0f};            // pose at t = 0
        Motion motion;
        bool dirty = true;  // transform changed since the last commit
    };
    RTCScene top = nullptr;
    std::vector<Slot> slots;  // by geometry id; [0] is the terrain (proto null if none)
    bool scene_dirty = true;

    ~Impl() {
        for (Slot& s : slots) {
            if (s.inst) rtcReleaseGeometry(s.inst);
            if (s.proto) rtcReleaseScene(s.proto);
        }
        if (top) rtcReleaseScene(top);
    }
};

World::World() : impl_(std::make_unique<Impl>()) {
    if (RTCDevice dev = device()) {
        impl_->top = rtcNewScene(dev);
        rtcSetSceneFlags(impl_->top, RTC_SCENE_FLAG_DYNAMIC);
        rtcSetSceneBuildQuality(impl_->top, RTC_BUILD_QUALITY_LOW);
    }
    impl_->slots.emplace_back();  // terrain slot, empty until setTerrain
    xfm_.emplace_back(1.0f);
    normal_.emplace_back(1.0f);
    tag_.push_back(SurfaceTag::kWalkable);
    moves_.push_back(0);
    commit();
}

World::~World() = default;

Status World::setTerrain(const TriangleMesh& mesh) {
    RTCDevice dev = device();
    if (!dev) return Error{"world: Embree could not create a device"};
    if (Status st = validateMesh(mesh, "terrain mesh"); !st) return st;
    Impl::Slot& s = impl_->slots[kTerrainId];
    if (s.inst) {
        rtcDetachGeometry(impl_->top, kTerrainId);
        rtcReleaseGeometry(s.inst);
        rtcReleaseScene(s.proto);
    }
    s.proto = newPrototype(dev, {newTriangleGeometry(dev, mesh)}, true);
    s.inst = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(s.inst, s.proto);
    const mat4 id(1.0f);
    rtcSetGeometryTransform(s.inst, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &id[0][0]);
    rtcCommitGeometry(s.inst);
    rtcAttachGeometryByID(impl_->top, s.inst, kTerrainId);
    s.dirty = false;
    terrain_tags_ = mesh.tags;
    impl_->scene_dirty = true;
    return {};
}

bool World::hasTerrain() const { return impl_->slots[kTerrainId].inst != nullptr; }

Result<uint32_t> World::addObstacle(const ObstacleDesc& d) {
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
    RTCGeometry g = nullptr;
    switch (d.shape) {
        case ObstacleShape::kBox:
            if (!(glm::min(d.half_extents_m.x, glm::min(d.half_extents_m.y, d.half_extents_m.z)) >
                  0.0f) ||
                !isFinite(d.half_extents_m))
                return bad("half_extents_m must be > 0");
            g = newTriangleGeometry(dev, makeBoxMesh(d.half_extents_m));
            break;
        case ObstacleShape::kSphere:
            if (!(d.radius_m > 0.0f) || !std::isfinite(d.radius_m))
                return bad("radius_m must be > 0");
            g = newSpheres(dev, {vec4(0.0f, 0.0f, 0.0f, d.radius_m)});
            break;
        case ObstacleShape::kCapsule: {
            if (!(d.radius_m > 0.0f) || !std::isfinite(d.radius_m))
                return bad("radius_m must be > 0");
            if (!(d.half_height_m >= 0.0f) || !std::isfinite(d.half_height_m))
                return bad("half_height_m must be >= 0");
            break;
        }
        case ObstacleShape::kMesh:
            if (Status st = validateMesh(d.mesh, "obstacle mesh"); !st) return Error{st.error()};
            g = newTriangleGeometry(dev, d.mesh);
            break;
    }
    Impl::Slot s;
    if (d.shape == ObstacleShape::kCapsule) {
        const float r = d.radius_m, hh = d.half_height_m;
        RTCGeometry curve = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
        auto* v = static_cast<vec4*>(rtcSetNewGeometryBuffer(curve, RTC_BUFFER_TYPE_VERTEX, 0,
                                                             RTC_FORMAT_FLOAT4, sizeof(vec4), 2));
        auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
            curve, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(uint32_t), 1));
        if (v) {
            v[0] = vec4(0.0f, -hh, 0.0f, r);
            v[1] = vec4(0.0f, hh, 0.0f, r);
        }
        if (idx) idx[0] = 0;
        RTCGeometry ends = newSpheres(dev, {vec4(0.0f, -hh, 0.0f, r), vec4(0.0f, hh, 0.0f, r)});
        s.proto =
            hh > 0.0f ? newPrototype(dev, {curve, ends}, false) : newPrototype(dev, {ends}, false);
        if (hh <= 0.0f) rtcReleaseGeometry(curve);
    } else {
        s.proto = newPrototype(dev, {g}, d.shape == ObstacleShape::kMesh);
    }
    s.pose0 = d.pose_ws;
    s.motion = d.motion;
    if (s.motion.kind == MotionKind::kRotation) s.motion.axis_ws = glm::normalize(s.motion.axis_ws);
    s.inst = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(s.inst, s.proto);
    const auto id = uint32_t(impl_->slots.size());
    rtcAttachGeometryByID(impl_->top, s.inst, id);
    impl_->slots.push_back(std::move(s));
    xfm_.push_back(d.pose_ws);
    normal_.push_back(glm::transpose(glm::inverse(mat3(d.pose_ws))));
    tag_.push_back(d.tag);
    moves_.push_back(d.motion.kind != MotionKind::kStatic);
    impl_->scene_dirty = true;
    return id;
}

Status World::setTransform(uint32_t id, const mat4& pose_ws) {
    if (id == kTerrainId || id >= xfm_.size())
        return Error{"world: setTransform: no obstacle with geometry id " + std::to_string(id)};
    if (!finiteMat(pose_ws) || std::abs(glm::determinant(mat3(pose_ws))) < 1e-12f)
        return Error{"world: setTransform: pose of obstacle " + std::to_string(id) +
                     " is not finite or singular"};
    xfm_[id] = pose_ws;
    normal_[id] = glm::transpose(glm::inverse(mat3(pose_ws)));
    moves_[id] = 1;
    impl_->slots[id].dirty = true;
    return {};
}

void World::update(float t_s) {
    for (uint32_t id = 1; id < xfm_.size(); ++id) {
        Impl::Slot& s = impl_->slots[id];
        if (s.motion.kind == MotionKind::kStatic || s.motion.kind == MotionKind::kUser) continue;
        xfm_[id] = motionPose(s.pose0, s.motion, t_s);
        normal_[id] = glm::transpose(glm::inverse(mat3(xfm_[id])));
        s.dirty = true;
    }
}

void World::commit() {
    if (!impl_->top) return;
    bool any = impl_->scene_dirty;
    for (uint32_t id = 1; id < xfm_.size(); ++id) {
        Impl::Slot& s = impl_->slots[id];
        if (!s.dirty) continue;
        rtcSetGeometryTransform(s.inst, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &xfm_[id][0][0]);
        rtcCommitGeometry(s.inst);
        s.dirty = false;
        any = true;
    }
    if (any) rtcCommitScene(impl_->top);
    impl_->scene_dirty = false;
}

SurfaceTag World::geometryTag(uint32_t id) const {
    return id < tag_.size() ? tag_[id] : SurfaceTag::kWalkable;
}

void World::fillHit(const Ray& ray, float tfar, uint32_t inst, uint32_t prim, vec3 ng,
                    RayHit& out) const {
    out = RayHit{};
    if (inst == RTC_INVALID_GEOMETRY_ID || inst >= xfm_.size()) return;
    out.hit = true;
    out.distance_m = tfar;
    out.point_ws = ray.origin_ws + ray.direction_ws * tfar;
    vec3 n = safeNormalize(normal_[inst] * ng, -ray.direction_ws);
    if (glm::dot(n, ray.direction_ws) > 0.0f) n = -n;
    out.normal_ws = n;
    out.geometry_id = inst;
    out.tag = inst == kTerrainId
                  ? (prim < terrain_tags_.size() ? terrain_tags_[prim] : SurfaceTag::kWalkable)
                  : tag_[inst];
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
        fillHit(ray, rh.ray.tfar, rh.hit.instID[0], rh.hit.primID,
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
            fillHit(rays[i], p.ray.tfar[i], p.hit.instID[0][i], p.hit.primID[i],
                    vec3(p.hit.Ng_x[i], p.hit.Ng_y[i], p.hit.Ng_z[i]), out[i]);
    }
}

void World::raycastBatch(std::span<const Ray> rays, std::span<RayHit> out) const {
    const size_t n = std::min(rays.size(), out.size());
    if (!impl_->top) {
        for (size_t i = 0; i < n; ++i) out[i] = RayHit{};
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
    Ray rays[5];
    capsuleRays(a_ws, b_ws, radius_m, rays);
    RayHit hits[5];
    raycastBatch(std::span<const Ray>(rays, 5), std::span<RayHit>(hits, 5));
    const float len = rays[0].t_max_m;
    for (const RayHit& h : hits) {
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

mat4 World::geometryTransform(uint32_t id) const {
    return id < xfm_.size() ? xfm_[id] : mat4(1.0f);
}

bool World::geometryMoves(uint32_t id) const { return id < moves_.size() && moves_[id] != 0; }

}  // namespace tarsus::world
