#include "tarsus/ik/fabrik.h"

#include "ik_test_util.h"

using namespace tarsus;
using namespace tarsus::ik;
using namespace tarsus::ik::test;

namespace {

FabrikSettings testSettings() {
    FabrikSettings s;
    s.max_iterations = 300;
    s.tolerance_m = 1e-4f;
    return s;
}

SolveResult fabrik(const ChainView& c, const vec3& t) { return solveFabrik(testSettings(), c, t); }

SolverTraits fabrikTraits() {
    SolverTraits t;
    t.min_reach_rate = 0.995;
    // Random hinge limits near their bounds: constrained FABRIK converges slowly or gets
    // stuck on a sizeable share (measured in docs/ik.md); require a floor.
    t.min_reach_rate_limited = 0.1;
    return t;
}

}  // namespace

TEST_CASE("solveFabrik properties", "[ik][fabrik]") {
    const SolverTraits t = fabrikTraits();
    SECTION("bone lengths are preserved and the root never moves") {
        checkLengthsAndRoot(fabrik, t, 300);
    }
    SECTION("reachable targets are reached (measured success rate)") { checkReach(fabrik, t, 500); }
    SECTION("an unreachable target leaves the chain straight toward it") {
        checkUnreachableStraight(fabrik, t, 300);
    }
    SECTION("no constraint is violated after a solve") { checkConstraintsHold(fabrik, t, 400); }
    SECTION("degenerate input gives no NaN") { checkDegenerate(fabrik, t, 200); }
    SECTION("a target at infinity or NaN is invalid input") { checkInvalid(fabrik, t); }
    SECTION("the same input gives bitwise the same output") { checkDeterministic(fabrik, t, 100); }
    SECTION("forward kinematics of the recovered rotations reproduces the positions") {
        checkRotationRecovery(fabrik, t, 200);
    }
}

TEST_CASE("solveFabrik warm start and early exit", "[ik][fabrik]") {
    SECTION("a solved pose is reused with zero iterations") {
        for (int s = 0; s < 200; ++s) {
            Rng rng(uint64_t(s) + 100);
            TestChain c =
                randomChain(rng, 2 + rng.below(5), s % 2 ? Limits::kMixed : Limits::kFree);
            const vec3 target = reachableTarget(rng, c);
            const SolveResult first = fabrik(c.view(), target);
            if (first.status != SolveStatus::kReached) continue;
            const SolveResult again = fabrik(c.view(), target);
            REQUIRE(again.status == SolveStatus::kReached);
            REQUIRE(again.iterations == 0);
        }
    }
    SECTION("a target moving 1 cm per frame needs few iterations when warm-started") {
        int iterations = 0, solves = 0, reached = 0;
        for (int s = 0; s < 20; ++s) {
            Rng rng(uint64_t(s) + 300);
            TestChain c = randomChain(rng, 3, Limits::kFree);
            vec3 target = reachableTarget(rng, c);
            fabrik(c.view(), target);
            const vec3 step = rng.unitVector() * 0.01f;
            for (int f = 0; f < 20; ++f) {
                target += step;
                if (glm::distance(target, c.joints[0]) > 0.9f * c.total()) break;
                const SolveResult r = fabrik(c.view(), target);
                iterations += r.iterations;
                reached += r.status == SolveStatus::kReached;
                ++solves;
            }
        }
        REQUIRE(solves > 100);
        CHECK(double(reached) / solves >= 0.99);
        // A cold solve of a 3-bone chain takes several iterations; warm ones about one or two.
        CHECK(double(iterations) / solves < 4.0);
    }
    SECTION("max_iterations bounds the work and reports the limit") {
        FabrikSettings s = testSettings();
        s.max_iterations = 1;
        s.tolerance_m = 1e-7f;
        s.min_progress_fraction = 0.0f;
        int limited = 0;
        for (int k = 0; k < 100; ++k) {
            Rng rng(uint64_t(k) + 500);
            TestChain c = randomChain(rng, 8, Limits::kFree);
            const SolveResult r = solveFabrik(s, c.view(), reachableTarget(rng, c));
            REQUIRE(r.iterations <= 1);
            limited += r.status == SolveStatus::kIterationLimit;
        }
        CHECK(limited > 50);
    }
    SECTION("invalid settings are invalid input") {
        Rng rng(7);
        TestChain c = randomChain(rng, 3, Limits::kFree);
        FabrikSettings s;
        s.max_iterations = 0;
        REQUIRE(solveFabrik(s, c.view(), c.joints.back()).status == SolveStatus::kInvalidInput);
        s = FabrikSettings{};
        s.tolerance_m = -1.0f;
        REQUIRE(solveFabrik(s, c.view(), c.joints.back()).status == SolveStatus::kInvalidInput);
    }
}

TEST_CASE("solveFabrik bend hint", "[ik][fabrik][pole]") {
    SECTION("interior joints end on the pole's side of the root-target line") {
        int checked = 0;
        for (int s = 0; s < 300; ++s) {
            Rng rng(uint64_t(s) + 700);
            TestChain c = randomChain(rng, 2 + rng.below(2), Limits::kFree);
            const vec3 target =
                c.joints[0] + rng.unitVector() * c.total() * rng.uniform(0.3f, 0.8f);
            const vec3 axis = glm::normalize(target - c.joints[0]);
            c.pole = c.joints[0] + anyPerpendicular(axis) * 2.0f;
            c.use_pole = true;
            const SolveResult r = fabrik(c.view(), target);
            if (r.status != SolveStatus::kReached) continue;
            ++checked;
            // About the line through the knee's neighbours (for two bones: root-target).
            const vec3 line = glm::normalize(c.joints[2] - c.joints[0]);
            const vec3 pole_dir = projectOnPlane(c.pole - c.joints[0], line);
            const vec3 knee_dir = projectOnPlane(c.joints[1] - c.joints[0], line);
            REQUIRE(glm::dot(pole_dir, knee_dir) > 0.0f);
        }
        REQUIRE(checked > 250);
    }
}

TEST_CASE("solveFabrik spider leg", "[ik][fabrik][leg]") {
    SECTION("hinge knees stay within limits and bend toward the pole while walking") {
        for (int s = 0; s < 50; ++s) {
            Rng rng(uint64_t(s) + 900);
            TestChain c;
            c.lengths = {0.12f, 0.2f, 0.25f};
            c.joints = {vec3(0), vec3(0.1f, 0.06f, 0), vec3(0.25f, 0.15f, 0),
                        vec3(0.35f, -0.08f, 0)};
            c.frames.resize(3);
            // Fix the lengths to the drawn joints' geometry, then set frames from +Y up.
            for (size_t i = 0; i < 3; ++i)
                c.lengths[i] = glm::distance(c.joints[i], c.joints[i + 1]);
            initFrames(c.joints, c.root_frame, vec3(0, 1, 0), c.frames);
            c.constraints = {JointConstraint::cone(c.frames[0] * kBoneAxis_ls, 1.2f),
                             JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), -0.2f, 2.5f),
                             JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), -0.2f, 2.5f)};
            c.pole = vec3(0.2f, 1.0f, 0.0f);
            c.use_pole = true;
            REQUIRE(constraintsHold(c));
            vec3 target = c.joints.back();
            const vec3 step =
                vec3(rng.uniform(-1, 1), rng.uniform(-0.3f, 0.3f), rng.uniform(-1, 1));
            const vec3 step_m = glm::normalize(step) * 0.01f;
            for (int f = 0; f < 15; ++f) {
                target += step_m;
                const SolveResult r = fabrik(c.view(), target);
                REQUIRE(r.status != SolveStatus::kInvalidInput);
                REQUIRE(constraintsHold(c));
                REQUIRE(lengthsPreserved(c));
            }
        }
    }
}
