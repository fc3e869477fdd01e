#include "demo_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace tarsus::demo {

const char* panelTitle(Panel p) {
    switch (p) {
        case Panel::kToolbar: return "toolbar";
        case Panel::kStats: return "stats";
        case Panel::kSpawn: return "spawn";
        case Panel::kGait: return "gait";
        case Panel::kInspector: return "inspector";
        case Panel::kObstacles: return "obstacles";
        case Panel::kDiagram: return "gait diagram";
        case Panel::kLog: return "log";
    }
    return "?";
}

const char* panelOption(Panel p) {
    switch (p) {
        case Panel::kGait: return "gait";
        case Panel::kSpawn: return "spawn";
        case Panel::kObstacles: return "obstacles";
        case Panel::kInspector: return "inspector";
        case Panel::kLog: return "log";
        default: return "";
    }
}

std::array<PanelRect, kPanelCount> defaultLayout(float width_px, float height_px) {
    const float m = kLayoutMargin;
    // Made for kLayoutMinWidth x kLayoutMinHeight and up; the columns grow a little with
    // the window, the space between them (the scene) grows most.
    const float w = std::max(width_px, kLayoutMinWidth);
    const float h = std::max(height_px, kLayoutMinHeight);
    const float left_w = std::min(300.0f + 0.05f * (w - kLayoutMinWidth), 380.0f);
    const float right_w = std::min(400.0f + 0.08f * (w - kLayoutMinWidth), 520.0f);
    const float toolbar_h = 96.0f;  // two rows of buttons and the scene clicks' status
    std::array<PanelRect, kPanelCount> r{};
    auto at = [&](Panel p) -> PanelRect& { return r[size_t(p)]; };

    // Left column: toolbar, stats, spawn, obstacles.
    const float col_top = m + toolbar_h + m;
    const float col_h = h - col_top - m;
    at(Panel::kToolbar) = {m, m, left_w, toolbar_h};
    at(Panel::kStats) = {m, col_top, left_w, std::floor(col_h * 0.42f)};
    at(Panel::kSpawn) = {m, at(Panel::kStats).bottom() + m, left_w, std::floor(col_h * 0.36f)};
    const float obst_top = at(Panel::kSpawn).bottom() + m;
    at(Panel::kObstacles) = {m, obst_top, left_w, h - m - obst_top};

    // Right column: gait, inspector.
    const float rx = w - m - right_w;
    at(Panel::kGait) = {rx, m, right_w, std::floor((h - 3 * m) * 0.64f)};
    const float insp_top = at(Panel::kGait).bottom() + m;
    at(Panel::kInspector) = {rx, insp_top, right_w, h - m - insp_top};

    // Bottom, between the columns: the diagram, then the log.
    const float mid_x = m + left_w + m;
    const float mid_w = rx - m - mid_x;
    const float bottom_h = std::floor(std::min(170.0f, 0.24f * h));
    const float diag_w = std::floor(mid_w * 0.55f);
    at(Panel::kDiagram) = {mid_x, h - m - bottom_h, diag_w, bottom_h};
    at(Panel::kLog) = {mid_x + diag_w + m, h - m - bottom_h, mid_w - diag_w - m, bottom_h};

    if (width_px < kLayoutMinWidth || height_px < kLayoutMinHeight)
        for (PanelRect& p : r) p = fitInside(p, width_px, height_px);
    return r;
}

PanelRect fitInside(const PanelRect& r, float width_px, float height_px) {
    PanelRect o = r;
    const float m = kLayoutMargin;
    o.w = std::clamp(o.w, 0.0f, std::max(0.0f, width_px - 2 * m));
    o.h = std::clamp(o.h, 0.0f, std::max(0.0f, height_px - 2 * m));
    o.x = std::clamp(o.x, std::min(m, width_px - o.w), std::max(0.0f, width_px - m - o.w));
    o.y = std::clamp(o.y, std::min(m, height_px - o.h), std::max(0.0f, height_px - m - o.h));
    o.x = std::max(o.x, 0.0f);
    o.y = std::max(o.y, 0.0f);
    return o;
}

PanelRect reanchor(const PanelRect& r, float old_w, float old_h, float new_w, float new_h) {
    PanelRect o = r;
    // Nearer the right edge than the left: keep the distance to the right edge.
    if (old_w - r.right() < r.x) o.x = new_w - (old_w - r.x);
    if (old_h - r.bottom() < r.y) o.y = new_h - (old_h - r.y);
    return fitInside(o, new_w, new_h);
}

bool overlaps(const PanelRect& a, const PanelRect& b) {
    return a.x < b.right() && b.x < a.right() && a.y < b.bottom() && b.y < a.bottom();
}

bool inside(const PanelRect& r, float width_px, float height_px) {
    return r.x >= 0.0f && r.y >= 0.0f && r.right() <= width_px && r.bottom() <= height_px;
}

std::string layoutFilePath(const std::string& explicit_path) {
    if (!explicit_path.empty()) return explicit_path;
    const char* xdg = std::getenv("XDG_CONFIG_HOME");
    if (xdg && *xdg) return std::string(xdg) + "/tarsus/demo-layout.ini";
    const char* home = std::getenv("HOME");
    if (home && *home) return std::string(home) + "/.config/tarsus/demo-layout.ini";
    return {};
}

}  // namespace tarsus::demo
