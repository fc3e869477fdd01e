#include "tarsus/core/math.h"

#include <algorithm>

namespace tarsus {

vec3 anyPerpendicular(const vec3& n) {
    // Cross with the world axis least aligned with n.
    const vec3 a = std::abs(n.x) < 0.57735f ? vec3(1, 0, 0)
                   : std::abs(n.y) < 0.57735f ? vec3(0, 1, 0)
                                              : vec3(0, 0, 1);
    return glm::normalize(glm::cross(n, a));
}

quat rotationBetween(const vec3& from, const vec3& to) {
    const float d = glm::dot(from, to);
    if (d >= 1.0f - 1e-7f) return quat(1, 0, 0, 0);
    if (d <= -1.0f + 1e-7f) return glm::angleAxis(kPi, anyPerpendicular(from));
    // Half-angle form: q = (1 + d, from × to), normalised. Stable away from d = -1.
    const vec3 c = glm::cross(from, to);
    return glm::normalize(quat(1.0f + d, c.x, c.y, c.z));
}

float angleBetween(const vec3& a, const vec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

float signedAngle(const vec3& a, const vec3& b, const vec3& axis) {
    return std::atan2(glm::dot(glm::cross(a, b), axis), glm::dot(a, b));
}

float wrapAngle(float radians) {
    if (!std::isfinite(radians)) return 0.0f;
    float r = std::fmod(radians + kPi, kTwoPi);
    if (r <= 0.0f) r += kTwoPi;
    return r - kPi;
}

mat3 frameFromUpForward(const vec3& up_in, const vec3& forward_hint) {
    const vec3 up = safeNormalize(up_in, vec3(0, 1, 0));
    vec3 fwd = projectOnPlane(forward_hint, up);
    // A hint (nearly) along up leaves only rounding noise: pick any perpendicular.
    if (!(glm::length(fwd) > 1e-4f * glm::length(forward_hint))) fwd = anyPerpendicular(up);
    const vec3 right = safeNormalize(glm::cross(up, fwd), anyPerpendicular(up));
    fwd = glm::cross(right, up);
    return mat3(right, up, fwd);
}

}  // namespace tarsus
