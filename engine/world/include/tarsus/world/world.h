#pragma once
// World: the Embree-backed GroundQuery. It owns the terrain and the obstacles.
//
// Frame protocol (single writer, many readers):
//   world.update(t_s);   // scripted motions -> new transforms (or setTransform by hand)
//   world.commit();      // pushes them to Embree; microseconds with 100 movers
//   ... parallel part of the frame: raycast / raycastBatch / segmentClearance from any
//       number of threads; nothing may call update/setTransform/commit meanwhile.
// Queries on a world that was changed but not committed see the last committed state
// for Embree and may see the new transforms: always commit after changing.

#include <memory>
#include <vector>

#include "tarsus/core/result.h"
#include "tarsus/world/ground_query.h"
#include "tarsus/world/triangle_mesh.h"

namespace tarsus::world {

enum class ObstacleShape : uint8_t {
    kBox = 0,      ///< half_extents_m around the local origin
    kSphere = 1,   ///< radius_m around the local origin
    kCapsule = 2,  ///< radius_m around the local segment (0, ±half_height_m, 0)
    kMesh = 3,     ///< any TriangleMesh, in local coordinates
};

enum class MotionKind : uint8_t {
    kStatic = 0,        ///< never moves: baked into the static BVH
    kBackAndForth = 1,  ///< translation amplitude_ws * sin(2 pi t / period_s)
    kRotation = 2,      ///< spins about axis_ws through its origin at angular_speed_rad_s
    kPath = 3,          ///< its origin follows path_ws at speed_m_s
    kUser = 4,          ///< moved only by setTransform, but known to move
};

struct Motion {
    MotionKind kind = MotionKind::kStatic;  ///< default: static
    vec3 amplitude_ws{0.0f};         ///< back-and-forth: largest offset. unit: meter. default: 0
    float period_s = 4.0f;           ///< back-and-forth: full period. unit: second. > 0. default: 4
    vec3 axis_ws{0.0f, 1.0f, 0.0f};  ///< rotation axis (normalized on add). default: +y
    float angular_speed_rad_s = 0.5f;  ///< rotation speed. unit: radian/second. default: 0.5
    /// Path: world positions of the origin (pose_ws's translation is replaced). >= 2 points.
    std::vector<vec3> path_ws;
    float speed_m_s = 1.0f;  ///< path speed. unit: meter/second. >= 0. default: 1
    bool loop = true;        ///< path: closed loop (true) or back and forth. default: true
};

struct ObstacleDesc {
    ObstacleShape shape = ObstacleShape::kBox;  ///< default: box
    /// Box half sizes. unit: meter. each > 0. default: 0.5
    vec3 half_extents_m{0.5f};
    /// Sphere and capsule radius. unit: meter. > 0. default: 0.5
    float radius_m = 0.5f;
    /// Capsule: half length of its axis (local y). unit: meter. >= 0 (0: a sphere). default: 0.5
    float half_height_m = 0.5f;
    /// kMesh only: the shape in local coordinates (its per-triangle tags are ignored).
    TriangleMesh mesh;
    /// What feet may do on the whole obstacle. default: walkable
    SurfaceTag tag = SurfaceTag::kWalkable;
    /// Local -> world at t = 0. Boxes and meshes take any invertible affine pose; spheres
    /// and capsules are scaled by the length of its first column. default: identity
    mat4 pose_ws{1.0f};
    /// How it moves; kStatic obstacles are baked and never move. default: static
    Motion motion;
};

class World final : public GroundQuery {
public:
    /// Geometry id of the terrain; obstacles get 1, 2, ... in the order added.
    static constexpr uint32_t kTerrainId = 0;

    World();
    ~World() override;
    World(const World&) = delete;
    World& operator=(const World&) = delete;

    /// Sets (or replaces) the terrain. The mesh's per-triangle tags are kept. Errors name
    /// the problem ("terrain mesh: triangle 5 uses vertex 99 of 40").
    Status setTerrain(const TriangleMesh& mesh);
    /// Adds an obstacle; returns its geometry id. Errors: "obstacle: radius_m must be > 0".
    Result<uint32_t> addObstacle(const ObstacleDesc& desc);
    /// Moves a dynamic obstacle by hand (local -> world). Static obstacles (motion kind
    /// kStatic) are baked into a static BVH and refuse: create them with kUser instead.
    Status setTransform(uint32_t geometry_id, const mat4& pose_ws);
    /// Evaluates every scripted motion at time t_s. unit: second. Allocates nothing.
    void update(float t_s);
    /// Makes every change visible to queries. Call before the parallel part of a frame.
    void commit();

    /// Number of geometries ids in use (terrain slot included).
    uint32_t geometryCount() const { return uint32_t(xfm_.size()); }
    /// Tag of a whole obstacle (the terrain: kWalkable; per-triangle tags win in hits).
    SurfaceTag geometryTag(uint32_t geometry_id) const;
    bool hasTerrain() const;

    RayHit raycast(const Ray& ray) const override;
    /// Packets of 16 (then 8, 4) with Embree's COHERENT flag: for clustered rays.
    void raycastBatch(std::span<const Ray> rays, std::span<RayHit> out) const override;
    Clearance segmentClearance(const vec3& a_ws, const vec3& b_ws, float radius_m) const override;
    /// The capsule's rays as one occlusion packet: done at the first hit of each ray.
    bool segmentClear(const vec3& a_ws, const vec3& b_ws, float radius_m) const override;
    /// The static geometry's ceiling over a grid in x-z (see ceiling_grid.h) and the moving
    /// obstacles' bounding spheres at the last commit: no ray is cast.
    bool boxClear(const vec3& lo_ws, const vec3& hi_ws) const override;
    mat4 geometryTransform(uint32_t geometry_id) const override;
    bool geometryMoves(uint32_t geometry_id) const override;
    /// Bounding spheres from the committed transforms; velocities from the last update():
    /// scripted motions are differentiated at its time, kUser obstacles between the
    /// transforms of two updates (zero before the second).
    std::span<const MovingHazard> movingHazards() const override { return hazards_; }
    uint64_t staticVersion() const override { return static_version_; }

private:
    struct Impl;
    template <int N, class Packet>
    void intersectPacket(const Ray* rays, RayHit* out, int count) const;
    void fillHit(const Ray& ray, float tfar, uint32_t inst, uint32_t geom, uint32_t prim, vec3 ng,
                 RayHit& out) const;

    std::unique_ptr<Impl> impl_;
    std::vector<SurfaceTag> terrain_tags_;  // per terrain triangle; empty: all walkable
    // Hot, read by every query, per geometry id.
    std::vector<mat4> xfm_;  // local -> world now
    std::vector<SurfaceTag> tag_;
    std::vector<uint8_t> moves_;
    // One per moving obstacle, in geometry id order; the transform each had at the last
    // update (for kUser velocities) and that update's time.
    std::vector<MovingHazard> hazards_;
    std::vector<mat4> hazard_last_xfm_;
    float last_update_s_ = 0.0f;
    uint64_t static_version_ = 0;  // bumped by setTerrain and every static obstacle added
    bool updated_ = false;
};

}  // namespace tarsus::world
