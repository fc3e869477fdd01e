// The 3D scene: terrain, obstacles, creatures, the planner's debug geometry, the goals
// and paths creatures were sent along, and the selection and hover rings.
#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

#include "demo_app.h"

namespace tarsus::demo {
namespace {

// The selection ring: unlit pure magenta, drawn on top, which the smoke test looks for.
constexpr Color kSelectionColor = rgba(255, 0, 255);
constexpr Color kHoverColor = rgba(255, 255, 255);
constexpr Color kGoalColor = rgba(40, 90, 230);
constexpr Color kSelectedGoalColor = rgba(0, 220, 255);
// Goal lines of at most this many creatures (beyond, only the selected one's).
constexpr size_t kMaxGoalLines = 300;

Color scaleColor(Color c, float f) {
    auto ch = [&](int shift) {
        return uint8_t(std::clamp(float((c >> shift) & 0xFF) * f, 0.0f, 255.0f));
    };
    return rgba(ch(0), ch(8), ch(16), uint8_t(c >> 24));
}

Color lodColor(loco::LodLevel l) {
    switch (l) {
        case loco::LodLevel::kFull: return rgba(60, 200, 80);
        case loco::LodLevel::kReduced: return rgba(230, 200, 40);
        case loco::LodLevel::kCoarse: return rgba(230, 110, 30);
        case loco::LodLevel::kOffscreen: return rgba(120, 120, 120);
    }
    return rgba(255, 255, 255);
}

mat4 bodyMatrix(const loco::BodyTransform& t) {
    return glm::translate(mat4(1.0f), t.position_ws) * glm::mat4_cast(t.orientation_ws);
}

}  // namespace

void DemoApp::drawRing(const vec3& at_ws, float radius_m, Color color) {
    const world::RayHit g = world_->groundBelow(at_ws, vec3(0, 1, 0), 1.0f, 10.0f);
    const vec3 base = g.hit ? g.point_ws + vec3(0, 0.01f, 0) : at_ws;
    for (int k = 0; k < 32; ++k) {
        const float a0 = float(k) * kTwoPi / 32, a1 = float(k + 1) * kTwoPi / 32;
        debug_.line(base + radius_m * vec3(std::cos(a0), 0, std::sin(a0)),
                    base + radius_m * vec3(std::cos(a1), 0, std::sin(a1)), color);
    }
}

void DemoApp::drawGoals() {
    if (!draw_goals_) return;
    const auto ids = crowd_->ids();
    const bool all = ids.size() <= kMaxGoalLines;
    for (loco::CreatureId id : ids) {
        const DemoCreature& dc = creatures_[id];
        const bool sel = id == selected_ || id == hovered_;
        if (!all && !sel) continue;
        const Color col = sel ? kSelectedGoalColor : kGoalColor;
        const float s = span(dc.species);
        vec3 from = crowd_->position(id);
        auto marker = [&](const vec3& p) {
            const vec3 up(0.0f, 0.02f, 0.0f);
            debug_.line(p + vec3(-s, 0, 0) + up, p + vec3(s, 0, 0) + up, col);
            debug_.line(p + vec3(0, 0, -s) + up, p + vec3(0, 0, s) + up, col);
            debug_.line(p, p + vec3(0.0f, 2.0f * s, 0.0f), col);
        };
        if (dc.goal_ws) {
            debug_.line(from, *dc.goal_ws, col);
            marker(*dc.goal_ws);
        } else if (!dc.path_ws.empty()) {
            for (const vec3& p : dc.path_ws) {
                debug_.line(from, p, col);
                marker(p);
                from = p;
            }
        }
    }
}

void DemoApp::drawScene() {
    const int w = window_->framebufferWidth(), h = window_->framebufferHeight();
    renderer_->beginFrame(camera_, w, h, vec3(0.62f, 0.72f, 0.82f));
    renderer_->drawTerrain();

    capsules_.clear();
    ellipsoids_.clear();
    boxes_.clear();
    for (const DemoObstacle& o : obstacles_) {
        const mat4 m = world_->geometryTransform(o.geometry_id);
        Color col =
            o.desc.tag == world::SurfaceTag::kForbidden ? rgba(200, 50, 40) : rgba(190, 150, 90);
        if (int(&o - obstacles_.data()) == hovered_obstacle_ ||
            int(&o - obstacles_.data()) == dragged_obstacle_)
            col = scaleColor(col, 1.4f);
        switch (o.desc.shape) {
            case world::ObstacleShape::kBox:
                boxes_.push_back({glm::scale(m, o.desc.half_extents_m), col});
                break;
            case world::ObstacleShape::kSphere:
                ellipsoids_.push_back({glm::scale(m, vec3(o.desc.radius_m)), col});
                break;
            case world::ObstacleShape::kCapsule:
                capsules_.push_back({vec3(m * vec4(0, -o.desc.half_height_m, 0, 1)),
                                     o.desc.radius_m, vec3(m * vec4(0, o.desc.half_height_m, 0, 1)),
                                     col});
                break;
            case world::ObstacleShape::kMesh: {
                const world::Bounds b = o.desc.mesh.bounds();
                if (b.empty()) break;
                const mat4 bm = glm::scale(glm::translate(m, (b.min_ws + b.max_ws) * 0.5f),
                                           (b.max_ws - b.min_ws) * 0.5f);
                boxes_.push_back({bm, col});
                break;
            }
        }
    }

    for (loco::CreatureId id : crowd_->ids()) {
        const loco::PoseView pv = crowd_->pose(id);
        if (pv.body.empty()) continue;
        const auto& c = species_[size_t(creatures_[id].species)].creature;
        Color body = color_lod_ ? lodColor(pv.lod) : Color(c.body.color_rgba);
        if (id == selected_ || id == hovered_) body = scaleColor(body, 1.5f);
        const Color leg_col = scaleColor(body, 0.75f);
        for (const auto& part : c.body.parts) {
            const size_t seg = std::min<size_t>(part.body_segment, pv.body.size() - 1);
            const mat4 m =
                glm::scale(glm::translate(bodyMatrix(pv.body[seg]), part.center_bs), part.radii_m);
            ellipsoids_.push_back({m, body});
        }
        for (size_t i = 0; i < pv.leg_count && i < c.legs.size(); ++i) {
            const loco::LegPoseView leg = pv.leg(i);
            for (size_t b = 0; b + 1 < leg.joints_ws.size(); ++b) {
                const float r =
                    b < c.legs[i].segments.size() ? c.legs[i].segments[b].radius_m : 0.01f;
                capsules_.push_back({leg.joints_ws[b], r, leg.joints_ws[b + 1], leg_col});
            }
        }
    }
    renderer_->drawBoxes(boxes_);
    renderer_->drawEllipsoids(ellipsoids_);
    renderer_->drawCapsules(capsules_);

    if (draw_chosen_ || draw_support_ || color_lod_)
        crowd_->drawDebug(debug_, loco::DebugDrawOptions{color_lod_, draw_support_, draw_chosen_});
    drawGoals();
    debug_.flush(*renderer_, camera_, w, h);
    // Selection and hover rings: unlit, drawn on top.
    if (creature(selected_))
        drawRing(crowd_->position(selected_), span(creatures_[selected_].species) * 1.2f,
                 kSelectionColor);
    if (hovered_ != selected_ && creature(hovered_))
        drawRing(crowd_->position(hovered_), span(creatures_[hovered_].species) * 1.2f,
                 kHoverColor);
    debug_.flush(*renderer_, camera_, w, h, /*x_ray=*/true);
}

}  // namespace tarsus::demo
