#include "tarsus/ik/jacobian.h"

#include "ik_test_util.h"

using namespace tarsus;
using namespace tarsus::ik;
using namespace tarsus::ik::test;

namespace {

struct Case {
    JacobianMethod method;
    int max_iterations;
    double min_rate;
    double min_rate_limited;
    float straight_tol_rad;
};

void runProperties(const Case& k) {
    JacobianSettings s;
    s.method = k.method;
    s.max_iterations = k.max_iterations;
    JacobianWorkspace ws;
    const ChainSolver solve = [&](const ChainView& c, const vec3& t) {
        return solveJacobian(s, c, t, ws);
    };
    SolverTraits t;
    t.min_reach_rate = k.min_rate;
    t.min_reach_rate_limited = k.min_rate_limited;
    t.straight_tol_rad = k.straight_tol_rad;
    SECTION("bone lengths are preserved and the root never moves") {
        checkLengthsAndRoot(solve, t, 100);
    }
    SECTION("reachable targets are reached (measured success rate)") { checkReach(solve, t, 200); }
    SECTION("an unreachable target leaves the chain straight toward it") {
        checkUnreachableStraight(solve, t, 100);
    }
    SECTION("no constraint is violated after a solve") { checkConstraintsHold(solve, t, 100); }
    SECTION("degenerate input gives no NaN") { checkDegenerate(solve, t, 50); }
    SECTION("a target at infinity or NaN is invalid input") { checkInvalid(solve, t); }
    SECTION("the same input gives bitwise the same output") { checkDeterministic(solve, t, 30); }
    SECTION("forward kinematics of the recovered rotations reproduces the positions") {
        checkRotationRecovery(solve, t, 50);
    }
}

}  // namespace

TEST_CASE("solveJacobian transpose properties", "[ik][jacobian][transpose]") {
    runProperties({JacobianMethod::kTranspose, 1000, 0.8, 0.1, 0.05f});
}

TEST_CASE("solveJacobian pseudo-inverse properties", "[ik][jacobian][pinv]") {
    runProperties({JacobianMethod::kPseudoInverse, 200, 0.95, 0.1, 0.05f});
}

TEST_CASE("solveJacobian damped least squares properties", "[ik][jacobian][dls]") {
    runProperties({JacobianMethod::kDampedLeastSquares, 200, 0.95, 0.1, 0.05f});
}

TEST_CASE("solveJacobian selectively damped least squares properties", "[ik][jacobian][sdls]") {
    runProperties({JacobianMethod::kSelectivelyDamped, 300, 0.995, 0.1, 0.05f});
}

TEST_CASE("solveJacobian settings", "[ik][jacobian]") {
    SECTION("invalid settings are invalid input") {
        Rng rng(1);
        TestChain c = randomChain(rng, 3, Limits::kFree);
        JacobianWorkspace ws;
        JacobianSettings s;
        s.damping_m = -1.0f;
        REQUIRE(solveJacobian(s, c.view(), c.joints.back(), ws).status ==
                SolveStatus::kInvalidInput);
        s = JacobianSettings{};
        s.max_joint_step_rad = 0.0f;
        REQUIRE(solveJacobian(s, c.view(), c.joints.back(), ws).status ==
                SolveStatus::kInvalidInput);
        s = JacobianSettings{};
        s.singular_threshold = 1.0f;
        REQUIRE(solveJacobian(s, c.view(), c.joints.back(), ws).status ==
                SolveStatus::kInvalidInput);
    }
    SECTION("one workspace serves chains of different sizes") {
        JacobianWorkspace ws;
        JacobianSettings s;
        s.max_iterations = 200;
        for (int k = 0; k < 50; ++k) {
            Rng rng(uint64_t(k) + 5);
            TestChain c = randomChain(rng, 1 + rng.below(12), Limits::kFree);
            const SolveResult r = solveJacobian(s, c.view(), reachableTarget(rng, c), ws);
            REQUIRE(r.status != SolveStatus::kInvalidInput);
            REQUIRE(lengthsPreserved(c));
        }
    }
}
