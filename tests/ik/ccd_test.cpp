#include "tarsus/ik/ccd.h"

#include "ik_test_util.h"

using namespace tarsus;
using namespace tarsus::ik;
using namespace tarsus::ik::test;

namespace {
SolveResult ccd(const ChainView& c, const vec3& t) {
    CcdSettings s;
    s.max_iterations = 300;
    return solveCcd(s, c, t);
}
}  // namespace

TEST_CASE("solveCcd properties", "[ik][ccd]") {
    SolverTraits t;
    t.min_reach_rate = 0.95;
    t.min_reach_rate_limited = 0.3;
    t.straight_tol_rad = 2e-2f;  // CCD straightens asymptotically
    SECTION("bone lengths are preserved and the root never moves") {
        checkLengthsAndRoot(ccd, t, 200);
    }
    SECTION("reachable targets are reached (measured success rate)") { checkReach(ccd, t, 300); }
    SECTION("an unreachable target leaves the chain straight toward it") {
        checkUnreachableStraight(ccd, t, 200);
    }
    SECTION("no constraint is violated after a solve") { checkConstraintsHold(ccd, t, 200); }
    SECTION("degenerate input gives no NaN") { checkDegenerate(ccd, t, 100); }
    SECTION("a target at infinity or NaN is invalid input") { checkInvalid(ccd, t); }
    SECTION("the same input gives bitwise the same output") { checkDeterministic(ccd, t, 50); }
    SECTION("forward kinematics of the recovered rotations reproduces the positions") {
        checkRotationRecovery(ccd, t, 100);
    }
    SECTION("a capped step still converges on reachable targets") {
        CcdSettings s;
        s.max_iterations = 300;
        s.max_angle_rad = 0.2f;
        const auto capped = [&](const ChainView& c, const vec3& target) {
            return solveCcd(s, c, target);
        };
        SolverTraits u = t;
        u.constraints = false;
        checkReach(capped, u, 100);
    }
}
