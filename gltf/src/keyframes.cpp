#include "tarsus/gltf/keyframes.h"

#include <algorithm>
#include <cmath>

namespace tarsus::gltf {

// The chord |a - b| of aligned unit quaternions is 2 sin(angle / 4): unlike acos(dot),
// it keeps its precision in float for the sub-milliradian angles that matter here.
float quatAngle(const quat& a, const quat& b) {
    const quat d = glm::dot(a, b) < 0.0f ? a + b : a - b;
    const float chord = std::min(2.0f, std::sqrt(glm::dot(d, d)));
    return 4.0f * std::asin(0.5f * chord);
}

namespace {

// The greedy pass over any channel type; `fits(i, j)` tells whether every sample
// strictly between i and j is within tolerance of the interpolation of i and j.
template <class Fits>
std::vector<uint32_t> greedyKeys(uint32_t n, Fits fits) {
    std::vector<uint32_t> keep;
    if (n == 0) return keep;
    keep.push_back(0);
    uint32_t i = 0;
    while (i + 1 < n) {
        // Largest good end j found by doubling the span, then bisection between the
        // last good and the first bad end.
        uint32_t good = i + 1, step = 1;
        uint32_t bad = n;
        while (true) {
            const uint32_t j = std::min<uint32_t>(n - 1, i + 1 + step);
            if (j <= good) break;
            if (fits(i, j)) {
                good = j;
                if (j == n - 1) break;
                step *= 2;
            } else {
                bad = j;
                break;
            }
        }
        while (bad < n && bad - good > 1) {
            const uint32_t mid = good + (bad - good) / 2;
            if (fits(i, mid))
                good = mid;
            else
                bad = mid;
        }
        keep.push_back(good);
        i = good;
    }
    return keep;
}

}  // namespace

std::vector<uint32_t> reduceVec3Keys(std::span<const float> t, std::span<const vec3> v,
                                     float tolerance_m) {
    const uint32_t n = uint32_t(std::min(t.size(), v.size()));
    const float tol2 = tolerance_m * tolerance_m;
    return greedyKeys(n, [&](uint32_t i, uint32_t j) {
        const float span = t[j] - t[i];
        for (uint32_t k = i + 1; k < j; ++k) {
            const float u = (t[k] - t[i]) / span;
            const vec3 d = v[i] + (v[j] - v[i]) * u - v[k];
            if (glm::dot(d, d) > tol2) return false;
        }
        return true;
    });
}

std::vector<uint32_t> reduceQuatKeys(std::span<const float> t, std::span<const quat> q,
                                     float tolerance_rad) {
    const uint32_t n = uint32_t(std::min(t.size(), q.size()));
    // The chord test of quatAngle without an asin per sample: angle <= tol is
    // |q - s| <= 2 sin(tol / 4).
    const float max_chord = 2.0f * std::sin(0.25f * std::min(tolerance_rad, kPi));
    const float max_chord2 = max_chord * max_chord;
    return greedyKeys(n, [&](uint32_t i, uint32_t j) {
        const float span = t[j] - t[i];
        for (uint32_t k = i + 1; k < j; ++k) {
            const float u = (t[k] - t[i]) / span;
            const quat s = glm::slerp(q[i], q[j], u);
            const quat d = glm::dot(s, q[k]) < 0.0f ? s + q[k] : s - q[k];
            if (glm::dot(d, d) > max_chord2) return false;
        }
        return true;
    });
}

}  // namespace tarsus::gltf
