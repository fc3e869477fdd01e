#pragma once
// TriangleMesh: the common currency of the world module. Loaded files, procedural
// terrains and obstacle meshes are all plain indexed triangle lists with per-vertex
// normals and a per-triangle surface tag, so everything downstream (Embree scene,
// export, drawing) treats them alike.

#include <array>
#include <cstdint>
#include <vector>

#include "tarsus/world/ground_query.h"

namespace tarsus::world {

/// Axis-aligned bounds. An empty box has min > max.
struct Bounds {
    vec3 min_ws{1e30f};   ///< smallest corner. unit: meter. default: +1e30 (empty)
    vec3 max_ws{-1e30f};  ///< largest corner. unit: meter. default: -1e30 (empty)
    bool empty() const { return min_ws.x > max_ws.x; }
    void grow(const vec3& p) {
        min_ws = glm::min(min_ws, p);
        max_ws = glm::max(max_ws, p);
    }
};

struct TriangleMesh {
    /// Vertex positions. unit: meter. Always finite once built by this module.
    std::vector<vec3> positions;
    /// Triangles as three indices into `positions`, counter-clockwise seen from the
    /// side the normal points to.
    std::vector<std::array<uint32_t, 3>> triangles;
    /// Unit per-vertex normals, area-weighted average of the adjacent triangles; same
    /// size as `positions` after computeNormals() (empty before).
    std::vector<vec3> normals;
    /// Per-triangle tag; empty means every triangle is kWalkable.
    std::vector<SurfaceTag> tags;

    size_t vertexCount() const { return positions.size(); }
    size_t triangleCount() const { return triangles.size(); }

    /// Recomputes `normals` (area-weighted; isolated vertices get +y).
    void computeNormals();
    /// Bounds of every vertex.
    Bounds bounds() const;
    /// Tag of triangle i (kWalkable when `tags` is empty).
    SurfaceTag tag(size_t triangle) const {
        return tags.empty() ? SurfaceTag::kWalkable : tags[triangle];
    }
    /// Sets every triangle's tag.
    void setTag(SurfaceTag tag);
    /// Appends another mesh (indices shifted, tags and normals kept when both have them).
    void append(const TriangleMesh& other);
    /// Applies p -> m * p to positions and the normal matrix to normals.
    void transform(const mat4& m);
};

/// A closed axis-aligned box mesh (12 triangles, outward normals).
TriangleMesh makeBoxMesh(const vec3& half_extents_m);

}  // namespace tarsus::world
