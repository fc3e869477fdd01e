#include "solids.h"

#include <cmath>

namespace tarsus::gltf {

namespace {

// A surface of revolution about `w` made of rings (latitudes from -pi/2 to pi/2), closed
// at both poles by a single vertex each. `point(lat, dir)` gives a ring vertex and its
// normal for the unit radial direction `dir` (perpendicular to w).
template <class Point>
void addLathe(SolidMesh& m, const vec3& u, const vec3& v, const std::vector<float>& lats,
              int slices, uint16_t joint, Point point) {
    const uint32_t base = uint32_t(m.positions.size());
    auto push = [&](const std::pair<vec3, vec3>& pn) {
        m.positions.push_back(pn.first);
        m.normals.push_back(pn.second);
        m.joints.push_back(joint);
    };
    push(point(-kPi / 2, u));  // south pole
    for (float lat : lats)
        for (int s = 0; s < slices; ++s) {
            const float a = kTwoPi * float(s) / float(slices);
            push(point(lat, u * std::cos(a) + v * std::sin(a)));
        }
    push(point(kPi / 2, u));  // north pole
    const uint32_t rings = uint32_t(lats.size());
    const uint32_t ns = uint32_t(slices);
    auto ring = [&](uint32_t r, uint32_t s) { return base + 1 + r * ns + (s % ns); };
    for (uint32_t s = 0; s < ns; ++s) {
        m.indices.insert(m.indices.end(), {base, ring(0, s + 1), ring(0, s)});
        for (uint32_t r = 0; r + 1 < rings; ++r)
            m.indices.insert(m.indices.end(), {ring(r, s), ring(r, s + 1), ring(r + 1, s + 1),
                                               ring(r, s), ring(r + 1, s + 1), ring(r + 1, s)});
        const uint32_t top = base + 1 + rings * ns;
        m.indices.insert(m.indices.end(), {ring(rings - 1, s), ring(rings - 1, s + 1), top});
    }
}

}  // namespace

void SolidMesh::addEllipsoid(const vec3& c, const mat3& rot, const vec3& r, uint16_t joint,
                             int slices, int stacks) {
    std::vector<float> lats;
    for (int i = 1; i < stacks; ++i) lats.push_back(-kPi / 2 + kPi * float(i) / float(stacks));
    // Revolved about the local y axis; (z, x, y) is right-handed like (u, v, w).
    const vec3 u = rot[2], v = rot[0], w = rot[1];
    const vec3 ru = u * r.z, rv = v * r.x, rw = w * r.y;
    addLathe(*this, u, v, lats, slices, joint, [&](float lat, const vec3& dir) {
        // dir = cos(a) u + sin(a) v; the unit-sphere point, then scaled by the radii.
        const float cu = glm::dot(dir, u), cv = glm::dot(dir, v);
        const float cl = std::cos(lat), sl = std::sin(lat);
        const vec3 p = c + ru * (cl * cu) + rv * (cl * cv) + rw * sl;
        // Normal of an ellipsoid: the gradient of sum (x_i / r_i)^2.
        const vec3 n = safeNormalize(u * (cl * cu / r.z) + v * (cl * cv / r.x) + w * (sl / r.y), w);
        return std::pair<vec3, vec3>(p, n);
    });
}

void SolidMesh::addCapsule(const vec3& a, const vec3& b, float radius, uint16_t joint, int slices,
                           int cap_stacks) {
    const vec3 w = safeNormalize(b - a, vec3(0, 1, 0));
    const vec3 u = anyPerpendicular(w), v = glm::cross(w, u);
    std::vector<float> lats;
    // Lower cap (around a) up to the equator, then the upper cap (around b) from it: the
    // two equator rings make the cylinder between.
    for (int i = 1; i <= cap_stacks; ++i)
        lats.push_back(-kPi / 2 + (kPi / 2) * float(i) / float(cap_stacks));
    const size_t lower = lats.size();
    for (int i = 0; i < cap_stacks; ++i) lats.push_back((kPi / 2) * float(i) / float(cap_stacks));
    size_t ring_index = 0;
    int slice = 0;
    addLathe(*this, u, v, lats, slices, joint, [&](float lat, const vec3& dir) {
        // Poles are emitted first and last; ring vertices in order in between.
        bool upper;
        if (lat <= -kPi / 2 + 1e-6f)
            upper = false;
        else if (lat >= kPi / 2 - 1e-6f)
            upper = true;
        else {
            upper = ring_index >= lower;
            if (++slice == slices) {
                slice = 0;
                ++ring_index;
            }
        }
        const vec3 n = dir * std::cos(lat) + w * std::sin(lat);
        return std::pair<vec3, vec3>((upper ? b : a) + n * radius, n);
    });
}

void SolidMesh::addBox(const vec3& h, uint16_t joint) {
    for (int axis = 0; axis < 3; ++axis)
        for (float sign : {-1.0f, 1.0f}) {
            vec3 n(0.0f);
            n[axis] = sign;
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            const uint32_t base = uint32_t(positions.size());
            for (int k = 0; k < 4; ++k) {
                vec3 p(0.0f);
                p[axis] = sign * h[axis];
                p[a1] = ((k == 1 || k == 2) ? 1.0f : -1.0f) * h[a1];
                p[a2] = (k >= 2 ? 1.0f : -1.0f) * h[a2];
                positions.push_back(p);
                normals.push_back(n);
                joints.push_back(joint);
            }
            // Corners go (-,-), (+,-), (+,+), (-,+) in (a1, a2): counter-clockwise about
            // +axis; flipped for the negative face.
            if (sign > 0)
                indices.insert(indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
            else
                indices.insert(indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
        }
}

}  // namespace tarsus::gltf
