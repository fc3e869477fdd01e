#pragma once
// DebugDraw: how libraries emit debug geometry without depending on a renderer
// (as Recast's duDebugDraw). The demo's renderer implements it; tests can record it.

#include <cstdint>
#include <string_view>

#include "tarsus/core/math.h"

namespace tarsus {

/// RGBA colour, 8 bits per channel, packed 0xAABBGGRR.
using Color = uint32_t;
constexpr Color rgba(uint8_t r, uint8_t g, uint8_t b, uint8_t a = 255) {
    return Color(r) | (Color(g) << 8) | (Color(b) << 16) | (Color(a) << 24);
}

class DebugDraw {
public:
    virtual ~DebugDraw() = default;
    /// A segment in world space. unit: meter
    virtual void line(const vec3& a_ws, const vec3& b_ws, Color color) = 0;
    /// A point of the given screen size. unit: pixel
    virtual void point(const vec3& p_ws, float size_px, Color color) = 0;
    /// A wire sphere. unit: meter
    virtual void sphere(const vec3& center_ws, float radius_m, Color color) = 0;
    /// A text label anchored at a world point.
    virtual void text(const vec3& at_ws, std::string_view text, Color color) = 0;
};

}  // namespace tarsus
