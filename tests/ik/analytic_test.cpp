#include "tarsus/ik/analytic.h"

#include <catch2/catch.hpp>

#include "tarsus/core/rng.h"

using namespace tarsus;
using namespace tarsus::ik;

TEST_CASE("solveOneBone2d", "[ik][analytic]") {
    SECTION("a target on the circle is reached, others give the direction") {
        for (int s = 0; s < 1000; ++s) {
            Rng rng(uint64_t(s) + 1);
            const float len = rng.uniform(0.01f, 2.0f);
            const float a = rng.uniform(-kPi, kPi);
            const vec2 dir(std::cos(a), std::sin(a));
            const OneBone2d on = solveOneBone2d(len, dir * len);
            REQUIRE(on.result.status == SolveStatus::kReached);
            REQUIRE(std::abs(wrapAngle(on.angle_rad - a)) < 1e-4f);
            const OneBone2d off = solveOneBone2d(len, dir * len * rng.uniform(1.1f, 3.0f));
            REQUIRE(off.result.status == SolveStatus::kUnreachable);
            REQUIRE(std::abs(wrapAngle(off.angle_rad - a)) < 1e-4f);
        }
    }
    SECTION("degenerate and invalid input") {
        const OneBone2d at_root = solveOneBone2d(1.0f, vec2(0));
        REQUIRE(std::isfinite(at_root.angle_rad));
        REQUIRE(at_root.result.status == SolveStatus::kUnreachable);
        REQUIRE(solveOneBone2d(0.0f, vec2(0)).result.status == SolveStatus::kReached);
        REQUIRE(solveOneBone2d(-1.0f, vec2(1, 0)).result.status == SolveStatus::kInvalidInput);
        REQUIRE(solveOneBone2d(1.0f, vec2(NAN, 0)).result.status == SolveStatus::kInvalidInput);
        REQUIRE(solveOneBone2d(1.0f, vec2(INFINITY, 0)).result.status ==
                SolveStatus::kInvalidInput);
    }
}

TEST_CASE("solveTwoBone2d", "[ik][analytic]") {
    SECTION("both elbow solutions reach every reachable target and mirror each other") {
        for (int s = 0; s < 2000; ++s) {
            Rng rng(uint64_t(s) + 10);
            const float l1 = rng.uniform(0.05f, 1.0f), l2 = rng.uniform(0.05f, 1.0f);
            const TwoBonePose2d truth{rng.uniform(-kPi, kPi), rng.uniform(-3.0f, 3.0f)};
            const vec2 target = twoBoneEnd2d(l1, l2, truth);
            const TwoBone2d out = solveTwoBone2d(l1, l2, target);
            REQUIRE(out.result.status == SolveStatus::kReached);
            for (const TwoBonePose2d& p : out.solutions)
                REQUIRE(glm::distance(twoBoneEnd2d(l1, l2, p), target) < 1e-4f);
            REQUIRE(out.solutions[0].elbow_rad >= 0.0f);
            REQUIRE(out.solutions[1].elbow_rad == Approx(-out.solutions[0].elbow_rad));
            // One of the two is the pose the target came from.
            const float e0 = std::abs(out.solutions[0].elbow_rad - truth.elbow_rad);
            const float e1 = std::abs(out.solutions[1].elbow_rad - truth.elbow_rad);
            REQUIRE(std::min(e0, e1) < 2e-2f);
        }
    }
    SECTION("unreachable targets stretch (or fold) the chain toward them") {
        for (int s = 0; s < 1000; ++s) {
            Rng rng(uint64_t(s) + 20);
            const float l1 = rng.uniform(0.05f, 1.0f), l2 = rng.uniform(0.05f, 1.0f);
            const float a = rng.uniform(-kPi, kPi);
            const vec2 dir(std::cos(a), std::sin(a));
            const TwoBone2d far = solveTwoBone2d(l1, l2, dir * (l1 + l2) * rng.uniform(1.1f, 3.0f));
            REQUIRE(far.result.status == SolveStatus::kUnreachable);
            REQUIRE(far.solutions[0].elbow_rad == Approx(0.0f).margin(1e-3));
            REQUIRE(glm::distance(glm::normalize(twoBoneEnd2d(l1, l2, far.solutions[0])), dir) <
                    1e-3f);
        }
    }
    SECTION("degenerate and invalid input give no NaN") {
        for (const vec2& t : {vec2(0), vec2(1e-9f, 0)}) {
            const TwoBone2d out = solveTwoBone2d(0.5f, 0.5f, t);
            REQUIRE(out.result.status == SolveStatus::kReached);
            REQUIRE(std::isfinite(out.solutions[0].root_rad));
            REQUIRE(std::isfinite(out.solutions[0].elbow_rad));
        }
        const TwoBone2d zero = solveTwoBone2d(0.0f, 0.0f, vec2(1, 1));
        REQUIRE(zero.result.status == SolveStatus::kUnreachable);
        REQUIRE(std::isfinite(zero.solutions[1].root_rad));
        REQUIRE(solveTwoBone2d(1, 1, vec2(NAN, 0)).result.status == SolveStatus::kInvalidInput);
        REQUIRE(solveTwoBone2d(1, 1, vec2(0, -INFINITY)).result.status ==
                SolveStatus::kInvalidInput);
        REQUIRE(solveTwoBone2d(-1, 1, vec2(0, 1)).result.status == SolveStatus::kInvalidInput);
    }
    SECTION("the same input gives bitwise the same output") {
        for (int s = 0; s < 200; ++s) {
            Rng rng(uint64_t(s) + 30);
            const vec2 t(rng.uniform(-2, 2), rng.uniform(-2, 2));
            const TwoBone2d a = solveTwoBone2d(0.7f, 0.9f, t), b = solveTwoBone2d(0.7f, 0.9f, t);
            REQUIRE(std::memcmp(&a.solutions, &b.solutions, sizeof(a.solutions)) == 0);
        }
    }
}
