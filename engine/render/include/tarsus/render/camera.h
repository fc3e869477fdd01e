#pragma once
// An orbit camera (yaw/pitch/distance about a target) with pan, zoom and follow, and
// picking rays from screen coordinates. World up is +y for the renderer's camera only.

#include "tarsus/core/math.h"

namespace tarsus::render {

struct OrbitCamera {
    vec3 target_ws{0.0f};      ///< point looked at. unit: meter
    float yaw_rad = 0.6f;      ///< about +y; 0 looks toward -z
    float pitch_rad = 0.6f;    ///< elevation, clamped to (-1.5, 1.5)
    float distance_m = 12.0f;  ///< from target to eye; clamped to [0.05, 5000]
    float fov_y_rad = 0.9f;    ///< vertical field of view
    float near_m = 0.02f;      ///< near plane. unit: meter
    float far_m = 3000.0f;     ///< far plane. unit: meter

    vec3 eye() const;
    mat4 view() const;
    mat4 projection(float aspect) const;

    /// Rotates by screen-space drags (radians).
    void orbit(float d_yaw_rad, float d_pitch_rad);
    /// Moves the target in the view plane by a drag of (dx, dy) pixels in a viewport
    /// `height_px` tall, so that the point under the cursor follows it.
    void pan(float dx_px, float dy_px, float height_px);
    /// Multiplies the distance by `factor` (> 0).
    void zoom(float factor);
    /// Eases the target toward `point_ws` with time constant tau_s.
    void follow(const vec3& point_ws, float dt_s, float tau_s = 0.25f);
};

struct PickRay {
    vec3 origin_ws;
    vec3 direction_ws;  ///< unit
};

/// The ray through pixel (x_px, y_px) (origin top-left) of a width × height viewport.
PickRay pickRay(const OrbitCamera& cam, float x_px, float y_px, float width_px, float height_px);

/// Projects a world point to pixels (origin top-left); false when behind the camera.
bool projectToScreen(const OrbitCamera& cam, const vec3& p_ws, float width_px, float height_px,
                     vec2* out_px);

}  // namespace tarsus::render
