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

TEST_CASE("solveTwoBone turns each frame by the shortest arc, for thousands of warm solves",
          "[ik][two_bone]") {
    // The frames are the state of a warm-started solve: each bone's frame turns by the
    // shortest arc from its old +Y to its new direction (bone 1 after being carried by bone
    // 0's arc), so twist is kept; the frames must stay unit (their norms are not re-measured
    // from the products) however long the walk.
    const auto arc = [](const vec3& a, const vec3& b) {
        const vec3 c = glm::cross(a, b);
        return glm::normalize(quat(1.0f + glm::dot(a, b), c.x, c.y, c.z));
    };
    const auto same = [](const quat& p, const quat& q) {
        return std::min(glm::length(glm::vec4(p.x - q.x, p.y - q.y, p.z - q.z, p.w - q.w)),
                        glm::length(glm::vec4(p.x + q.x, p.y + q.y, p.z + q.z, p.w + q.w)));
    };
    for (int s = 0; s < 20; ++s) {
        Rng rng(uint64_t(s) * 7919u + 3);
        TestChain c = randomChain(rng, 2, Limits::kFreeWithFrames);
        c.pole = c.joints[0] + rng.unitVector() * 2.0f;
        c.use_pole = s % 2 == 0;  // else the warm knee is the bend hint
        vec3 target = reachableTarget(rng, c);
        for (int k = 0; k < 3000; ++k) {
            const vec3 next = target + rng.unitVector() * 0.005f;
            const float d = glm::distance(next, c.joints[0]);
            if (d < 0.95f * (c.lengths[0] + c.lengths[1]) &&
                d > 1.05f * std::abs(c.lengths[0] - c.lengths[1]) + 1e-3f)
                target = next;
            const std::vector<quat> before = c.frames;
            const SolveResult r = solveTwoBone(c.view(), target);
            REQUIRE(r.status == SolveStatus::kReached);
            const vec3 y0 = glm::normalize(c.joints[1] - c.joints[0]);
            const vec3 y1 = glm::normalize(c.joints[2] - c.joints[1]);
            for (const quat& f : c.frames) REQUIRE(std::abs(glm::length(f) - 1.0f) < 1e-5f);
            REQUIRE(glm::distance(c.frames[0] * vec3(0, 1, 0), y0) < 1e-4f);
            REQUIRE(glm::distance(c.frames[1] * vec3(0, 1, 0), y1) < 1e-4f);
            const quat a = arc(before[0] * vec3(0, 1, 0), y0);
            REQUIRE(same(c.frames[0], a * before[0]) < 1e-4f);
            const quat carried = a * before[1];
            REQUIRE(same(c.frames[1], arc(carried * vec3(0, 1, 0), y1) * carried) < 1e-4f);
        }
    }
}
