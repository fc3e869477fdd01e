#pragma once
// AnalyticGround: an exact GroundQuery for unit tests, without Embree. The ground is
// a 2D profile extruded along a third axis: height h(s) above the origin along `up`,
// as a function of s = dot(p, along). The profile is a polyline of knots (s_i, h_i),
// extended flat beyond its ends; two knots at the same s make a vertical wall (a step).
// Axis-aligned boxes with tags stand for crates; they can be moved between frames.

#include <vector>

#include "tarsus/world/ground_query.h"

namespace tarsus::world {

struct AnalyticBox {
    vec3 min_ws{0.0f};  ///< corner at creation. unit: meter
    vec3 max_ws{0.0f};  ///< opposite corner at creation. unit: meter
    SurfaceTag tag = SurfaceTag::kWalkable;
    vec3 offset_ws{0.0f};  ///< current translation from the creation pose. unit: meter
};

class AnalyticGround final : public GroundQuery {
public:
    /// Geometry id of the profile; boxes get ids 1, 2, ... in the order added.
    static constexpr uint32_t kTerrainId = 0;

    /// Flat ground at `height_m` along `up`.
    static AnalyticGround plane(const vec3& up = vec3(0, 1, 0), float height_m = 0.0f);
    /// Flat at 0 for s < at_m, then `rise_m` beyond (a vertical wall at s = at_m).
    static AnalyticGround step(float at_m, float rise_m, const vec3& up = vec3(0, 1, 0),
                               const vec3& along = vec3(1, 0, 0));
    /// Flat at 0 for s < start_m, rising at `slope_rad` until `top_m`, then flat.
    static AnalyticGround ramp(float start_m, float slope_rad, float top_m,
                               const vec3& up = vec3(0, 1, 0), const vec3& along = vec3(1, 0, 0));
    /// `count` steps of `rise_m` every `run_m`, starting at s = start_m.
    static AnalyticGround stairs(float start_m, float run_m, float rise_m, int count,
                                 const vec3& up = vec3(0, 1, 0), const vec3& along = vec3(1, 0, 0));
    /// Any profile: knots sorted by s (equal s allowed, for walls). At least one knot.
    AnalyticGround(std::vector<vec2> knots, const vec3& up, const vec3& along);

    /// Height of the profile along `up` under p (right-continuous at walls). unit: meter
    float heightAt(const vec3& p_ws) const;
    /// Surface normal of the profile under p (the upper face at walls).
    vec3 normalAt(const vec3& p_ws) const;
    const vec3& up() const { return up_; }
    const vec3& along() const { return along_; }

    /// Adds a box; returns its geometry id.
    uint32_t addBox(const vec3& min_ws, const vec3& max_ws, SurfaceTag tag);
    /// Moves a box (not thread-safe: call between frames, never during queries).
    void setBoxOffset(uint32_t geometry_id, const vec3& offset_ws);
    const std::vector<AnalyticBox>& boxes() const { return boxes_; }

    RayHit raycast(const Ray& ray) const override;
    Clearance segmentClearance(const vec3& a_ws, const vec3& b_ws, float radius_m) const override;
    mat4 geometryTransform(uint32_t geometry_id) const override;
    bool geometryMoves(uint32_t geometry_id) const override;

private:
    std::vector<vec2> knots_;  // (s, h)
    vec3 up_, along_;
    std::vector<AnalyticBox> boxes_;
};

}  // namespace tarsus::world
