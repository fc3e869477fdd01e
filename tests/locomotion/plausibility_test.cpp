// The plausibility measures (locomotion/src/plausibility.h): each one fails on a pose built
// to break it and reads 0 where it should; and the crowd's metrics built from them.

#include "plausibility.h"

#include "frame.h"

#include <tbb/global_control.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "shipped.h"
#include "tarsus/core/rng.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/world/analytic_ground.h"
#include "test_creatures.h"

using namespace tarsus;
using namespace tarsus::loco;
using namespace tarsus::loco::plaus;

namespace {

constexpr float kDt = 1.0f / 60.0f;
constexpr float kDeg = kPi / 180.0f;

vec3 randomUnit(Rng& rng) {
    for (;;) {
        const vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        if (glm::length(v) > 0.1f && glm::length(v) <= 1.0f) return glm::normalize(v);
    }
}

quat randomRotation(Rng& rng) { return glm::angleAxis(rng.uniform(0.0f, kPi), randomUnit(rng)); }

// A rotation taking +Y to `dir` with twist `twist_rad` about the bone (swing after twist).
quat boneRotation(const vec3& dir, float twist_rad) {
    return rotationBetween(vec3(0, 1, 0), dir) * glm::angleAxis(twist_rad, vec3(0, 1, 0));
}

ik::JointConstraint randomConstraint(Rng& rng, int kind) {
    const vec3 axis = randomUnit(rng);
    const vec3 ref =
        glm::normalize(projectOnPlane(randomUnit(rng), axis) + anyPerpendicular(axis) * 1e-3f);
    switch (kind % 3) {
        case 0: {
            const float lo = rng.uniform(-2.5f, 0.0f), hi = rng.uniform(0.0f, 2.5f);
            return ik::JointConstraint::hinge(axis, ref, lo, hi);
        }
        case 1:
            return ik::JointConstraint::cone(axis, rng.uniform(0.1f, 1.5f))
                .withTwist(rng.uniform(-1.5f, 0.0f), rng.uniform(0.0f, 1.5f));
        default:
            return ik::JointConstraint::ellipticalCone(axis, ref, rng.uniform(0.1f, 1.5f),
                                                       rng.uniform(0.1f, 1.5f))
                .withTwist(rng.uniform(-1.5f, 0.0f), rng.uniform(0.0f, 1.5f));
    }
}

// A three-bone leg straight along +x from the origin, frames built by ik.
struct Leg {
    std::vector<vec3> joints;
    std::vector<quat> frames;
    std::vector<ik::JointConstraint> constraints;
};

Leg straightLeg() {
    Leg l;
    l.joints = {vec3(0), vec3(0.1f, 0, 0), vec3(0.2f, 0, 0), vec3(0.3f, 0, 0)};
    l.frames.resize(3);
    ik::initFrames(l.joints, quat(1, 0, 0, 0), vec3(0, 1, 0), l.frames);
    // Bone 0 in the root frame (identity): +x is its rest direction. Bones 1 and 2 continue
    // their parent (+Y in parent space); their hinge axis, the frames' local z, is world -z.
    l.constraints = {ik::JointConstraint::cone(vec3(1, 0, 0), 30 * kDeg),
                     ik::JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), -1.0f, 1.0f),
                     ik::JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), -1.0f, 1.0f)};
    return l;
}

std::vector<LimitCheck> exactChecks(std::span<const ik::JointConstraint> constraints) {
    std::vector<LimitCheck> out;
    for (const ik::JointConstraint& c : constraints) out.push_back(makeLimitCheck(c, 0.0f));
    return out;
}

std::vector<JointExcess> excess(const Leg& l) {
    std::vector<JointExcess> out(l.frames.size());
    legJointExcess(l.joints, l.frames, quat(1, 0, 0, 0), exactChecks(l.constraints), out);
    return out;
}

// Rotates the joints after `joint` about `pivot` (the leg's pose, and its frames, as a
// solve that left the limits would).
void rotateFrom(Leg& l, size_t joint, const quat& r) {
    const vec3 pivot = l.joints[joint];
    for (size_t k = joint + 1; k < l.joints.size(); ++k)
        l.joints[k] = pivot + r * (l.joints[k] - pivot);
    for (size_t k = joint; k < l.frames.size(); ++k) l.frames[k] = glm::normalize(r * l.frames[k]);
}

world::AnalyticGround& plane() {
    static world::AnalyticGround g = world::AnalyticGround::plane();
    return g;
}

SpawnDesc at(const vec3& p, float heading = 0.0f) { return SpawnDesc{p, heading, vec3(0, 1, 0)}; }

}  // namespace

TEST_CASE("jointExcess", "[locomotion][plausibility][limits]") {
    SECTION("is the angle to the nearest allowed direction and twist, by brute force") {
        Rng rng(11);
        for (int n = 0; n < 600; ++n) {
            const ik::JointConstraint c = randomConstraint(rng, n);
            const quat q = randomRotation(rng);
            const vec3 dir = q * vec3(0, 1, 0);
            const JointExcess e = jointExcess(c, q);
            INFO("kind " << n % 3 << ", excess " << e.swing_rad << " / " << e.twist_rad);
            REQUIRE(e.swing_rad >= 0.0f);
            REQUIRE(e.twist_rad >= 0.0f);
            float swing = 0.0f;
            if (c.type == ik::ConstraintType::kHinge) {
                // The allowed arc, sampled.
                const vec3 b = glm::cross(c.axis_ps, c.ref_ps);
                swing = 1e9f;
                for (int i = 0; i <= 2000; ++i) {
                    const float a = glm::mix(c.min_rad, c.max_rad, float(i) / 2000.0f);
                    swing = std::min(swing,
                                     angleBetween(dir, c.ref_ps * std::cos(a) + b * std::sin(a)));
                }
            } else if (c.type == ik::ConstraintType::kCone) {
                swing = std::max(0.0f, angleBetween(dir, c.axis_ps) - c.half_angle_rad);
            } else {
                // The elliptical boundary is ik's: agree with satisfies on the direction.
                ik::JointConstraint d = c;
                d.twist_min_rad = -kPi;
                d.twist_max_rad = kPi;
                if (e.swing_rad > 2e-3f) CHECK_FALSE(ik::satisfies(d, q, e.swing_rad - 1e-3f));
                CHECK(ik::satisfies(d, q, e.swing_rad + 1e-3f));
                swing = e.swing_rad;
            }
            CHECK(e.swing_rad == Approx(swing).margin(3e-3));
            if (c.type != ik::ConstraintType::kHinge) {
                // The twist range, sampled around the circle.
                const float s = q.w < 0.0f ? -1.0f : 1.0f;
                const float t = 2.0f * std::atan2(s * q.y, s * q.w);
                float twist = 1e9f;
                for (int i = 0; i <= 2000; ++i) {
                    const float a = glm::mix(c.twist_min_rad, c.twist_max_rad, float(i) / 2000.0f);
                    twist = std::min(twist, std::abs(wrapAngle(t - a)));
                }
                CHECK(e.twist_rad == Approx(twist).margin(3e-3));
            }
        }
    }
    SECTION("reads how far a bone is turned out of a cone, a hinge or a twist range") {
        Rng rng(12);
        for (int n = 0; n < 200; ++n) {
            const float beyond = rng.uniform(0.5f, 60.0f) * kDeg;
            const float half = rng.uniform(5.0f, 80.0f) * kDeg;
            const vec3 out = glm::normalize(
                vec3(std::cos(rng.uniform(0, kTwoPi)), 0.0f, std::sin(rng.uniform(0, kTwoPi))));
            const ik::JointConstraint cone = ik::JointConstraint::cone(vec3(0, 1, 0), half);
            const vec3 dir =
                glm::angleAxis(half + beyond, glm::normalize(glm::cross(vec3(0, 1, 0), out))) *
                vec3(0, 1, 0);
            CHECK(jointExcess(cone, boneRotation(dir, 0.0f)).swing_rad ==
                  Approx(beyond).margin(1e-3));
            const float hi = rng.uniform(0.0f, 1.5f);
            const ik::JointConstraint hinge =
                ik::JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), -hi, hi);
            const quat turned = glm::angleAxis(hi + beyond, vec3(0, 0, 1));
            CHECK(jointExcess(hinge, turned).swing_rad == Approx(beyond).margin(1e-3));
            const ik::JointConstraint twist =
                ik::JointConstraint::cone(vec3(0, 1, 0), kPi).withTwist(-0.5f, 0.5f);
            const quat twisted = boneRotation(vec3(0, 1, 0), 0.5f + std::min(beyond, 2.0f));
            CHECK(jointExcess(twist, twisted).twist_rad ==
                  Approx(std::min(beyond, 2.0f)).margin(1e-3));
            CHECK(jointExcess(twist, twisted).swing_rad == 0.0f);
        }
    }
    SECTION("reads 0 inside the limits") {
        Rng rng(13);
        for (int n = 0; n < 500; ++n) {
            const ik::JointConstraint c = randomConstraint(rng, n);
            // The constraint's own projection of a random direction is inside.
            const vec3 d = ik::constrainDirection(c, randomUnit(rng), c.ref_ps);
            const float t = c.type == ik::ConstraintType::kHinge
                                ? 0.0f
                                : 0.5f * (c.twist_min_rad + c.twist_max_rad);
            quat q = boneRotation(d, t);
            if (c.type == ik::ConstraintType::kHinge)
                q = glm::angleAxis(signedAngle(c.ref_ps, d, c.axis_ps), c.axis_ps) *
                    rotationBetween(vec3(0, 1, 0), c.ref_ps);
            const JointExcess e = jointExcess(c, q);
            CHECK(e.swing_rad < 2e-3f);
            CHECK(e.twist_rad < 2e-3f);
        }
    }
}

TEST_CASE("makeLimitCheck", "[locomotion][plausibility][limits]") {
    SECTION("the quick test passes only bones within about its tolerance; others get the excess") {
        Rng rng(14);
        const float tol = 0.1f * kDeg;
        int passed = 0, measured = 0;
        for (int n = 0; n < 3000; ++n) {
            const ik::JointConstraint c = randomConstraint(rng, n);
            // Near the limits half the time: a projected direction, nudged.
            quat q = randomRotation(rng);
            if (n % 2) {
                const vec3 d = ik::constrainDirection(c, q * vec3(0, 1, 0), c.ref_ps);
                q = boneRotation(glm::normalize(d + randomUnit(rng) * rng.uniform(0.0f, 0.004f)),
                                 rng.uniform(c.twist_min_rad, c.twist_max_rad));
            }
            // One bone along the root's +Y, its frame the rotation itself.
            const std::vector<vec3> joints = {vec3(0), q * vec3(0, 1, 0)};
            const std::vector<quat> frames = {q};
            const std::vector<LimitCheck> checks = {makeLimitCheck(c, tol)};
            JointExcess e;
            legJointExcess(joints, frames, quat(1, 0, 0, 0), checks, std::span<JointExcess>(&e, 1));
            const JointExcess exact = jointExcess(c, q);
            // Each part: passed (0, and within about the tolerance) or measured exactly.
            if (e.swing_rad == 0.0f) {
                CHECK(exact.swing_rad <= 1.5f * tol + 1e-4f);
                ++passed;
            } else {
                CHECK(e.swing_rad == Approx(exact.swing_rad).margin(1e-4));
                ++measured;
            }
            if (e.twist_rad == 0.0f)
                CHECK(exact.twist_rad <= tol + 1e-4f);
            else
                CHECK(e.twist_rad == Approx(exact.twist_rad).margin(1e-4));
        }
        CHECK(passed > 300);
        CHECK(measured > 300);
    }
}

TEST_CASE("legJointExcess", "[locomotion][plausibility][limits]") {
    SECTION("a leg in its limits reads 0") {
        Leg l = straightLeg();
        rotateFrom(l, 1, glm::angleAxis(0.5f, vec3(0, 0, 1)));  // knee within its hinge
        for (const JointExcess& e : excess(l)) {
            CHECK(e.swing_rad < 1e-3f);
            CHECK(e.twist_rad < 1e-3f);
        }
    }
    SECTION("a first segment rotated outside its cone reads the excess on that joint") {
        Rng rng(21);
        for (int n = 0; n < 50; ++n) {
            Leg l = straightLeg();
            const float beyond = rng.uniform(2.0f, 100.0f) * kDeg;
            // About an axis perpendicular to the rest direction (+x): the whole leg swings.
            const float a = rng.uniform(0, kTwoPi);
            rotateFrom(l, 0, glm::angleAxis(30 * kDeg + beyond, vec3(0, std::cos(a), std::sin(a))));
            const std::vector<JointExcess> e = excess(l);
            CHECK(e[0].swing_rad == Approx(beyond).margin(2e-3));
            CHECK(e[1].swing_rad < 1e-3f);
            CHECK(e[2].swing_rad < 1e-3f);
        }
    }
    SECTION("a knee bent past its hinge range, or out of the hinge's plane") {
        Leg l = straightLeg();
        rotateFrom(l, 1, glm::angleAxis(1.0f + 0.4f, vec3(0, 0, 1)));
        CHECK(excess(l)[1].swing_rad == Approx(0.4f).margin(2e-3));
        Leg m = straightLeg();
        rotateFrom(m, 2, glm::angleAxis(0.3f, vec3(0, 1, 0)));  // sideways, out of plane
        CHECK(excess(m)[2].swing_rad == Approx(0.3f).margin(2e-3));
        CHECK(excess(m)[1].swing_rad < 1e-3f);
    }
    SECTION(
        "random legs, many seeds: each part reads 0 within the tolerance, else the exact "
        "excess of the bone's local rotation as drawn") {
        // The reference, straightforwardly: every bone's frame turned onto its joints when it
        // lags them, its local rotation in its parent's frame, jointExcess of that.
        const float tol = 0.1f * kDeg;
        int passed = 0, measured = 0;
        for (uint64_t seed = 1; seed <= 300; ++seed) {
            Rng rng(seed);
            const size_t nb = 1 + rng.below(6);
            std::vector<vec3> joints = {vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0)};
            std::vector<quat> frames;
            std::vector<ik::JointConstraint> constraints;
            std::vector<LimitCheck> checks;
            const quat root = randomRotation(rng);
            quat parent = root;
            for (size_t k = 0; k < nb; ++k) {
                const ik::JointConstraint c = randomConstraint(rng, int(rng.below(3)));
                // Near the limits half the time: a projected direction, nudged, in the parent.
                quat local = randomRotation(rng);
                if (rng.below(2)) {
                    const vec3 d = ik::constrainDirection(c, local * vec3(0, 1, 0), c.ref_ps);
                    local = boneRotation(
                        glm::normalize(d + randomUnit(rng) * rng.uniform(0.0f, 0.004f)),
                        rng.uniform(c.twist_min_rad, c.twist_max_rad));
                }
                const quat frame = glm::normalize(parent * local);
                frames.push_back(frame);
                joints.push_back(joints.back() + frame * vec3(0, rng.uniform(0.05f, 0.3f), 0));
                constraints.push_back(c);
                checks.push_back(makeLimitCheck(c, tol));
                parent = frame;
            }
            // Some joints moved after the frames (a ground push): the frames lag them.
            if (rng.below(3) == 0) joints[1 + rng.below(uint32_t(nb))] += randomUnit(rng) * 0.02f;
            std::vector<JointExcess> got(nb);
            legJointExcess(joints, frames, root, checks, got);
            parent = root;
            for (size_t k = 0; k < nb; ++k) {
                quat frame = frames[k];
                const vec3 y_old = frame * vec3(0, 1, 0);
                const vec3 y_new = safeNormalize(joints[k + 1] - joints[k], y_old);
                if (glm::dot(y_old, y_new) < 1.0f - 1e-7f)
                    frame = glm::normalize(rotationBetween(y_old, y_new) * frame);
                const JointExcess exact =
                    jointExcess(constraints[k], glm::conjugate(parent) * frame);
                INFO("seed " << seed << ", bone " << k);
                if (got[k].swing_rad == 0.0f) {
                    CHECK(exact.swing_rad <= 1.5f * tol + 1e-4f);
                    ++passed;
                } else {
                    CHECK(got[k].swing_rad == Approx(exact.swing_rad).margin(1e-5));
                    ++measured;
                }
                if (got[k].twist_rad == 0.0f)
                    CHECK(exact.twist_rad <= tol + 1e-4f);
                else
                    CHECK(got[k].twist_rad == Approx(exact.twist_rad).margin(1e-5));
                parent = frame;
            }
        }
        CHECK(passed > 100);
        CHECK(measured > 100);
    }
    SECTION("the direction comes from the joints when the frames lag them") {
        Leg l = straightLeg();
        // Joints moved (a ground push) without their frames: the cone is left by 20 degrees.
        const quat r = glm::angleAxis(50 * kDeg, vec3(0, 1, 0));
        for (size_t k = 1; k < l.joints.size(); ++k) l.joints[k] = r * l.joints[k];
        CHECK(excess(l)[0].swing_rad == Approx(20 * kDeg).margin(2e-3));
    }
}

TEST_CASE("legLegContacts", "[locomotion][plausibility][legs]") {
    // Two two-bone legs from hips 0.1 m apart along z, reaching out along +x.
    const std::vector<LegSpan> legs = {{0, 0, 2}, {3, 2, 2}};
    const std::vector<float> radii(4, 0.01f);
    auto pose = [](float z2, float cross) {
        return std::vector<vec3>{vec3(0, 0, 0),  vec3(0.1f, 0, 0),  vec3(0.2f, 0, 0),
                                 vec3(0, 0, z2), vec3(0.1f, 0, z2), vec3(0.2f, 0, z2 - cross)};
    };
    const std::vector<vec3> rest = pose(0.1f, 0.0f);
    std::vector<BonePair> pairs(bonePairs(rest, legs, radii, {}));
    REQUIRE(pairs.size() == 4);
    bonePairs(rest, legs, radii, pairs);
    SECTION("legs apart do not touch") {
        const LegContacts c = legLegContacts(rest, legs, radii, pairs);
        CHECK(c.pairs == 0);
        CHECK(c.depth_max_m == 0.0f);
    }
    SECTION("a shin crossing the other leg touches, as deep as it crosses") {
        Rng rng(31);
        for (int n = 0; n < 50; ++n) {
            const float cross = rng.uniform(0.1f, 0.2f);  // the foot passes the other leg
            const std::vector<vec3> p = pose(0.1f, cross);
            const LegContacts c = legLegContacts(p, legs, radii, pairs);
            CHECK(c.pairs >= 1);
            CHECK(c.depth_max_m == Approx(0.02f).margin(1e-4));  // axes cross: full depth
        }
    }
    SECTION("legs that overlap at rest count only what they go deeper") {
        const std::vector<vec3> close = pose(0.015f, 0.0f);  // 5 mm overlap at rest
        std::vector<BonePair> p2(bonePairs(close, legs, radii, {}));
        bonePairs(close, legs, radii, p2);
        CHECK(legLegContacts(close, legs, radii, p2).pairs == 0);
        CHECK(legLegContacts(pose(0.005f, 0.0f), legs, radii, p2).depth_max_m ==
              Approx(0.01f).margin(1e-4));
    }
    SECTION("segmentDistance matches sampling of both segments") {
        Rng rng(32);
        for (int n = 0; n < 300; ++n) {
            const vec3 a0 = randomUnit(rng), a1 = randomUnit(rng) * rng.uniform(0, 1);
            const vec3 b0 = randomUnit(rng), b1 = n % 7 == 0 ? b0 : randomUnit(rng);
            float best = 1e9f;
            for (int i = 0; i <= 100; ++i)
                for (int j = 0; j <= 100; ++j)
                    best = std::min(best, glm::length(glm::mix(a0, a1, i / 100.0f) -
                                                      glm::mix(b0, b1, j / 100.0f)));
            const float d = segmentDistance(a0, a1, b0, b1);
            CHECK(d <= best + 1e-5f);
            CHECK(d >= best - 0.03f);
        }
    }
}

TEST_CASE("footOrder", "[locomotion][plausibility][legs]") {
    const std::vector<FootPair> pairs = {{0, 1, 0.01f}, {1, 2, 0.01f}};
    const std::vector<vec3> forward(3, vec3(0, 0, 1));
    SECTION("feet in their rest order, or side by side, are not swapped") {
        CHECK(footOrder(std::vector<vec3>{{0.2f, 0, 0.2f}, {0.2f, 0, 0}, {0.2f, 0, -0.2f}}, forward,
                        pairs)
                  .swaps == 0);
        CHECK(footOrder(std::vector<vec3>{{0.2f, 0, 0}, {0.3f, 0, 0.005f}, {0.2f, 0, -0.2f}},
                        forward, pairs)
                  .swaps == 0);
    }
    SECTION("a front foot behind its neighbour is a swap, by how far beyond the tolerance") {
        Rng rng(41);
        for (int n = 0; n < 50; ++n) {
            const float behind = rng.uniform(0.02f, 0.5f);
            const FootOrder o =
                footOrder(std::vector<vec3>{{0.2f, 0, -behind}, {0.2f, 0, 0}, {0.2f, 0, -0.6f}},
                          forward, pairs);
            CHECK(o.swaps == 1);
            CHECK(o.swap_max_m == Approx(behind - 0.01f).margin(1e-5));
        }
    }
    SECTION("the body's own forward axis decides the order") {
        const std::vector<vec3> turned(3, vec3(1, 0, 0));
        CHECK(footOrder(std::vector<vec3>{{0.2f, 0, 0.2f}, {0.4f, 0, 0}, {0.6f, 0, -0.2f}}, turned,
                        pairs)
                  .swaps == 2);
    }
}

TEST_CASE("bodyKinematics", "[locomotion][plausibility][body]") {
    const vec3 up(0, 1, 0);
    SECTION("a body walking up a slope at constant speed has no acceleration nor tilt rate") {
        BodyHistory h;
        for (int f = 0; f < 120; ++f) {
            const float t = float(f) * kDt;
            const BodyKinematics k = bodyKinematics(h, vec3(0.3f * t, 0.1f + 0.05f * t, 0),
                                                    glm::angleAxis(0.2f, vec3(0, 0, 1)), up, kDt);
            CHECK(k.has_rate == (f >= 1));
            CHECK(k.has_accel == (f >= 2));
            CHECK(k.vertical_accel_mps2 < 1e-2f);
            CHECK(k.tilt_rate_radps < 1e-3f);
            CHECK(k.height_jump_m < 0.002f);
        }
    }
    SECTION("a one-frame height jump reads as the jump and its acceleration") {
        Rng rng(51);
        for (int n = 0; n < 30; ++n) {
            BodyHistory h;
            const float jump = rng.uniform(0.005f, 0.1f);
            bodyKinematics(h, vec3(0, 0.1f, 0), quat(1, 0, 0, 0), up, kDt);
            bodyKinematics(h, vec3(0, 0.1f, 0), quat(1, 0, 0, 0), up, kDt);
            const BodyKinematics k =
                bodyKinematics(h, vec3(0, 0.1f + jump, 0), quat(1, 0, 0, 0), up, kDt);
            CHECK(k.height_jump_m == Approx(jump).margin(1e-5));
            CHECK(k.vertical_accel_mps2 == Approx(jump / (kDt * kDt)).epsilon(1e-3));
        }
    }
    SECTION("a body tipping over in one frame reads its tilt rate") {
        BodyHistory h;
        bodyKinematics(h, vec3(0), quat(1, 0, 0, 0), up, kDt);
        const BodyKinematics k =
            bodyKinematics(h, vec3(0), glm::angleAxis(0.5f, vec3(1, 0, 0)), up, kDt);
        CHECK(k.tilt_rate_radps == Approx(0.5f / kDt).epsilon(1e-3));
    }
}

TEST_CASE("ellipsoidContactScale", "[locomotion][plausibility][crowd]") {
    SECTION("spheres: distance over the sum of radii") {
        Rng rng(61);
        for (int n = 0; n < 100; ++n) {
            const float r1 = rng.uniform(0.01f, 1.0f), r2 = rng.uniform(0.01f, 1.0f);
            const float d = rng.uniform(0.01f, 3.0f);
            const Ellipsoid a{vec3(0), quat(1, 0, 0, 0), vec3(r1)};
            const Ellipsoid b{d * randomUnit(rng), randomRotation(rng), vec3(r2)};
            CHECK(ellipsoidContactScale(a, b) == Approx(d / (r1 + r2)).epsilon(2e-3));
        }
    }
    SECTION("ellipsoids overlap exactly when a point of one lies inside the other") {
        // Brute force: the smallest level in `a` of points on `b`'s surface.
        Rng rng(62);
        int overlapping = 0, apart = 0;
        for (int n = 0; n < 150; ++n) {
            const Ellipsoid a{
                vec3(0), randomRotation(rng),
                vec3(rng.uniform(0.05f, 0.3f), rng.uniform(0.05f, 0.3f), rng.uniform(0.05f, 0.3f))};
            const Ellipsoid b{
                randomUnit(rng) * rng.uniform(0.1f, 0.6f), randomRotation(rng),
                vec3(rng.uniform(0.05f, 0.3f), rng.uniform(0.05f, 0.3f), rng.uniform(0.05f, 0.3f))};
            float level = 1e9f;
            for (int i = 0; i <= 60; ++i)
                for (int j = 0; j < 120; ++j) {
                    const float th = kPi * float(i) / 60.0f, ph = kTwoPi * float(j) / 120.0f;
                    const vec3 s(std::sin(th) * std::cos(ph), std::cos(th),
                                 std::sin(th) * std::sin(ph));
                    level = std::min(
                        level, ellipsoidLevel(a, b.center_ws + b.orientation_ws * (s * b.radii_m)));
                }
            const float s = ellipsoidContactScale(a, b);
            if (level < 0.97f) {
                CHECK(s < 1.0f);
                ++overlapping;
            } else if (level > 1.03f && ellipsoidLevel(a, b.center_ws) > 1.0f &&
                       ellipsoidLevel(b, a.center_ws) > 1.0f) {
                CHECK(s > 1.0f);
                ++apart;
            }
        }
        CHECK(overlapping > 20);
        CHECK(apart > 20);
    }
}

TEST_CASE("creatureContacts", "[locomotion][plausibility][crowd]") {
    const std::vector<Ellipsoid> body_a = {{vec3(0), quat(1, 0, 0, 0), vec3(0.1f, 0.05f, 0.2f)}};
    const std::vector<float> radii = {0.005f, 0.005f};
    auto bodyAt = [](const vec3& p) {
        return std::vector<Ellipsoid>{
            {p, glm::angleAxis(0.3f, vec3(0, 1, 0)), vec3(0.1f, 0.05f, 0.2f)}};
    };
    SECTION("two creatures side by side, legs apart: no contact") {
        const std::vector<Ellipsoid> body_b = bodyAt(vec3(0.5f, 0, 0));
        const std::vector<vec3> ja = {vec3(0.1f, 0, 0), vec3(0.2f, 0, 0)};
        const std::vector<vec3> jb = {vec3(0.4f, 0, 0), vec3(0.3f, 0, 0)};
        const CreatureContacts c = creatureContacts(
            {body_a, ja, std::span<const vec3>(ja).last(1), std::span<const float>(radii).first(1)},
            {body_b, jb, std::span<const vec3>(jb).last(1),
             std::span<const float>(radii).first(1)});
        CHECK_FALSE(c.body_overlap);
        CHECK(c.joints_inside == 0);
        CHECK_FALSE(c.feet_touch);
    }
    SECTION("two bodies overlapping") {
        Rng rng(71);
        for (int n = 0; n < 30; ++n) {
            const float x = rng.uniform(0.02f, 0.15f);
            const CreatureContacts c =
                creatureContacts({body_a, {}, {}, {}}, {bodyAt(vec3(x, 0, 0)), {}, {}, {}});
            CHECK(c.body_overlap);
            CHECK(c.body_depth_m > 0.0f);
        }
    }
    SECTION("a joint inside another creature's body, and its depth") {
        const std::vector<vec3> jb = {vec3(0.5f, 0, 0), vec3(0.05f, 0, 0), vec3(0.5f, 0, 0.5f)};
        const CreatureContacts c =
            creatureContacts({body_a, {}, {}, {}}, {bodyAt(vec3(2, 0, 0)), jb, {}, {}});
        CHECK_FALSE(c.body_overlap);
        CHECK(c.joints_inside == 1);
        CHECK(c.joint_depth_m == Approx(0.05f).margin(1e-4));
    }
    SECTION("feet of two creatures together") {
        const std::vector<vec3> fa = {vec3(0.3f, 0, 0)}, fb = {vec3(0.308f, 0, 0)};
        const CreatureContacts c = creatureContacts(
            {body_a, {}, fa, std::span<const float>(radii).first(1)},
            {bodyAt(vec3(0.6f, 0, 0)), {}, fb, std::span<const float>(radii).first(1)});
        CHECK(c.feet_touch);
    }
}

TEST_CASE("SphereGrid", "[locomotion][plausibility][crowd]") {
    // The reference: every pair of finite spheres closer than the sum of their radii.
    auto bruteForce = [](const std::vector<vec4>& s) {
        std::vector<std::pair<uint32_t, uint32_t>> out;
        auto finite = [](const vec4& v) { return isFinite(vec3(v)) && std::isfinite(v.w); };
        for (uint32_t i = 0; i < s.size(); ++i)
            for (uint32_t j = i + 1; j < s.size(); ++j)
                if (finite(s[i]) && finite(s[j]) &&
                    glm::length(vec3(s[i]) - vec3(s[j])) < s[i].w + s[j].w)
                    out.push_back({i, j});
        return out;
    };
    SECTION("random crowds, sparse to dense, in any split of the cells: every pair once") {
        SphereGrid grid;
        for (uint64_t seed = 1; seed <= 200; ++seed) {
            Rng rng(seed);
            const int n = 2 + int(rng.below(300));
            const float extent = rng.uniform(0.2f, 30.0f);
            const float rmax = rng.uniform(0.05f, 1.5f);
            const bool flat = seed % 3 == 0;  // a crowd on the ground: one height
            std::vector<vec4> spheres;
            for (int i = 0; i < n; ++i) {
                vec3 c(rng.uniform(-extent, extent), flat ? 0.0f : rng.uniform(-extent, extent),
                       rng.uniform(-extent, extent));
                if (i > 0 && rng.below(10) == 0) c = vec3(spheres[rng.below(uint32_t(i))]);
                spheres.push_back(vec4(c, rng.uniform(0.0f, rmax)));
            }
            if (seed % 7 == 0) spheres[rng.below(uint32_t(n))].x = std::nanf("");
            if (seed % 11 == 0) spheres[rng.below(uint32_t(n))].w = INFINITY;
            if (seed % 13 == 0) spheres[rng.below(uint32_t(n))] += vec4(1e9f, -1e9f, 0, 0);
            grid.build(spheres);
            const auto want = bruteForce(spheres);
            for (int split = 0; split < 3; ++split) {
                std::vector<std::pair<uint32_t, uint32_t>> got;
                size_t begin = 0;
                while (begin < grid.cellCount()) {
                    const size_t end = split == 0 ? grid.cellCount() : begin + 1 + rng.below(40);
                    grid.pairs(begin, end, [&](uint32_t i, uint32_t j) { got.push_back({i, j}); });
                    begin = end;
                }
                std::sort(got.begin(), got.end());
                INFO("seed " << seed << ", " << n << " spheres, split " << split);
                REQUIRE(got == want);
            }
        }
    }
}

TEST_CASE("Crowd plausibility metrics", "[locomotion][plausibility][crowd]") {
    const GaitDesc tripod = test::gait(GaitPattern::kTripod);
    SECTION("a plain walk on flat ground: no violations, bumps, overlaps; the goal reached") {
        for (uint64_t seed = 1; seed <= 3; ++seed) {
            CrowdSettings s;
            s.seed = seed;
            Crowd crowd(plane(), s);
            Rng rng(seed);
            for (int k = 0; k < 3; ++k) {
                const vec3 p(float(k) * 1.5f, 0, rng.uniform(-0.2f, 0.2f));
                auto id = crowd.spawn(test::insect(), tripod, at(p));
                REQUIRE(id.ok());
                crowd.setGoal(*id, p + vec3(0, 0, 1.0f));
            }
            for (int f = 0; f < 600; ++f) crowd.step(kDt);
            const Metrics m = crowd.metrics();
            INFO("seed " << seed << ": limits " << m.joint_limit_violation_share << " (max "
                         << m.joint_limit_deg_max << " deg), contacts " << m.leg_contact_share
                         << ", swaps " << m.foot_order_swap_share << ", accel max "
                         << m.vertical_accel_g_max << " g, progress " << m.progress_share
                         << "; cone " << m.joint_limit_cone_violations << " / "
                         << m.joint_limit_cone_deg_max << ", twist "
                         << m.joint_limit_twist_violations << " / " << m.joint_limit_twist_deg_max
                         << ", hinge " << m.joint_limit_hinge_violations << " / "
                         << m.joint_limit_hinge_deg_max);
            // Joint limits: the leg solver keeps them in its bend plane; the recovery
            // ladder's unconstrained rung still leaves them in about 1 % of leg-frames (99 %
            // with the general constrained FABRIK and its fallback). Leg contacts: 2 to 6 %
            // of creature-frames (the bend planes through each leg's fixed bend hint); the
            // 1 % bar is the planner's to meet.
            CHECK(m.joint_limit_leg_frames == 3u * 6u * 600u / kLimitStride);
            CHECK(m.joint_limit_violation_share < 0.05);
            CHECK(m.leg_contact_creature_frames == 3u * 600u / kContactStride);
            CHECK(m.leg_contact_share < 0.1);
            CHECK(m.foot_order_swap_share < 0.01);
            CHECK(m.vertical_accel_g_max < 1.0);
            CHECK(m.few_planted_share < 0.01);
            CHECK(m.body_overlap_pair_frames == 0);
            CHECK(m.joints_inside == 0);
            CHECK(m.feet_contact_pair_frames == 0);
            CHECK(m.goal_tasks == 3);
            CHECK(m.goals_reached == 3);
            CHECK(m.progress_share > 0.4);
            CHECK(m.stuck_share < 0.2);
        }
    }
    SECTION("every test creature, and shipped ones, standing at rest keeps its joint limits") {
        std::vector<std::pair<CreatureDesc, GaitDesc>> all;
        for (const CreatureDesc& d : test::allCreatures())
            all.push_back({d, d.legs.size() > 8 ? test::gait(GaitPattern::kMetachronal) : tripod});
        // (The shipped harvestman is left to the known issue below: its five-segment legs
        // touch each other in the leg solver's pose for its rest stance.)
        for (const char* name : {"spider", "ant", "mite"}) {
            const test::Shipped sh = test::loadShipped(name);
            all.push_back({sh.creature, sh.gait});
        }
        for (const auto& [d, g] : all) {
            Crowd crowd(plane(), CrowdSettings{});
            REQUIRE(crowd.spawn(d, g, at(vec3(0))).ok());
            for (int f = 0; f < 60; ++f) crowd.step(kDt);
            const Metrics m = crowd.metrics();
            INFO(d.name << ": " << m.joint_limit_violations << " violations, max "
                        << m.joint_limit_deg_max << " deg");
            CHECK(m.joint_limit_leg_frames == (60u / kLimitStride) * d.legs.size());
            CHECK(m.joint_limit_violations == 0);
            CHECK(m.joint_limit_deg_max < kLimitToleranceDeg);
            CHECK(m.leg_contact_share == 0.0);
            CHECK(m.foot_order_swap_share == 0.0);
            CHECK(m.few_planted_share == 0.0);
            CHECK(m.goal_tasks == 0);
        }
    }
    SECTION("two creatures spawned into each other overlap, joints inside bodies") {
        CrowdSettings s;
        s.separation_gain = 0.0f;
        Crowd crowd(plane(), s);
        REQUIRE(crowd.spawn(test::spider(), tripod, at(vec3(0, 0, 0))).ok());
        REQUIRE(crowd.spawn(test::spider(), tripod, at(vec3(0.03f, 0, 0.01f), 1.0f)).ok());
        for (int f = 0; f < 10; ++f) crowd.step(kDt);
        const Metrics m = crowd.metrics();
        CHECK(m.body_overlap_pair_frames == 10);
        CHECK(m.body_overlap_depth_mm_max > 10.0);
        CHECK(m.joint_inside_pair_frames > 0);
        CHECK(m.joints_inside > 0);
    }
    SECTION("a creature walled in cannot move: stuck, its goal not reached") {
        world::AnalyticGround g = world::AnalyticGround::plane();
        for (const vec3& c :
             {vec3(0.25f, 0, 0), vec3(-0.25f, 0, 0), vec3(0, 0, 0.25f), vec3(0, 0, -0.25f)}) {
            const vec3 half = std::abs(c.x) > 0 ? vec3(0.05f, 0.5f, 0.3f) : vec3(0.3f, 0.5f, 0.05f);
            g.addBox(c - vec3(half.x, 0, half.z), c + vec3(half.x, 2.0f * half.y, half.z),
                     world::SurfaceTag::kForbidden);
        }
        Crowd crowd(g, CrowdSettings{});
        auto id = crowd.spawn(test::insect(), tripod, at(vec3(0)));
        REQUIRE(id.ok());
        crowd.setGoal(*id, vec3(0, 0, 3.0f));
        for (int f = 0; f < 600; ++f) crowd.step(kDt);
        const Metrics m = crowd.metrics();
        CHECK(m.goal_tasks == 1);
        CHECK(m.goals_reached == 0);
        CHECK(m.progress_share < 0.3);
        CHECK(m.stuck_s > 5.0);
        CHECK(m.stuck_share > 0.5);
    }
    SECTION("the same with 1 or 2 threads, and off when asked") {
        auto run = [&](int threads, bool on) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                      size_t(threads));
            CrowdSettings s;
            s.seed = 7;
            s.block_size = 2;
            s.plausibility_metrics = on;
            Crowd crowd(plane(), s);
            Rng rng(3);
            for (int k = 0; k < 12; ++k) {
                auto id =
                    crowd.spawn(k % 2 ? test::spider() : test::insect(), tripod,
                                at(vec3(rng.uniform(-0.6f, 0.6f), 0, rng.uniform(-0.6f, 0.6f)),
                                   rng.uniform(-3, 3)));
                REQUIRE(id.ok());
                crowd.setGoal(*id, vec3(rng.uniform(-1, 1), 0, rng.uniform(-1, 1)));
            }
            for (int f = 0; f < 120; ++f) {
                crowd.step(kDt);
                if (f == 60) crowd.remove(crowd.ids()[3]);
            }
            return std::pair{crowd.metrics(), crowd.poseHash()};
        };
        const auto [a, hash_a] = run(1, true);
        const auto [b, hash_b] = run(2, true);
        const auto [off, hash_off] = run(2, false);
        // Measuring changes no pose.
        CHECK(hash_a == hash_b);
        CHECK(hash_a == hash_off);
        CHECK(a.joint_limit_leg_frames == b.joint_limit_leg_frames);
        CHECK(a.joint_limit_violations == b.joint_limit_violations);
        CHECK(a.joint_limit_deg_max == b.joint_limit_deg_max);
        CHECK(a.leg_contact_share == b.leg_contact_share);
        CHECK(a.tilt_rate_degps_p99 == b.tilt_rate_degps_p99);
        CHECK(a.vertical_accel_g_max == b.vertical_accel_g_max);
        CHECK(a.body_overlap_pair_frames == b.body_overlap_pair_frames);
        CHECK(a.joints_inside == b.joints_inside);
        CHECK(a.progress_share == b.progress_share);
        CHECK(a.body_frames > 0);
        CHECK(off.joint_limit_leg_frames == 0);
        CHECK(off.body_frames == 0);
        CHECK(off.goal_tasks == 0);
    }
}

namespace {

// The largest joint-limit excess of a creature model's own rest pose. unit: radian
float restExcess(const CreatureDesc& d) {
    auto model = buildCreatureModel(d);
    REQUIRE(model.ok());
    const CreatureModel& m = **model;
    float worst = 0.0f;
    for (const LegModel& l : m.legs) {
        std::vector<JointExcess> e(l.bone_count);
        legJointExcess(
            std::span<const vec3>(m.rest_joints_bs.data() + l.joint_begin, l.bone_count + 1),
            std::span<const quat>(m.rest_frames_bs.data() + l.bone_begin, l.bone_count),
            l.leg_frame_bs,
            exactChecks(std::span<const ik::JointConstraint>(m.constraints.data() + l.bone_begin,
                                                             l.bone_count)),
            e);
        for (const JointExcess& x : e) worst = std::max({worst, x.swing_rad, x.twist_rad});
    }
    return worst;
}

}  // namespace

TEST_CASE("legJointExcess of creature models", "[locomotion][plausibility][limits]") {
    SECTION("the rest pose of every test creature, and of shipped ones, is inside its limits") {
        std::vector<CreatureDesc> all = test::allCreatures();
        for (const char* name :
             {"spider", "ant", "harvestman", "mite", "beetle", "crab", "centipede", "robot5"})
            all.push_back(test::loadShipped(name).creature);
        for (const CreatureDesc& d : all) {
            INFO(d.name);
            CHECK(restExcess(d) < 1e-3f);
        }
    }
}

// The shipped harvestman standing at rest: its legs' segments come no closer to each
// other than in the rest pose. (Once, with the leg solver putting its five-segment legs in
// their bend planes, neighbouring femurs touched in every frame.)
TEST_CASE("Leg contacts of the shipped harvestman at rest", "[locomotion][plausibility]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    Crowd crowd(ground, CrowdSettings{});
    const test::Shipped sh = test::loadShipped("harvestman");
    REQUIRE(crowd.spawn(sh.creature, sh.gait, SpawnDesc{}).ok());
    for (int f = 0; f < 60; ++f) crowd.step(1.0f / 60.0f);
    const Metrics m = crowd.metrics();
    WARN("harvestman at rest: leg contacts in " << m.leg_contact_share * 100.0
                                                << " % of creature-frames, deepest "
                                                << m.leg_contact_depth_mm_max << " mm");
    CHECK(m.leg_contact_share == 0.0);
}
