#include "tarsus/world/analytic_ground.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace tarsus::world {
namespace {
constexpr float kFar = 1e7f;  // length of the profile's flat extensions. unit: meter

// 2D ray (o + t d) against segment p→q; returns t or a negative value on a miss.
// In double: with the kFar extensions in float, u near the knot end rounded above 1 and
// rays landing within about a meter of the first or last knot missed the ground. The
// 0.1 um slack along the segment keeps the joint between two segments watertight.
float raySegment2d(vec2 o, vec2 d, vec2 p, vec2 q) {
    const glm::dvec2 e = glm::dvec2(q) - glm::dvec2(p);
    const double den = double(d.x) * e.y - double(d.y) * e.x;
    if (std::abs(den) < 1e-12) return -1.0f;
    const glm::dvec2 w = glm::dvec2(p) - glm::dvec2(o);
    const double t = (w.x * e.y - w.y * e.x) / den;
    const double u = (w.x * d.y - w.y * d.x) / den;
    const double slack = 1e-7 / std::max(1e-30, glm::length(e));  // 0.1 um along the segment
    if (t < 0.0 || u < -slack || u > 1.0 + slack) return -1.0f;
    return float(t);
}
}  // namespace

AnalyticGround::AnalyticGround(std::vector<vec2> knots, const vec3& up, const vec3& along)
    : knots_(std::move(knots)) {
    assert(!knots_.empty() && "AnalyticGround needs at least one knot");
    up_ = safeNormalize(up, vec3(0, 1, 0));
    along_ = safeNormalize(projectOnPlane(along, up_), anyPerpendicular(up_));
    std::stable_sort(knots_.begin(), knots_.end(),
                     [](const vec2& a, const vec2& b) { return a.x < b.x; });
}

AnalyticGround AnalyticGround::plane(const vec3& up, float height_m) {
    return AnalyticGround({vec2(0.0f, height_m)}, up,
                          anyPerpendicular(safeNormalize(up, vec3(0, 1, 0))));
}

AnalyticGround AnalyticGround::step(float at_m, float rise_m, const vec3& up, const vec3& along) {
    return AnalyticGround({vec2(at_m, 0.0f), vec2(at_m, rise_m)}, up, along);
}

AnalyticGround AnalyticGround::ramp(float start_m, float slope_rad, float top_m, const vec3& up,
                                    const vec3& along) {
    const float run = top_m / std::max(1e-6f, std::tan(slope_rad));
    return AnalyticGround({vec2(start_m, 0.0f), vec2(start_m + run, top_m)}, up, along);
}

AnalyticGround AnalyticGround::stairs(float start_m, float run_m, float rise_m, int count,
                                      const vec3& up, const vec3& along) {
    std::vector<vec2> k;
    for (int i = 0; i < count; ++i) {
        const float s = start_m + float(i) * run_m;
        k.emplace_back(s, float(i) * rise_m);
        k.emplace_back(s, float(i + 1) * rise_m);
    }
    if (k.empty()) k.emplace_back(0.0f, 0.0f);
    return AnalyticGround(std::move(k), up, along);
}

float AnalyticGround::heightAt(const vec3& p_ws) const {
    const float s = glm::dot(p_ws, along_);
    if (s < knots_.front().x) return knots_.front().y;
    // Last knot with knot.x <= s (right-continuous).
    size_t i = 0;
    while (i + 1 < knots_.size() && knots_[i + 1].x <= s) ++i;
    if (i + 1 == knots_.size()) return knots_.back().y;
    const vec2 a = knots_[i], b = knots_[i + 1];
    const float u = (s - a.x) / (b.x - a.x);
    return a.y + u * (b.y - a.y);
}

vec3 AnalyticGround::normalAt(const vec3& p_ws) const {
    const float s = glm::dot(p_ws, along_);
    size_t i = 0;
    while (i + 1 < knots_.size() && knots_[i + 1].x <= s) ++i;
    if (s < knots_.front().x || i + 1 == knots_.size()) return up_;
    const vec2 e = knots_[i + 1] - knots_[i];
    const vec2 n2 = glm::normalize(vec2(-e.y, e.x));
    return glm::normalize(along_ * n2.x + up_ * n2.y);
}

uint32_t AnalyticGround::addBox(const vec3& min_ws, const vec3& max_ws, SurfaceTag tag) {
    AnalyticBox b;
    b.min_ws = glm::min(min_ws, max_ws);
    b.max_ws = glm::max(min_ws, max_ws);
    b.tag = tag;
    boxes_.push_back(b);
    return uint32_t(boxes_.size());
}

void AnalyticGround::setBoxOffset(uint32_t geometry_id, const vec3& offset_ws) {
    assert(geometry_id >= 1 && geometry_id <= boxes_.size() && "setBoxOffset: unknown box id");
    boxes_[geometry_id - 1].offset_ws = offset_ws;
}

RayHit AnalyticGround::raycast(const Ray& ray) const {
    RayHit best;
    if (!isFinite(ray.origin_ws) || !isFinite(ray.direction_ws) || !(ray.t_max_m >= 0.0f))
        return best;
    float best_t = ray.t_max_m;

    // Profile, in the (s, h) plane.
    const vec2 o(glm::dot(ray.origin_ws, along_), glm::dot(ray.origin_ws, up_));
    const vec2 d(glm::dot(ray.direction_ws, along_), glm::dot(ray.direction_ws, up_));
    const float d2 = glm::length(d);
    if (d2 > 1e-12f) {
        // The 2D parameter equals the 3D one because d is the projection of the unit
        // 3D direction (the component along the extrusion axis does not move s or h).
        auto test = [&](vec2 p, vec2 q) {
            const float t = raySegment2d(o, d, p, q);
            if (t >= 0.0f && t <= best_t) {
                best_t = t;
                vec2 e = q - p;
                vec2 n2 = glm::normalize(vec2(-e.y, e.x));
                if (glm::dot(n2, d) > 0.0f) n2 = -n2;
                best.hit = true;
                best.normal_ws = glm::normalize(along_ * n2.x + up_ * n2.y);
                best.geometry_id = kTerrainId;
                best.tag = SurfaceTag::kWalkable;
            }
        };
        test(vec2(knots_.front().x - kFar, knots_.front().y), knots_.front());
        for (size_t i = 0; i + 1 < knots_.size(); ++i) test(knots_[i], knots_[i + 1]);
        test(knots_.back(), vec2(knots_.back().x + kFar, knots_.back().y));
    }

    // Boxes: slab test.
    for (size_t b = 0; b < boxes_.size(); ++b) {
        const vec3 lo = boxes_[b].min_ws + boxes_[b].offset_ws;
        const vec3 hi = boxes_[b].max_ws + boxes_[b].offset_ws;
        float t0 = 0.0f, t1 = best_t;
        int axis = -1;
        float sign = 0.0f;
        bool miss = false;
        for (int k = 0; k < 3 && !miss; ++k) {
            const float dk = ray.direction_ws[k], ok = ray.origin_ws[k];
            if (std::abs(dk) < 1e-12f) {
                if (ok < lo[k] || ok > hi[k]) miss = true;
                continue;
            }
            float ta = (lo[k] - ok) / dk, tb = (hi[k] - ok) / dk;
            float s = -1.0f;
            if (ta > tb) {
                std::swap(ta, tb);
                s = 1.0f;
            }
            if (ta > t0) {
                t0 = ta;
                axis = k;
                sign = s;
            }
            t1 = std::min(t1, tb);
            if (t0 > t1) miss = true;
        }
        if (miss || axis < 0) continue;  // axis < 0: origin inside the box, ignore
        if (t0 <= best_t) {
            best_t = t0;
            best.hit = true;
            best.normal_ws = vec3(0.0f);
            best.normal_ws[axis] = sign;
            best.geometry_id = uint32_t(b + 1);
            best.tag = boxes_[b].tag;
        }
    }
    if (best.hit) {
        best.distance_m = best_t;
        best.point_ws = ray.origin_ws + ray.direction_ws * best_t;
    }
    return best;
}

Clearance AnalyticGround::segmentClearance(const vec3& a_ws, const vec3& b_ws,
                                           float radius_m) const {
    Clearance c;
    Ray rays[kCapsuleRays];
    const int n = capsuleRays(a_ws, b_ws, radius_m, rays);
    const float len = rays[0].t_max_m;
    for (const Ray& r : std::span<const Ray>(rays, size_t(n))) {
        const RayHit h = raycast(r);
        if (h.hit) {
            const float f = len > 0.0f ? h.distance_m / len : 0.0f;
            if (c.clear || f < c.hit_fraction) {
                c.clear = false;
                c.hit_fraction = f;
                c.tag = h.tag;
                c.geometry_id = h.geometry_id;
            }
        }
    }
    return c;
}

mat4 AnalyticGround::geometryTransform(uint32_t geometry_id) const {
    if (geometry_id == kTerrainId || geometry_id > boxes_.size()) return mat4(1.0f);
    mat4 m(1.0f);
    m[3] = vec4(boxes_[geometry_id - 1].offset_ws, 1.0f);
    return m;
}

bool AnalyticGround::geometryMoves(uint32_t geometry_id) const {
    return geometry_id != kTerrainId && geometry_id <= boxes_.size();
}

}  // namespace tarsus::world
