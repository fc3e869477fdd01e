#include "tarsus/core/math.h"

#include <catch2/catch.hpp>

#include "tarsus/core/rng.h"

using namespace tarsus;

TEST_CASE("rotationBetween takes from onto to", "[core][math]") {
    SECTION("random unit vectors") {
        for (uint64_t seed = 1; seed <= 200; ++seed) {
            Rng rng(seed);
            const vec3 a = rng.unitVector();
            const vec3 b = rng.unitVector();
            const quat q = rotationBetween(a, b);
            REQUIRE(isFinite(q));
            REQUIRE(glm::length(q * a - b) < 1e-5f);
            // The rotation axis is perpendicular to both (shortest arc).
            const vec3 axis(q.x, q.y, q.z);
            REQUIRE(std::abs(glm::dot(axis, a)) < 1e-5f);
        }
    }
    SECTION("parallel and antiparallel") {
        for (uint64_t seed = 1; seed <= 100; ++seed) {
            Rng rng(seed);
            const vec3 a = rng.unitVector();
            REQUIRE(glm::length(rotationBetween(a, a) * a - a) < 1e-6f);
            const quat q = rotationBetween(a, -a);
            REQUIRE(isFinite(q));
            REQUIRE(glm::length(q * a + a) < 1e-5f);
        }
    }
}

TEST_CASE("safeNormalize never returns NaN", "[core][math]") {
    const vec3 fb(0, 0, 1);
    REQUIRE(safeNormalize(vec3(0), fb) == fb);
    REQUIRE(safeNormalize(vec3(NAN, 0, 0), fb) == fb);
    REQUIRE(safeNormalize(vec3(INFINITY, 0, 0), fb) == fb);
    for (uint64_t seed = 1; seed <= 100; ++seed) {
        Rng rng(seed);
        const vec3 v = rng.unitVector() * rng.uniform(1e-6f, 1e6f);
        REQUIRE(std::abs(glm::length(safeNormalize(v, fb)) - 1.0f) < 1e-5f);
    }
}

TEST_CASE("angle helpers", "[core][math]") {
    SECTION("wrapAngle lands in (-pi, pi] and keeps the angle") {
        for (uint64_t seed = 1; seed <= 500; ++seed) {
            Rng rng(seed);
            const float a = rng.uniform(-100.0f, 100.0f);
            const float w = wrapAngle(a);
            REQUIRE(w > -kPi - 1e-6f);
            REQUIRE(w <= kPi + 1e-6f);
            REQUIRE(std::abs(std::sin(w) - std::sin(a)) < 1e-3f);
            REQUIRE(std::abs(std::cos(w) - std::cos(a)) < 1e-3f);
        }
        REQUIRE(wrapAngle(NAN) == 0.0f);
    }
    SECTION("signedAngle inverts angleAxis") {
        for (uint64_t seed = 1; seed <= 200; ++seed) {
            Rng rng(seed);
            const vec3 axis = rng.unitVector();
            const vec3 a = anyPerpendicular(axis);
            const float angle = rng.uniform(-3.0f, 3.0f);
            const vec3 b = glm::angleAxis(angle, axis) * a;
            REQUIRE(std::abs(signedAngle(a, b, axis) - angle) < 1e-4f);
            REQUIRE(std::abs(angleBetween(a, b) - std::abs(angle)) < 1e-4f);
        }
    }
}

TEST_CASE("frameFromUpForward is orthonormal and right-handed", "[core][math]") {
    for (uint64_t seed = 1; seed <= 200; ++seed) {
        Rng rng(seed);
        const vec3 up = rng.unitVector();
        const vec3 hint = seed % 10 == 0 ? up : rng.unitVector();  // includes degenerate hints
        const mat3 f = frameFromUpForward(up, hint);
        REQUIRE(glm::length(f[1] - up) < 1e-5f);
        for (int i = 0; i < 3; ++i) {
            REQUIRE(std::abs(glm::length(f[i]) - 1.0f) < 1e-5f);
            REQUIRE(std::abs(glm::dot(f[i], f[(i + 1) % 3])) < 1e-5f);
        }
        REQUIRE(glm::determinant(f) > 0.99f);
    }
}
