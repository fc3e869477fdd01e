#include "tarsus/render/debug_draw_gl.h"

#include <imgui.h>

namespace tarsus::render {

void GlDebugDraw::line(const vec3& a, const vec3& b, Color c) {
    lines_.push_back({a, c});
    lines_.push_back({b, c});
}

void GlDebugDraw::point(const vec3& p, float size_px, Color c) {
    points_.push_back({p, c, size_px});
}

void GlDebugDraw::sphere(const vec3& center, float r, Color c) {
    constexpr int kSegments = 16;
    for (int axis = 0; axis < 3; ++axis) {
        vec3 prev(0.0f);
        for (int i = 0; i <= kSegments; ++i) {
            const float a = float(i) * kTwoPi / kSegments;
            vec3 p(0.0f);
            p[(axis + 1) % 3] = std::cos(a) * r;
            p[(axis + 2) % 3] = std::sin(a) * r;
            if (i > 0) line(center + prev, center + p, c);
            prev = p;
        }
    }
}

void GlDebugDraw::text(const vec3& at, std::string_view t, Color c) {
    labels_.push_back({at, std::string(t), c});
}

void GlDebugDraw::flush(Renderer& renderer, const OrbitCamera& camera, int w, int h, bool x_ray) {
    renderer.drawLines(lines_, !x_ray);
    renderer.drawPoints(points_);
    if (ImGui::GetCurrentContext() != nullptr && !labels_.empty()) {
        ImDrawList* dl = ImGui::GetBackgroundDrawList();
        for (const Label& l : labels_) {
            vec2 px;
            if (projectToScreen(camera, l.at_ws, float(w), float(h), &px))
                dl->AddText(ImVec2(px.x, px.y), l.color, l.text.c_str());
        }
    }
    clear();
}

void GlDebugDraw::clear() {
    lines_.clear();
    points_.clear();
    labels_.clear();
}

}  // namespace tarsus::render
