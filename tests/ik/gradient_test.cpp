#include "tarsus/ik/gradient.h"

#include "ik_test_util.h"

using namespace tarsus;
using namespace tarsus::ik;
using namespace tarsus::ik::test;

namespace {
SolveResult descend(const ChainView& c, const vec3& t) {
    GradientSettings s;
    s.max_iterations = 2000;
    return solveGradientDescent(s, c, t);
}
}  // namespace

TEST_CASE("solveGradientDescent properties", "[ik][gradient]") {
    SolverTraits t;
    t.min_reach_rate = 0.8;
    t.min_reach_rate_limited = 0.1;
    t.straight_tol_rad = 0.05f;
    SECTION("bone lengths are preserved and the root never moves") {
        checkLengthsAndRoot(descend, t, 60);
    }
    SECTION("reachable targets are reached (measured success rate)") {
        checkReach(descend, t, 100);
    }
    SECTION("an unreachable target leaves the chain straight toward it") {
        checkUnreachableStraight(descend, t, 60);
    }
    SECTION("no constraint is violated after a solve") { checkConstraintsHold(descend, t, 60); }
    SECTION("degenerate input gives no NaN") { checkDegenerate(descend, t, 30); }
    SECTION("a target at infinity or NaN is invalid input") { checkInvalid(descend, t); }
    SECTION("the same input gives bitwise the same output") { checkDeterministic(descend, t, 20); }
    SECTION("forward kinematics of the recovered rotations reproduces the positions") {
        checkRotationRecovery(descend, t, 30);
    }
    SECTION("the error never grows from one accepted step to the next") {
        for (int k = 0; k < 100; ++k) {
            Rng rng(uint64_t(k) + 77);
            TestChain c = randomChain(rng, 2 + rng.below(6), Limits::kFree);
            const vec3 target = reachableTarget(rng, c);
            GradientSettings s;
            s.max_iterations = 1;
            float prev = glm::distance(c.joints.back(), target);
            for (int step = 0; step < 20; ++step) {
                const SolveResult r = solveGradientDescent(s, c.view(), target);
                REQUIRE(r.error_m <= prev + 1e-6f);
                prev = r.error_m;
            }
        }
    }
}
