#include "tarsus/world/triangle_mesh.h"

namespace tarsus::world {

void TriangleMesh::computeNormals() {
    normals.assign(positions.size(), vec3(0.0f));
    for (const auto& t : triangles) {
        const vec3 n =
            glm::cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]);
        for (uint32_t i : t) normals[i] += n;  // |n| is twice the area: area weighting
    }
    for (vec3& n : normals) n = safeNormalize(n, vec3(0.0f, 1.0f, 0.0f));
}

Bounds TriangleMesh::bounds() const {
    Bounds b;
    for (const vec3& p : positions) b.grow(p);
    return b;
}

void TriangleMesh::setTag(SurfaceTag t) { tags.assign(triangles.size(), t); }

void TriangleMesh::append(const TriangleMesh& other) {
    const uint32_t base = uint32_t(positions.size());
    const bool keep_normals =
        normals.size() == positions.size() && other.normals.size() == other.positions.size();
    const bool any_tags = !tags.empty() || !other.tags.empty();
    if (any_tags) {
        tags.resize(triangles.size(), SurfaceTag::kWalkable);
        for (size_t i = 0; i < other.triangles.size(); ++i) tags.push_back(other.tag(i));
    }
    positions.insert(positions.end(), other.positions.begin(), other.positions.end());
    if (keep_normals)
        normals.insert(normals.end(), other.normals.begin(), other.normals.end());
    else
        normals.clear();
    for (const auto& t : other.triangles)
        triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

void TriangleMesh::transform(const mat4& m) {
    const mat3 nm = glm::transpose(glm::inverse(mat3(m)));
    for (vec3& p : positions) p = vec3(m * vec4(p, 1.0f));
    for (vec3& n : normals) n = safeNormalize(nm * n, vec3(0.0f, 1.0f, 0.0f));
}

TriangleMesh makeBoxMesh(const vec3& h) {
    TriangleMesh m;
    for (int i = 0; i < 8; ++i)
        m.positions.emplace_back((i & 1) ? h.x : -h.x, (i & 2) ? h.y : -h.y, (i & 4) ? h.z : -h.z);
    // Two counter-clockwise (seen from outside) triangles per face.
    const uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                  {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& q : quads) {
        m.triangles.push_back({q[0], q[1], q[2]});
        m.triangles.push_back({q[0], q[2], q[3]});
    }
    m.computeNormals();
    return m;
}

}  // namespace tarsus::world
