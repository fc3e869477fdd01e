#include "tarsus/render/camera.h"

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

namespace tarsus::render {

vec3 OrbitCamera::eye() const {
    const float cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
    const vec3 back(std::sin(yaw_rad) * cp, sp, std::cos(yaw_rad) * cp);
    return target_ws + back * distance_m;
}

mat4 OrbitCamera::view() const { return glm::lookAt(eye(), target_ws, vec3(0, 1, 0)); }

mat4 OrbitCamera::projection(float aspect) const {
    return glm::perspective(fov_y_rad, std::max(aspect, 1e-3f), near_m, far_m);
}

void OrbitCamera::orbit(float d_yaw_rad, float d_pitch_rad) {
    yaw_rad = wrapAngle(yaw_rad + d_yaw_rad);
    pitch_rad = std::clamp(pitch_rad + d_pitch_rad, -1.5f, 1.5f);
}

void OrbitCamera::pan(float dx_px, float dy_px, float height_px) {
    const mat4 v = view();
    const vec3 right(v[0][0], v[1][0], v[2][0]);
    const vec3 up(v[0][1], v[1][1], v[2][1]);
    const float meters_per_px =
        2.0f * distance_m * std::tan(fov_y_rad * 0.5f) / std::max(height_px, 1.0f);
    target_ws += (-right * dx_px + up * dy_px) * meters_per_px;
}

void OrbitCamera::zoom(float factor) {
    if (!(factor > 0.0f) || !std::isfinite(factor)) return;
    distance_m = std::clamp(distance_m * factor, 0.05f, 5000.0f);
}

void OrbitCamera::follow(const vec3& point_ws, float dt_s, float tau_s) {
    if (!isFinite(point_ws)) return;
    target_ws += (point_ws - target_ws) * smoothingAlpha(dt_s, tau_s);
}

PickRay pickRay(const OrbitCamera& cam, float x_px, float y_px, float width_px, float height_px) {
    const float aspect = width_px / std::max(height_px, 1.0f);
    const mat4 inv = glm::inverse(cam.projection(aspect) * cam.view());
    const float nx = 2.0f * x_px / std::max(width_px, 1.0f) - 1.0f;
    const float ny = 1.0f - 2.0f * y_px / std::max(height_px, 1.0f);
    vec4 a = inv * vec4(nx, ny, -1.0f, 1.0f);
    vec4 b = inv * vec4(nx, ny, 1.0f, 1.0f);
    a /= a.w;
    b /= b.w;
    PickRay r;
    r.origin_ws = vec3(a);
    r.direction_ws = safeNormalize(vec3(b) - vec3(a), vec3(0, 0, -1));
    return r;
}

bool projectToScreen(const OrbitCamera& cam, const vec3& p_ws, float width_px, float height_px,
                     vec2* out_px) {
    const float aspect = width_px / std::max(height_px, 1.0f);
    const vec4 c = cam.projection(aspect) * cam.view() * vec4(p_ws, 1.0f);
    if (c.w <= 1e-6f) return false;
    const vec3 ndc = vec3(c) / c.w;
    *out_px = vec2((ndc.x * 0.5f + 0.5f) * width_px, (0.5f - ndc.y * 0.5f) * height_px);
    return true;
}

}  // namespace tarsus::render
