#pragma once
// A small deterministic random generator (SplitMix64) whose float conversion is
// defined here, so that a seed gives the same sequence on every platform and
// standard library (std distributions are implementation-defined).

#include <cstdint>

#include "tarsus/core/math.h"

namespace tarsus {

class Rng {
public:
    explicit Rng(uint64_t seed) : state_(seed) {}

    uint64_t nextU64() {
        uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, 1), 24 bits of mantissa.
    float uniform() { return float(nextU64() >> 40) * (1.0f / 16777216.0f); }
    /// Uniform in [lo, hi).
    float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
    /// Uniform integer in [0, n), n > 0.
    uint32_t below(uint32_t n) { return uint32_t((nextU64() >> 32) * n >> 32); }
    /// Uniform direction on the unit sphere.
    vec3 unitVector() {
        const float z = uniform(-1.0f, 1.0f);
        const float a = uniform(0.0f, kTwoPi);
        const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        return vec3(r * std::cos(a), r * std::sin(a), z);
    }

private:
    uint64_t state_;
};

}  // namespace tarsus
