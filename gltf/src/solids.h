#pragma once
// Internal. Simple shaded solids as indexed triangle lists with per-vertex normals and
// one skin joint per vertex: ellipsoids for body parts, capsules for leg segments,
// spheres, capsules and boxes for obstacles.

#include <cstdint>
#include <vector>

#include "tarsus/core/math.h"

namespace tarsus::gltf {

struct SolidMesh {
    std::vector<vec3> positions;    ///< unit: meter
    std::vector<vec3> normals;      ///< unit vectors
    std::vector<uint32_t> indices;  ///< counter-clockwise triangles seen from outside
    std::vector<uint16_t> joints;   ///< skin joint of each vertex (index in the skin)

    /// An ellipsoid with half-axes `radii_m` along the columns of `rotation`, at `center`.
    void addEllipsoid(const vec3& center, const mat3& rotation, const vec3& radii_m, uint16_t joint,
                      int slices = 14, int stacks = 8);
    /// A capsule of `radius_m` around segment a → b (a sphere when a == b).
    void addCapsule(const vec3& a, const vec3& b, float radius_m, uint16_t joint, int slices = 8,
                    int cap_stacks = 3);
    /// A box with half sizes `half_m` (flat-shaded: 4 vertices per face).
    void addBox(const vec3& half_m, uint16_t joint);
    size_t vertexCount() const { return positions.size(); }
};

}  // namespace tarsus::gltf
