#pragma once
// GlDebugDraw: the renderer's implementation of tarsus::DebugDraw. It collects a
// frame's lines, points, spheres (three great circles) and labels, then draws them in
// one call each; labels go through ImGui's background draw list when ImGui is on.

#include <string>
#include <vector>

#include "tarsus/core/debug_draw.h"
#include "tarsus/render/renderer.h"

namespace tarsus::render {

class GlDebugDraw final : public DebugDraw {
public:
    void line(const vec3& a_ws, const vec3& b_ws, Color color) override;
    void point(const vec3& p_ws, float size_px, Color color) override;
    void sphere(const vec3& center_ws, float radius_m, Color color) override;
    void text(const vec3& at_ws, std::string_view text, Color color) override;

    /// Draws everything collected (lines on top of the scene when `x_ray`) and clears.
    void flush(Renderer& renderer, const OrbitCamera& camera, int width_px, int height_px,
               bool x_ray = false);
    void clear();
    size_t lineCount() const { return lines_.size() / 2; }
    size_t pointCount() const { return points_.size(); }

private:
    struct Label {
        vec3 at_ws;
        std::string text;
        Color color;
    };
    std::vector<LineVertex> lines_;
    std::vector<PointVertex> points_;
    std::vector<Label> labels_;
};

}  // namespace tarsus::render
