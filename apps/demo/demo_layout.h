#pragma once
// Where the demo's panels go: a default layout computed from the viewport (every panel
// inside it, none over another, at 1280 x 720 and up), re-anchored when the window is
// resized (a panel keeps its distance to the edges it is nearest to), and the file the
// layout is kept in (Dear ImGui's ini text, beside the user's config). Plain data and
// functions, without ImGui: the unit tests check them for many viewport sizes.

#include <array>
#include <cstddef>
#include <string>

namespace tarsus::demo {

/// The demo's panels, each one Dear ImGui window.
enum class Panel : int {
    kToolbar,    ///< modes, camera and time buttons
    kStats,      ///< fps, stage times, LOD counts, crowd-wide settings
    kSpawn,      ///< what to spawn, the creature list
    kGait,       ///< the selected creature's gait, files, undo/redo
    kInspector,  ///< per-leg state of the selected creature
    kObstacles,  ///< the obstacle list
    kDiagram,    ///< the gait diagram over the last seconds
    kLog,        ///< every status and error line
};
inline constexpr size_t kPanelCount = 8;

/// The window title of a panel (its ImGui name, also its key in the ini file).
const char* panelTitle(Panel p);
/// The name --panel uses ("gait", "spawn", "obstacles", "inspector", "log"), or "".
const char* panelOption(Panel p);

/// A rectangle in pixels, origin top-left.
struct PanelRect {
    float x = 0.0f, y = 0.0f;  ///< top-left corner. unit: pixel
    float w = 0.0f, h = 0.0f;  ///< size, >= 0. unit: pixel
    float right() const { return x + w; }
    float bottom() const { return y + h; }
};

/// Gap between panels and to the window's edges. unit: pixel
inline constexpr float kLayoutMargin = 6.0f;
/// The smallest viewport the default layout is made for (below it, panels are shrunk to
/// stay inside but may overlap). unit: pixel
inline constexpr float kLayoutMinWidth = 1280.0f, kLayoutMinHeight = 720.0f;

/// The default layout for a viewport of width × height pixels: a toolbar at the top
/// left, stats, spawn and obstacles down the left, gait and inspector down the right,
/// the gait diagram and the log along the bottom between them.
std::array<PanelRect, kPanelCount> defaultLayout(float width_px, float height_px);

/// `r` after the viewport went from old to new size: each axis keeps the distance to the
/// nearer edge (a panel on the right stays on the right), then the rectangle is shrunk
/// and moved to lie inside the new viewport.
PanelRect reanchor(const PanelRect& r, float old_w, float old_h, float new_w, float new_h);

/// `r` moved (and, if it must, shrunk) to lie inside the viewport, `kLayoutMargin` from
/// its edges where there is room.
PanelRect fitInside(const PanelRect& r, float width_px, float height_px);

/// Do two rectangles share any area (touching edges do not count)?
bool overlaps(const PanelRect& a, const PanelRect& b);
/// Is `r` wholly inside a viewport of width × height?
bool inside(const PanelRect& r, float width_px, float height_px);

/// Where the layout is kept: `explicit_path` when given, else demo-layout.ini in
/// $XDG_CONFIG_HOME/tarsus, else in $HOME/.config/tarsus; "" when neither is set.
std::string layoutFilePath(const std::string& explicit_path);

}  // namespace tarsus::demo
