#include "tarsus/ik/chain.h"

#include "ik_test_util.h"

using namespace tarsus;
using namespace tarsus::ik;
using namespace tarsus::ik::test;

TEST_CASE("initFrames", "[ik][chain]") {
    SECTION("+Y follows each bone and +X is the reference up off the bone") {
        for (int s = 0; s < 300; ++s) {
            Rng rng(uint64_t(s) + 1);
            TestChain c = randomChain(rng, 1 + rng.below(6), Limits::kFreeWithFrames);
            const vec3 up = rng.unitVector();
            initFrames(c.joints, c.root_frame, up, c.frames);
            for (size_t i = 0; i < c.frames.size(); ++i) {
                const vec3 y = glm::normalize(c.joints[i + 1] - c.joints[i]);
                REQUIRE(glm::distance(c.frames[i] * kBoneAxis_ls, y) < 1e-4f);
                const vec3 x_expected = projectOnPlane(up, y);
                if (glm::length(x_expected) > 1e-2f)
                    REQUIRE(glm::distance(c.frames[i] * vec3(1, 0, 0), glm::normalize(x_expected)) <
                            1e-3f);
            }
        }
    }
    SECTION("coincident joints and a bone along up give finite unit frames") {
        std::vector<vec3> joints = {vec3(0), vec3(0), vec3(0, 1, 0)};
        std::vector<quat> frames(2);
        initFrames(joints, quat(1, 0, 0, 0), vec3(0, 1, 0), frames);
        for (const quat& q : frames) {
            REQUIRE(isFinite(q));
            REQUIRE(glm::length(q) == Approx(1.0f).margin(1e-5));
        }
    }
}

TEST_CASE("forwardKinematics and localRotations", "[ik][chain]") {
    SECTION("local rotations of FK frames are the inputs") {
        for (int s = 0; s < 300; ++s) {
            Rng rng(uint64_t(s) + 10);
            TestChain c = randomChain(rng, 1 + rng.below(8), Limits::kFreeWithFrames);
            std::vector<quat> local(c.lengths.size());
            localRotations(c.frames, c.root_frame, local);
            std::vector<vec3> joints(c.joints.size());
            std::vector<quat> frames(c.frames.size());
            joints[0] = c.joints[0];
            forwardKinematics(local, c.lengths, c.root_frame, joints, frames);
            for (size_t i = 0; i < joints.size(); ++i)
                REQUIRE(glm::distance(joints[i], c.joints[i]) < 1e-5f);
        }
    }
}

TEST_CASE("constrainDirection", "[ik][chain][constraints]") {
    SECTION(
        "projected directions are unit and satisfy the constraint; allowed ones are unchanged") {
        for (int s = 0; s < 2000; ++s) {
            Rng rng(uint64_t(s) + 20);
            const JointConstraint c = randomConstraint(rng, Limits::kMixed, 1);
            const vec3 dir = rng.unitVector();
            const vec3 out = constrainDirection(c, dir, vec3(0, 1, 0));
            REQUIRE(glm::length(out) == Approx(1.0f).margin(1e-4));
            const quat local = rotationBetween(kBoneAxis_ls, out);
            JointConstraint no_twist = c;
            no_twist.twist_min_rad = -kPi;
            no_twist.twist_max_rad = kPi;
            REQUIRE(satisfies(no_twist, local, 1e-3f));
            if (satisfies(no_twist, rotationBetween(kBoneAxis_ls, dir), 0.0f) &&
                c.type != ConstraintType::kHinge)
                REQUIRE(glm::distance(out, dir) < 1e-5f);
        }
    }
    SECTION("a direction along the hinge axis falls back to the previous direction") {
        const JointConstraint c = JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), -1.0f, 1.0f);
        const vec3 prev = glm::normalize(vec3(-0.5f, 1.0f, 0.0f));
        REQUIRE(glm::distance(constrainDirection(c, vec3(0, 0, 1), prev), prev) < 1e-5f);
    }
    SECTION("a hinge clamps to the nearer limit") {
        const JointConstraint c = JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), -0.5f, 0.5f);
        // +X is at angle -pi/2 about +Z from +Y: clamps to -0.5.
        const vec3 out = constrainDirection(c, vec3(1, 0, 0), vec3(0, 1, 0));
        REQUIRE(signedAngle(vec3(0, 1, 0), out, vec3(0, 0, 1)) == Approx(-0.5f).margin(1e-5));
    }
}

TEST_CASE("recoverLocalRotation", "[ik][chain][rotation]") {
    SECTION("the new local rotation points along the new direction and keeps twist") {
        for (int s = 0; s < 1000; ++s) {
            Rng rng(uint64_t(s) + 30);
            const quat old_local = randomRotation(rng);
            const vec3 old_dir = old_local * kBoneAxis_ls;
            // A small move keeps the twist about the bone (no flip).
            const vec3 new_dir = glm::normalize(old_dir + rng.unitVector() * 0.2f);
            const quat q = recoverLocalRotation(nullptr, old_local, new_dir);
            REQUIRE(glm::distance(q * kBoneAxis_ls, new_dir) < 1e-4f);
            const vec3 old_x = old_local * vec3(1, 0, 0);
            const vec3 new_x = q * vec3(1, 0, 0);
            REQUIRE(glm::dot(old_x, new_x) > 0.9f);
        }
    }
    SECTION("twist limits are applied") {
        const JointConstraint c = JointConstraint{}.withTwist(-0.2f, 0.2f);
        const quat q = recoverLocalRotation(&c, glm::angleAxis(1.0f, kBoneAxis_ls), kBoneAxis_ls);
        REQUIRE(satisfies(c, q, 1e-4f));
    }
}

TEST_CASE("isValid", "[ik][chain]") {
    SECTION("sizes, lengths and constraint parameters are checked") {
        Rng rng(3);
        TestChain c = randomChain(rng, 3, Limits::kMixed);
        REQUIRE(isValid(c.view()));
        TestChain d = c;
        d.frames.clear();  // constraints need frames
        REQUIRE_FALSE(isValid(d.view()));
        d = c;
        d.constraints[1].axis_ps = vec3(0, 0, 2);
        REQUIRE_FALSE(isValid(d.view()));
        d = c;
        d.constraints[0] = JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), 1.0f, -1.0f);
        REQUIRE_FALSE(isValid(d.view()));
        d = c;
        d.root_frame = quat(0, 0, 0, 0);
        REQUIRE_FALSE(isValid(d.view()));
        d = c;
        d.lengths.clear();
        d.joints.resize(1);
        d.frames.clear();
        d.constraints.clear();
        REQUIRE_FALSE(isValid(d.view()));
    }
}
