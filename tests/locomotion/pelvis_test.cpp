#include "tarsus/locomotion/pelvis.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "tarsus/core/rng.h"

using namespace tarsus;
using namespace tarsus::loco;

TEST_CASE("fitPlane", "[locomotion][pelvis]") {
    Rng rng(9);
    SECTION("recovers a tilted plane exactly, any up") {
        for (int seed = 0; seed < 16; ++seed) {
            const vec3 up = rng.unitVector();
            const vec3 n = safeNormalize(up + rng.unitVector() * 0.4f, up);
            const vec3 center = rng.unitVector();
            const float offset = rng.uniform(-0.5f, 0.5f);
            // Points on the plane n·(p - (center + up*offset)) = 0.
            std::vector<vec3> pts;
            const vec3 o = center + up * offset;
            const vec3 a = anyPerpendicular(n), b = glm::cross(n, a);
            for (int i = 0; i < 6; ++i)
                pts.push_back(o + a * rng.uniform(-1, 1) + b * rng.uniform(-1, 1));
            float h = 0.0f;
            vec3 fitted(0.0f);
            REQUIRE(fitPlane(pts, up, center, &h, &fitted));
            CHECK(glm::dot(fitted, n) == Approx(1.0f).margin(1e-4));
            CHECK(h == Approx(offset).margin(1e-4));
        }
    }
    SECTION("too few or collinear points") {
        float h = 7.0f;
        vec3 n(0.0f);
        const std::vector<vec3> two = {vec3(0), vec3(1, 0, 0)};
        CHECK_FALSE(fitPlane(two, vec3(0, 1, 0), vec3(0), &h, &n));
        const std::vector<vec3> line = {vec3(0), vec3(1, 0, 0), vec3(2, 0, 0), vec3(3, 0.1f, 0)};
        CHECK_FALSE(fitPlane(line, vec3(0, 1, 0), vec3(0), &h, &n));
        CHECK(h == 7.0f);
    }
    SECTION("nearly collinear feet fix no plane; the height stays near the feet's") {
        // Three or four feet in a strip, some on a platform a little above the others (a
        // beetle stepping off a moving platform): a plane through them, extrapolated to a
        // centre off the strip, put the body far below its feet.
        int refused = 0, fitted_n = 0;
        for (int seed = 0; seed < 400; ++seed) {
            const vec3 up = rng.unitVector();
            const vec3 a = anyPerpendicular(up), b = glm::cross(up, a);
            const float len = rng.uniform(0.05f, 1.0f);
            const float width = len * rng.uniform(0.0f, 0.3f);
            const vec3 center =
                a * rng.uniform(-1.0f, 1.0f) * len + b * rng.uniform(0.5f, 2.0f) * len;
            std::vector<vec3> pts;
            const int count = 3 + int(rng.uniform(0.0f, 2.0f));
            float lo = 1e30f, hi = -1e30f;
            for (int i = 0; i < count; ++i) {
                const float lift = rng.uniform(0.0f, 1.0f) < 0.5f ? 0.02f * len : 0.0f;
                pts.push_back(a * rng.uniform(-0.5f, 0.5f) * len +
                              b * rng.uniform(-0.5f, 0.5f) * width + up * lift);
                lo = std::min(lo, lift);
                hi = std::max(hi, lift);
            }
            float h = 0.0f;
            vec3 n(0.0f);
            if (!fitPlane(pts, up, center, &h, &n)) {
                ++refused;
                continue;
            }
            ++fitted_n;
            INFO("seed " << seed << ": width/length " << width / len << ", h " << h);
            CHECK(h >= lo - (hi - lo) - 1e-5f * len);
            CHECK(h <= hi + (hi - lo) + 1e-5f * len);
            CHECK(glm::dot(n, up) > 0.0f);
        }
        // Strips narrower than a tenth of their length are refused; wider ones fit.
        CHECK(refused > 50);
        CHECK(fitted_n > 50);
        const std::vector<vec3> strip = {vec3(0, 0, 0), vec3(1, 0.02f, 0.01f), vec3(2, 0, -0.01f)};
        float h = 7.0f;
        vec3 n(0.0f);
        CHECK_FALSE(fitPlane(strip, vec3(0, 1, 0), vec3(1, 0, 1), &h, &n));
        CHECK(h == 7.0f);
        // A well-spread fit with its centre among the feet is not biased by the bound.
        const std::vector<vec3> square = {vec3(-1, -0.1f, -1), vec3(1, 0.1f, -1), vec3(1, 0.1f, 1),
                                          vec3(-1, -0.1f, 1)};
        REQUIRE(fitPlane(square, vec3(0, 1, 0), vec3(0.5f, 0, 0.25f), &h, &n));
        CHECK(h == Approx(0.05f).margin(1e-5));
    }
}

TEST_CASE("updatePelvis", "[locomotion][pelvis]") {
    PelvisSettings ps;
    ps.standing_height_m = 0.1f;
    SECTION("rises onto a step smoothly, without overshoot") {
        PelvisState st;
        st.height_m = 0.1f;
        const float ground[1] = {0.05f};
        PelvisInput in;
        in.ground_heights_m = ground;
        in.have_ground = true;
        float prev = st.height_m;
        for (int f = 0; f < 120; ++f) {
            (void)updatePelvis(ps, in, 1.0f / 60.0f, st);
            CHECK(st.height_m >= prev - 1e-6f);
            CHECK(st.height_m <= 0.15f + 1e-4f);
            CHECK(st.height_m - prev < 0.01f);  // no jump
            prev = st.height_m;
        }
        CHECK(st.height_m == Approx(0.15f).margin(2e-3));
    }
    SECTION("tilts toward the stance-feet plane, within the limit") {
        PelvisState st;
        const std::vector<vec3> feet = {vec3(-0.1f, -0.05f, -0.1f), vec3(0.1f, 0.05f, -0.1f),
                                        vec3(-0.1f, -0.05f, 0.1f), vec3(0.1f, 0.05f, 0.1f)};
        PelvisInput in;
        in.stance_feet_ws = feet;
        quat q(1, 0, 0, 0);
        for (int f = 0; f < 120; ++f) q = updatePelvis(ps, in, 1.0f / 60.0f, st);
        const vec3 expect = glm::normalize(vec3(-0.5f, 1.0f, 0.0f));
        CHECK(glm::dot(st.normal_ws, expect) == Approx(1.0f).margin(1e-3));
        CHECK(glm::dot(q * vec3(0, 1, 0), expect) == Approx(1.0f).margin(1e-3));
        ps.max_tilt_rad = 0.2f;
        PelvisState st2;
        for (int f = 0; f < 120; ++f) (void)updatePelvis(ps, in, 1.0f / 60.0f, st2);
        CHECK(angleBetween(st2.normal_ws, vec3(0, 1, 0)) <= 0.2f + 1e-3f);
    }
    SECTION("leans into turns and stays finite on bad input") {
        PelvisState st;
        PelvisInput in;
        in.speed_mps = 1.0f;
        in.yaw_rate_radps = 1.0f;
        for (int f = 0; f < 60; ++f) (void)updatePelvis(ps, in, 1.0f / 60.0f, st);
        CHECK(st.lean_rad < 0.0f);
        in.speed_mps = std::nanf("");
        const quat q = updatePelvis(ps, in, std::nanf(""), st);
        CHECK(isFinite(q));
        CHECK(std::isfinite(st.height_m));
    }
}
