#pragma once
// Small math helpers over GLM shared by every module. All functions are total:
// degenerate input (zero vectors, parallel vectors) gives a documented fallback,
// never NaN.

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <cstdint>

namespace tarsus {

using glm::mat3;
using glm::mat4;
using glm::quat;
using glm::vec2;
using glm::vec3;
using glm::vec4;

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kTwoPi = 2.0f * kPi;
/// Length below which a vector is treated as zero. unit: meter (or unitless).
inline constexpr float kEpsilonLength = 1e-9f;

inline bool isFinite(float x) { return std::isfinite(x); }
inline bool isFinite(const vec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }
inline bool isFinite(const vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool isFinite(const quat& q) {
    return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}

/// v / |v|, or `fallback` when |v| is below kEpsilonLength or not finite. (Inline: it runs
/// for every ray hit and every candidate footprint, where a call cost as much as the work.)
inline vec3 safeNormalize(const vec3& v, const vec3& fallback) {
    const float len = glm::length(v);
    if (!(len > kEpsilonLength) || !std::isfinite(len)) return fallback;
    return v / len;
}
inline vec2 safeNormalize(const vec2& v, const vec2& fallback) {
    const float len = glm::length(v);
    if (!(len > kEpsilonLength) || !std::isfinite(len)) return fallback;
    return v / len;
}

/// Some unit vector perpendicular to the unit vector n.
vec3 anyPerpendicular(const vec3& n);

/// The shortest rotation taking unit vector `from` to unit vector `to`
/// (axis from×to, angle acos(from·to)). Antiparallel vectors rotate by pi about
/// an arbitrary perpendicular axis.
quat rotationBetween(const vec3& from, const vec3& to);

/// Angle between two unit vectors in [0, pi], robust near 0 and pi (atan2 form).
float angleBetween(const vec3& a, const vec3& b);

/// Signed angle from a to b about `axis` (right-handed), in (-pi, pi].
float signedAngle(const vec3& a, const vec3& b, const vec3& axis);

/// Wraps an angle to (-pi, pi]. unit: radian.
float wrapAngle(float radians);

/// v with its component along unit vector n removed.
inline vec3 projectOnPlane(const vec3& v, const vec3& n) { return v - n * glm::dot(v, n); }

/// Hermite smoothstep on [0, 1] (ease-in, ease-out), clamped.
inline float smoothstep01(float t) {
    t = glm::clamp(t, 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

/// Exponential smoothing factor for a spring-like follower: 1 - exp(-dt / tau).
inline float smoothingAlpha(float dt_s, float tau_s) {
    if (!(tau_s > 0.0f)) return 1.0f;
    return 1.0f - std::exp(-dt_s / tau_s);
}

/// A right-handed orthonormal frame (columns: right, up, forward) whose up is the
/// given unit vector and whose forward is `forward_hint` projected on the plane.
mat3 frameFromUpForward(const vec3& up, const vec3& forward_hint);

}  // namespace tarsus
