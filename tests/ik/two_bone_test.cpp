#include "tarsus/ik/fabrik.h"

#include "ik_test_util.h"

using namespace tarsus;
using namespace tarsus::ik;
using namespace tarsus::ik::test;

namespace {
SolverTraits twoBoneTraits() {
    SolverTraits t;
    t.min_bones = t.max_bones = 2;
    t.min_reach_rate = 1.0;  // closed form: every reachable target
    t.min_reach_rate_limited = 0.0;
    t.straight_tol_rad = 1e-3f;
    return t;
}
}  // namespace

TEST_CASE("solveTwoBone properties", "[ik][two_bone]") {
    const SolverTraits t = twoBoneTraits();
    SECTION("bone lengths are preserved and the root never moves") {
        checkLengthsAndRoot(solveTwoBone, t, 300);
    }
    SECTION("reachable targets are reached (measured success rate)") {
        checkReach(solveTwoBone, t, 500);
    }
    SECTION("an unreachable target leaves the chain straight toward it") {
        checkUnreachableStraight(solveTwoBone, t, 300);
    }
    SECTION("no constraint is violated after a solve") {
        checkConstraintsHold(solveTwoBone, t, 300);
    }
    SECTION("degenerate input gives no NaN") { checkDegenerate(solveTwoBone, t, 200); }
    SECTION("a target at infinity or NaN is invalid input") { checkInvalid(solveTwoBone, t); }
    SECTION("the same input gives bitwise the same output") {
        checkDeterministic(solveTwoBone, t, 100);
    }
    SECTION("forward kinematics of the recovered rotations reproduces the positions") {
        checkRotationRecovery(solveTwoBone, t, 200);
    }
    SECTION("a chain of three bones is invalid input") {
        Rng rng(5);
        TestChain c = randomChain(rng, 3, Limits::kFree);
        REQUIRE(solveTwoBone(c.view(), c.joints.back()).status == SolveStatus::kInvalidInput);
    }
    SECTION("the knee lies in the plane of root, target and pole, on the pole's side") {
        for (int s = 0; s < 300; ++s) {
            Rng rng(uint64_t(s) + 40);
            TestChain c = randomChain(rng, 2, Limits::kFree);
            const vec3 target = reachableTarget(rng, c);
            c.pole = c.joints[0] + rng.unitVector() * 3.0f;
            c.use_pole = true;
            const vec3 axis = safeNormalize(target - c.joints[0], vec3(0, 1, 0));
            const vec3 pole_dir = projectOnPlane(c.pole - c.joints[0], axis);
            if (glm::length(pole_dir) < 0.1f) continue;
            REQUIRE(solveTwoBone(c.view(), target).status == SolveStatus::kReached);
            const vec3 knee = projectOnPlane(c.joints[1] - c.joints[0], axis);
            if (glm::length(knee) < 1e-3f) continue;  // straight or folded: no side
            REQUIRE(angleBetween(glm::normalize(knee), glm::normalize(pole_dir)) < 1e-3f);
        }
    }
}
