#pragma once
// Random chains, reachable targets and the property checks shared by every chain
// solver's tests.

#include <catch2/catch.hpp>

#include <cstring>
#include <functional>
#include <vector>

#include "tarsus/core/rng.h"
#include "tarsus/ik/chain.h"

namespace tarsus::ik::test {

enum class Limits { kFree, kFreeWithFrames, kHinges, kMixed };

struct TestChain {
    std::vector<vec3> joints;
    std::vector<float> lengths;
    std::vector<JointConstraint> constraints;
    std::vector<quat> frames;
    quat root_frame{1, 0, 0, 0};
    vec3 pole{0, 0, 0};
    bool use_pole = false;

    ChainView view() {
        ChainView v;
        v.joints_ws = joints;
        v.lengths_m = lengths;
        v.constraints = constraints;
        v.frames_ws = frames;
        v.root_frame_ws = root_frame;
        v.pole_ws = pole;
        v.use_pole = use_pole;
        return v;
    }
    float total() const { return chainLength(lengths); }
};

using ChainSolver = std::function<SolveResult(const ChainView&, const vec3&)>;

inline quat randomRotation(Rng& rng) {
    return glm::angleAxis(rng.uniform(0.0f, kPi), rng.unitVector());
}

/// A local rotation inside the limits of `c` (strictly inside, by 5 %).
inline quat randomLocal(Rng& rng, const JointConstraint* c) {
    if (!c) return randomRotation(rng);
    const float tw = rng.uniform(c->twist_min_rad, c->twist_max_rad) * 0.95f;
    const quat twist = glm::angleAxis(tw, kBoneAxis_ls);
    switch (c->type) {
        case ConstraintType::kNone: return rotationBetween(kBoneAxis_ls, rng.unitVector()) * twist;
        case ConstraintType::kHinge: {
            // Test hinges have their zero direction along +Y: local = rotation about axis.
            const float mid = 0.5f * (c->min_rad + c->max_rad);
            const float a = mid + 0.95f * rng.uniform(c->min_rad - mid, c->max_rad - mid);
            return glm::angleAxis(a, c->axis_ps);
        }
        case ConstraintType::kCone:
        case ConstraintType::kEllipticalCone: {
            const vec3 b = glm::cross(c->axis_ps, c->ref_ps);
            const float psi = rng.uniform(0.0f, kTwoPi);
            const float ex = std::cos(psi) / c->half_angle_rad,
                        ey = std::sin(psi) / c->half_angle_b_rad;
            const float boundary = 1.0f / std::sqrt(ex * ex + ey * ey);
            const float phi = rng.uniform() * 0.95f * boundary;
            const vec3 u = c->ref_ps * std::cos(psi) + b * std::sin(psi);
            const vec3 dir = c->axis_ps * std::cos(phi) + u * std::sin(phi);
            return rotationBetween(kBoneAxis_ls, dir) * twist;
        }
    }
    return quat(1, 0, 0, 0);
}

inline JointConstraint randomConstraint(Rng& rng, Limits limits, size_t bone) {
    // kHinges is a leg: parallel knees (+Z). kMixed mixes axes and joint kinds.
    const vec3 hinge_axis =
        limits == Limits::kHinges || rng.uniform() < 0.5f ? vec3(0, 0, 1) : vec3(1, 0, 0);
    const JointConstraint hinge = JointConstraint::hinge(
        hinge_axis, vec3(0, 1, 0), -rng.uniform(0.1f, 2.0f), rng.uniform(0.1f, 2.0f));
    if (limits == Limits::kHinges && bone > 0) return hinge;
    // A leg: a ball hip (cone, free twist) and hinge knees.
    if (limits == Limits::kHinges)
        return JointConstraint::cone(vec3(0, 1, 0), rng.uniform(0.5f, 1.5f));
    switch (rng.below(4)) {
        case 0: return hinge;
        case 1: return JointConstraint::cone(vec3(0, 1, 0), rng.uniform(0.3f, 1.5f));
        case 2:
            return JointConstraint::ellipticalCone(vec3(0, 1, 0), vec3(1, 0, 0),
                                                   rng.uniform(0.3f, 1.5f), rng.uniform(0.3f, 1.5f))
                .withTwist(-rng.uniform(0.2f, 1.0f), rng.uniform(0.2f, 1.0f));
        default: return JointConstraint{}.withTwist(-1.0f, 1.0f);
    }
}

/// Random local rotations within the chain's limits.
inline void randomPose(Rng& rng, const TestChain& c, std::vector<quat>& local) {
    local.resize(c.lengths.size());
    for (size_t i = 0; i < local.size(); ++i)
        local[i] = randomLocal(rng, c.constraints.empty() ? nullptr : &c.constraints[i]);
}

/// Joint positions (and frames, if any) from local rotations.
inline void applyPose(TestChain& c, const std::vector<quat>& local) {
    std::vector<quat> frames(c.lengths.size());
    forwardKinematics(local, c.lengths, c.root_frame, c.joints, frames);
    if (!c.frames.empty()) c.frames = frames;
}

/// A chain of `n` bones (0.05 to 0.3 m) at a random root, in a random pose inside its limits.
inline TestChain randomChain(Rng& rng, size_t n, Limits limits) {
    TestChain c;
    c.lengths.resize(n);
    for (float& l : c.lengths) l = rng.uniform(0.05f, 0.3f);
    c.joints.assign(n + 1, vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
    c.root_frame = randomRotation(rng);
    if (limits != Limits::kFree) c.frames.resize(n);
    if (limits == Limits::kHinges || limits == Limits::kMixed)
        for (size_t i = 0; i < n; ++i) c.constraints.push_back(randomConstraint(rng, limits, i));
    std::vector<quat> local;
    randomPose(rng, c, local);
    applyPose(c, local);
    return c;
}

/// A reachable target: the end effector of another random pose inside the limits.
inline vec3 reachableTarget(Rng& rng, const TestChain& c) {
    TestChain copy = c;
    if (copy.frames.empty()) copy.frames.resize(c.lengths.size());
    std::vector<quat> local;
    randomPose(rng, copy, local);
    applyPose(copy, local);
    return copy.joints.back();
}

inline vec3 unreachableTarget(Rng& rng, const TestChain& c) {
    return c.joints[0] + rng.unitVector() * c.total() * rng.uniform(1.2f, 3.0f);
}

inline bool allFinite(const TestChain& c) {
    for (const vec3& p : c.joints)
        if (!isFinite(p)) return false;
    for (const quat& q : c.frames)
        if (!isFinite(q)) return false;
    return true;
}

inline bool lengthsPreserved(const TestChain& c, float rel = 1e-5f) {
    for (size_t i = 0; i < c.lengths.size(); ++i) {
        const float d = glm::distance(c.joints[i], c.joints[i + 1]);
        if (std::abs(d - c.lengths[i]) > rel * std::max(c.lengths[i], 0.1f)) return false;
    }
    return true;
}

/// Every bone satisfies its constraint and its frame points along the bone.
inline bool constraintsHold(const TestChain& c, float tol_rad = 2e-3f) {
    quat parent = c.root_frame;
    for (size_t i = 0; i < c.lengths.size(); ++i) {
        const quat local = glm::conjugate(parent) * c.frames[i];
        if (!c.constraints.empty() && !satisfies(c.constraints[i], local, tol_rad)) return false;
        if (c.lengths[i] > 1e-4f) {
            const vec3 dir = glm::normalize(c.joints[i + 1] - c.joints[i]);
            if (glm::distance(dir, c.frames[i] * kBoneAxis_ls) > 1e-3f) return false;
        }
        parent = c.frames[i];
    }
    return true;
}

/// What a solver supports, and how strict its checks are.
struct SolverTraits {
    float tolerance_m = 1e-4f;            ///< the tolerance the solver was given
    double min_reach_rate = 0.995;        ///< required success on reachable, unconstrained targets
    double min_reach_rate_limited = 0.0;  ///< required success with limits (kHinges/kMixed)
    float straight_tol_rad = 1e-3f;  ///< allowed bone angle off the ray for unreachable targets
    size_t min_bones = 2, max_bones = 8;
    bool constraints = true;  ///< whether the solver supports constraints
};

inline size_t boneCount(Rng& rng, const SolverTraits& t) {
    return t.min_bones + rng.below(uint32_t(t.max_bones - t.min_bones + 1));
}

inline std::vector<Limits> limitModes(const SolverTraits& t) {
    if (!t.constraints) return {Limits::kFree, Limits::kFreeWithFrames};
    return {Limits::kFree, Limits::kFreeWithFrames, Limits::kHinges, Limits::kMixed};
}

// ---- the properties -------------------------------------------------------------

inline void checkLengthsAndRoot(const ChainSolver& solve, const SolverTraits& t, int seeds) {
    for (Limits mode : limitModes(t)) {
        for (int s = 0; s < seeds; ++s) {
            Rng rng(uint64_t(s) * 7919u + 1);
            TestChain c = randomChain(rng, boneCount(rng, t), mode);
            const vec3 root = c.joints[0];
            const vec3 target =
                rng.uniform() < 0.3f ? unreachableTarget(rng, c) : reachableTarget(rng, c);
            const SolveResult r = solve(c.view(), target);
            INFO("seed " << s << " mode " << int(mode) << " status " << toString(r.status));
            REQUIRE(r.status != SolveStatus::kInvalidInput);
            REQUIRE(std::memcmp(&root, &c.joints[0], sizeof(vec3)) == 0);
            REQUIRE(lengthsPreserved(c));
            REQUIRE(isFinite(r.error_m));
            REQUIRE(r.error_m == Approx(glm::distance(c.joints.back(), target)).margin(1e-6));
        }
    }
}

/// Returns the measured success rate for `mode`.
inline double reachRate(const ChainSolver& solve, const SolverTraits& t, Limits mode, int seeds) {
    int reached = 0;
    for (int s = 0; s < seeds; ++s) {
        Rng rng(uint64_t(s) * 104729u + 3);
        TestChain c = randomChain(rng, boneCount(rng, t), mode);
        const vec3 target = reachableTarget(rng, c);
        const SolveResult r = solve(c.view(), target);
        if (r.status == SolveStatus::kReached) {
            ++reached;
            REQUIRE(glm::distance(c.joints.back(), target) <= t.tolerance_m * 1.001f);
        }
    }
    return double(reached) / double(seeds);
}

inline void checkReach(const ChainSolver& solve, const SolverTraits& t, int seeds) {
    for (Limits mode : limitModes(t)) {
        const double rate = reachRate(solve, t, mode, seeds);
        const bool limited = mode == Limits::kHinges || mode == Limits::kMixed;
        INFO("mode " << int(mode) << " success rate " << rate);
        CHECK(rate >= (limited ? t.min_reach_rate_limited : t.min_reach_rate));
    }
}

inline void checkUnreachableStraight(const ChainSolver& solve, const SolverTraits& t, int seeds) {
    for (int s = 0; s < seeds; ++s) {
        Rng rng(uint64_t(s) * 31337u + 5);
        TestChain c =
            randomChain(rng, boneCount(rng, t), s % 2 ? Limits::kFree : Limits::kFreeWithFrames);
        const vec3 target = unreachableTarget(rng, c);
        const SolveResult r = solve(c.view(), target);
        INFO("seed " << s);
        REQUIRE(r.status == SolveStatus::kUnreachable);
        const vec3 dir = glm::normalize(target - c.joints[0]);
        for (size_t i = 0; i < c.lengths.size(); ++i) {
            const vec3 b = glm::normalize(c.joints[i + 1] - c.joints[i]);
            REQUIRE(angleBetween(b, dir) <= t.straight_tol_rad);
        }
        REQUIRE(r.error_m == Approx(glm::distance(target, c.joints[0]) - c.total()).epsilon(1e-3));
    }
}

inline void checkConstraintsHold(const ChainSolver& solve, const SolverTraits& t, int seeds) {
    for (Limits mode : {Limits::kHinges, Limits::kMixed}) {
        for (int s = 0; s < seeds; ++s) {
            Rng rng(uint64_t(s) * 4099u + 7);
            TestChain c = randomChain(rng, boneCount(rng, t), mode);
            REQUIRE(constraintsHold(c));  // the start pose is inside the limits
            const vec3 target =
                rng.uniform() < 0.3f ? unreachableTarget(rng, c) : reachableTarget(rng, c);
            solve(c.view(), target);
            INFO("seed " << s << " mode " << int(mode));
            REQUIRE(constraintsHold(c));
        }
    }
}

inline void checkDegenerate(const ChainSolver& solve, const SolverTraits& t, int seeds) {
    for (Limits mode : limitModes(t)) {
        for (int s = 0; s < seeds; ++s) {
            Rng rng(uint64_t(s) * 65537u + 11);
            const size_t n = boneCount(rng, t);
            // A zero-length bone.
            TestChain a = randomChain(rng, n, mode);
            a.lengths[rng.below(uint32_t(n))] = 0.0f;
            std::vector<quat> local;
            randomPose(rng, a, local);
            applyPose(a, local);
            SolveResult r = solve(a.view(), reachableTarget(rng, a));
            REQUIRE(r.status != SolveStatus::kInvalidInput);
            REQUIRE(allFinite(a));
            REQUIRE(isFinite(r.error_m));
            // A target exactly at the root.
            TestChain b = randomChain(rng, n, mode);
            r = solve(b.view(), b.joints[0]);
            REQUIRE(r.status != SolveStatus::kInvalidInput);
            REQUIRE(allFinite(b));
            REQUIRE(lengthsPreserved(b));
            // Every joint at the root (coincident joints).
            TestChain c = randomChain(rng, n, mode);
            for (vec3& p : c.joints) p = c.joints[0];
            if (!c.frames.empty()) std::fill(c.frames.begin(), c.frames.end(), c.root_frame);
            r = solve(c.view(), reachableTarget(rng, c));
            REQUIRE(r.status != SolveStatus::kInvalidInput);
            REQUIRE(allFinite(c));
            REQUIRE(lengthsPreserved(c));
        }
    }
}

inline void checkInvalid(const ChainSolver& solve, const SolverTraits& t) {
    Rng rng(99);
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (const vec3& bad : {vec3(inf, 0, 0), vec3(0, -inf, 0), vec3(nan, 0, 0), vec3(0, 0, nan)}) {
        TestChain c = randomChain(rng, t.min_bones, Limits::kFreeWithFrames);
        const TestChain before = c;
        const SolveResult r = solve(c.view(), bad);
        REQUIRE(r.status == SolveStatus::kInvalidInput);
        REQUIRE(std::memcmp(c.joints.data(), before.joints.data(),
                            c.joints.size() * sizeof(vec3)) == 0);
    }
    TestChain c = randomChain(rng, t.min_bones, Limits::kFree);
    c.lengths[0] = -0.1f;
    REQUIRE(solve(c.view(), c.joints[0]).status == SolveStatus::kInvalidInput);
    c = randomChain(rng, t.min_bones, Limits::kFree);
    c.joints[1].x = nan;
    REQUIRE(solve(c.view(), c.joints[0]).status == SolveStatus::kInvalidInput);
    c = randomChain(rng, t.min_bones, Limits::kFree);
    c.joints.pop_back();
    REQUIRE(solve(c.view(), c.joints[0]).status == SolveStatus::kInvalidInput);
}

inline void checkDeterministic(const ChainSolver& solve, const SolverTraits& t, int seeds) {
    for (Limits mode : limitModes(t)) {
        for (int s = 0; s < seeds; ++s) {
            Rng rng(uint64_t(s) * 12289u + 13);
            TestChain a = randomChain(rng, boneCount(rng, t), mode);
            TestChain b = a;
            const vec3 target = reachableTarget(rng, a);
            const SolveResult ra = solve(a.view(), target);
            const SolveResult rb = solve(b.view(), target);
            REQUIRE(ra.status == rb.status);
            REQUIRE(ra.iterations == rb.iterations);
            REQUIRE(std::memcmp(&ra.error_m, &rb.error_m, sizeof(float)) == 0);
            REQUIRE(std::memcmp(a.joints.data(), b.joints.data(), a.joints.size() * sizeof(vec3)) ==
                    0);
            if (!a.frames.empty())
                REQUIRE(std::memcmp(a.frames.data(), b.frames.data(),
                                    a.frames.size() * sizeof(quat)) == 0);
        }
    }
}

/// Forward kinematics of the recovered local rotations reproduces the solved joints.
inline void checkRotationRecovery(const ChainSolver& solve, const SolverTraits& t, int seeds) {
    for (Limits mode : limitModes(t)) {
        if (mode == Limits::kFree) continue;
        for (int s = 0; s < seeds; ++s) {
            Rng rng(uint64_t(s) * 8191u + 17);
            TestChain c = randomChain(rng, boneCount(rng, t), mode);
            solve(c.view(), reachableTarget(rng, c));
            std::vector<quat> local(c.lengths.size()), frames(c.lengths.size());
            localRotations(c.frames, c.root_frame, local);
            std::vector<vec3> joints(c.joints.size());
            joints[0] = c.joints[0];
            forwardKinematics(local, c.lengths, c.root_frame, joints, frames);
            for (size_t i = 0; i < joints.size(); ++i)
                REQUIRE(glm::distance(joints[i], c.joints[i]) <= 1e-4f);
        }
    }
}

}  // namespace tarsus::ik::test
