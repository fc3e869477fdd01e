#pragma once
// GroundQuery: everything locomotion knows about the world. Locomotion links only
// this interface (target tarsus::world_query); the Embree-backed World implements
// it, and AnalyticGround implements it for unit tests without Embree.
//
// Contract for every implementation:
//  - all methods are const and thread-safe on a committed world: they may be called
//    from every worker of the crowd's parallel-for at once;
//  - they allocate nothing;
//  - no up axis is assumed: callers pass their own up vector, so walls and ceilings
//    are queries like any other.

#include <algorithm>
#include <cstdint>
#include <span>

#include "tarsus/core/math.h"

namespace tarsus::world {

/// What a surface allows, as in Abdul Karim et al. 2013, Figure 1.
enum class SurfaceTag : uint8_t {
    kWalkable = 0,   ///< feet may land on it (terrain, safe crates)
    kForbidden = 1,  ///< no foot may land on it; swing trajectories must clear it
};

/// No geometry: the id of a miss.
inline constexpr uint32_t kNoGeometry = 0xFFFFFFFFu;

struct Ray {
    vec3 origin_ws{0.0f};
    vec3 direction_ws{0.0f, -1.0f, 0.0f};  ///< unit length
    float t_max_m = 1e30f;                 ///< farthest hit accepted. unit: meter
};

struct RayHit {
    bool hit = false;
    vec3 point_ws{0.0f};      ///< hit point. unit: meter
    vec3 normal_ws{0.0f};     ///< unit geometric normal, facing the ray's origin
    float distance_m = 0.0f;  ///< along the ray. unit: meter
    SurfaceTag tag = SurfaceTag::kWalkable;
    uint32_t geometry_id = kNoGeometry;  ///< stable id of the terrain or obstacle hit
};

/// Result of a swept-sphere (capsule) test along a segment.
struct Clearance {
    bool clear = true;
    float hit_fraction = 1.0f;  ///< in [0,1]: where along the segment it is blocked
    SurfaceTag tag = SurfaceTag::kWalkable;
    uint32_t geometry_id = kNoGeometry;
};

/// The rays by which every implementation approximates a capsule of `radius_m` around
/// a→b: the axis and, when the radius is above zero, four parallel rays offset by it,
/// perpendicular to it (with no radius they would all be the axis). Writes that many rays
/// to out (at most kCapsuleRays) and returns how many: 5, or 1. A zero-length segment
/// gives rays of zero length (t_max 0).
inline constexpr int kCapsuleRays = 5;
inline int capsuleRays(const vec3& a_ws, const vec3& b_ws, float radius_m, Ray out[kCapsuleRays]) {
    const vec3 d = b_ws - a_ws;
    const float len = glm::length(d);
    const vec3 dir = safeNormalize(d, vec3(0.0f, -1.0f, 0.0f));
    const int n = radius_m > 0.0f ? kCapsuleRays : 1;
    const vec3 p = n > 1 ? anyPerpendicular(dir) : vec3(0.0f);
    const vec3 q = glm::cross(dir, p);
    const vec3 offsets[kCapsuleRays] = {vec3(0.0f), p * radius_m, -p * radius_m, q * radius_m,
                                        -q * radius_m};
    for (int i = 0; i < n; ++i) {
        out[i].origin_ws = a_ws + offsets[i];
        out[i].direction_ws = dir;
        out[i].t_max_m = len;
    }
    return n;
}

/// A moving geometry as creatures see it coming: its bounding sphere now and its rigid
/// motion (the velocity of any point p is velocity + angular_velocity x (p - center)).
/// Creatures lift a planted foot, and refuse a footprint, that it would run over soon.
struct MovingHazard {
    uint32_t geometry_id = kNoGeometry;
    SurfaceTag tag = SurfaceTag::kWalkable;
    vec3 center_ws{0.0f};            ///< bounding sphere centre now. unit: meter
    float radius_m = 0.0f;           ///< bounding sphere radius. unit: meter
    vec3 velocity_ws{0.0f};          ///< of the centre. unit: meter/second
    vec3 angular_velocity_ws{0.0f};  ///< unit: radian/second
    vec3 pointVelocity(const vec3& p_ws) const {
        return velocity_ws + glm::cross(angular_velocity_ws, p_ws - center_ws);
    }
};

class GroundQuery {
public:
    virtual ~GroundQuery() = default;

    /// Closest hit along the ray within t_max_m.
    virtual RayHit raycast(const Ray& ray) const = 0;

    /// Batch form for clustered rays (candidate footprints): out[i] = raycast(rays[i]).
    /// Implementations may use packets. rays.size() == out.size().
    virtual void raycastBatch(std::span<const Ray> rays, std::span<RayHit> out) const {
        for (size_t i = 0; i < rays.size() && i < out.size(); ++i) out[i] = raycast(rays[i]);
    }

    /// Is the capsule of `radius_m` around segment a→b free of any geometry (walkable
    /// or forbidden)? An implementation may approximate the capsule by several rays.
    virtual Clearance segmentClearance(const vec3& a_ws, const vec3& b_ws,
                                       float radius_m) const = 0;
    /// segmentClearance(a_ws, b_ws, radius_m).clear, without where or on what it is
    /// blocked: an implementation may stop at the first geometry any of its rays meets
    /// (occlusion queries) instead of finding the nearest.
    virtual bool segmentClear(const vec3& a_ws, const vec3& b_ws, float radius_m) const {
        return segmentClearance(a_ws, b_ws, radius_m).clear;
    }

    /// Is the axis-aligned box [lo_ws, hi_ws] free of every geometry? A conservative broad
    /// phase for the tests above: true only when nothing can lie inside it, false when
    /// something may (the default, for a ground that cannot tell). A capsule inside a clear
    /// box is clear without its rays (see capsuleBoxClear).
    virtual bool boxClear(const vec3& lo_ws, const vec3& hi_ws) const {
        (void)lo_ws;
        (void)hi_ws;
        return false;
    }
    /// boxClear of the capsule's bounds: true means segmentClear(a_ws, b_ws, radius_m).
    bool capsuleBoxClear(const vec3& a_ws, const vec3& b_ws, float radius_m) const {
        const vec3 r(std::max(radius_m, 0.0f));
        return boxClear(glm::min(a_ws, b_ws) - r, glm::max(a_ws, b_ws) + r);
    }

    /// World-from-local transform of a geometry now (identity for static ones). A foot
    /// planted on a moving platform stores its position in the platform's local frame.
    virtual mat4 geometryTransform(uint32_t geometry_id) const {
        (void)geometry_id;
        return mat4(1.0f);
    }
    /// True when the geometry can move (a platform or a moving obstacle).
    virtual bool geometryMoves(uint32_t geometry_id) const {
        (void)geometry_id;
        return false;
    }
    /// Every geometry that can move, with its motion now (empty for a static world).
    virtual std::span<const MovingHazard> movingHazards() const { return {}; }
    /// A number that changes whenever geometry that never moves is added or replaced
    /// (a terrain set, a static obstacle added): what was true of the static world under
    /// one value stays true while it holds. default 0 (a ground that never changes)
    virtual uint64_t staticVersion() const { return 0; }

    /// The ground under `p_ws` along the given up vector: a ray from p + up*above_m
    /// toward -up, up to above_m + below_m.
    RayHit groundBelow(const vec3& p_ws, const vec3& up_ws, float above_m, float below_m) const {
        Ray r;
        r.origin_ws = p_ws + up_ws * above_m;
        r.direction_ws = -up_ws;
        r.t_max_m = above_m + below_m;
        return raycast(r);
    }

    /// Every segment of the polyline clear? Returns the first blocked segment's result,
    /// with hit_fraction along the whole polyline's segment count.
    Clearance polylineClearance(std::span<const vec3> points_ws, float radius_m) const {
        for (size_t i = 0; i + 1 < points_ws.size(); ++i) {
            Clearance c = segmentClearance(points_ws[i], points_ws[i + 1], radius_m);
            if (!c.clear) {
                c.hit_fraction = (float(i) + c.hit_fraction) / float(points_ws.size() - 1);
                return c;
            }
        }
        return {};
    }
};

}  // namespace tarsus::world
