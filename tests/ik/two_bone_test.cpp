#include "tarsus/ik/fabrik.h"

#include <array>
#include <cstring>
#include <limits>
#include <utility>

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

/// The view form, as a ChainSolver.
SolveResult viewForm(const ChainView& c, const vec3& target) { return solveTwoBone(c, target); }

/// The model form on the same limb: the model built from the view's lengths, the goal from
/// its root, root frame and pole. It has no constraints (the properties run it on free
/// chains only) and refuses zero lengths at build time.
SolveResult modelForm(const ChainView& c, const vec3& target) {
    REQUIRE(c.constraints.empty());
    if (c.lengths_m.size() != 2 || c.joints_ws.size() != 3)
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    const Result<TwoBoneModel> m = buildTwoBoneModel(c.lengths_m[0], c.lengths_m[1]);
    if (!m.ok()) return {SolveStatus::kInvalidInput, 0, 0.0f};
    TwoBoneGoal g;
    g.root_ws = c.joints_ws[0];
    g.root_frame_ws = c.root_frame_ws;
    g.target_ws = target;
    g.pole_ws = c.pole_ws;
    g.use_pole = c.use_pole;
    return solveTwoBone(*m, g, std::span<vec3, 3>(c.joints_ws.data(), 3), c.frames_ws);
}

bool sameBits(const TestChain& a, const TestChain& b) {
    // (memcmp is not given the null data of an empty vector.)
    return a.joints.size() == b.joints.size() && a.frames.size() == b.frames.size() &&
           std::memcmp(a.joints.data(), b.joints.data(), a.joints.size() * sizeof(vec3)) == 0 &&
           (a.frames.empty() ||
            std::memcmp(a.frames.data(), b.frames.data(), a.frames.size() * sizeof(quat)) == 0);
}
}  // namespace

TEST_CASE("solveTwoBone properties", "[ik][two_bone]") {
    const SolverTraits t = twoBoneTraits();
    SECTION("bone lengths are preserved and the root never moves") {
        checkLengthsAndRoot(viewForm, t, 300);
    }
    SECTION("reachable targets are reached (measured success rate)") {
        checkReach(viewForm, t, 500);
    }
    SECTION("an unreachable target leaves the chain straight toward it") {
        checkUnreachableStraight(viewForm, t, 300);
    }
    SECTION("no constraint is violated after a solve") { checkConstraintsHold(viewForm, t, 300); }
    SECTION("degenerate input gives no NaN") { checkDegenerate(viewForm, t, 200); }
    SECTION("a target at infinity or NaN is invalid input") { checkInvalid(viewForm, t); }
    SECTION("the same input gives bitwise the same output") {
        checkDeterministic(viewForm, t, 100);
    }
    SECTION("forward kinematics of the recovered rotations reproduces the positions") {
        checkRotationRecovery(viewForm, t, 200);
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

TEST_CASE("solveTwoBone on a built model: the same properties", "[ik][two_bone]") {
    SolverTraits t = twoBoneTraits();
    t.constraints = false;
    SECTION("bone lengths are preserved and the root never moves") {
        checkLengthsAndRoot(modelForm, t, 300);
    }
    SECTION("reachable targets are reached") { checkReach(modelForm, t, 500); }
    SECTION("an unreachable target leaves the chain straight toward it") {
        checkUnreachableStraight(modelForm, t, 300);
    }
    SECTION("a target at infinity or NaN is invalid input") { checkInvalid(modelForm, t); }
    SECTION("the same input gives bitwise the same output") {
        checkDeterministic(modelForm, t, 100);
    }
    SECTION("forward kinematics of the recovered rotations reproduces the positions") {
        checkRotationRecovery(modelForm, t, 200);
    }
}

TEST_CASE("solveTwoBone on a model gives the view form's pose and frames bit for bit",
          "[ik][two_bone]") {
    // Warm walks over random limbs, with and without a pole, with and without frames,
    // through the degenerate cases too (targets on the root, beyond reach, inside the
    // inner radius, hints on the reach line): both forms share one closed form and one
    // general form, so every step must agree to the bit.
    int compared = 0, degenerate = 0;
    for (int s = 0; s < 60; ++s) {
        Rng rng(uint64_t(s) * 104729u + 17);
        TestChain a = randomChain(rng, 2, s % 2 ? Limits::kFreeWithFrames : Limits::kFree);
        a.pole = a.joints[0] + rng.unitVector() * 2.0f;
        a.use_pole = s % 3 != 0;
        TestChain b = a;
        vec3 target = reachableTarget(rng, a);
        for (int k = 0; k < 400; ++k) {
            const float r = rng.uniform();
            if (r < 0.02f) {
                target = a.joints[0];  // on the root
            } else if (r < 0.04f) {
                target = a.joints[0] + rng.unitVector() * (a.total() * 1.5f);  // beyond reach
            } else if (r < 0.06f && a.use_pole) {
                a.pole = b.pole = target + (target - a.joints[0]);  // hint on the reach line
            } else {
                target += rng.unitVector() * 0.01f;
            }
            const SolveResult ra = viewForm(a.view(), target);
            const SolveResult rb = modelForm(b.view(), target);
            REQUIRE(ra.status == rb.status);
            REQUIRE(ra.iterations == rb.iterations);
            REQUIRE(std::memcmp(&ra.error_m, &rb.error_m, sizeof(float)) == 0);
            REQUIRE(sameBits(a, b));
            ++compared;
            degenerate += ra.status != SolveStatus::kReached;
        }
    }
    REQUIRE(compared == 60 * 400);
    REQUIRE(degenerate > 100);  // the walks did reach the general form's cases
}

TEST_CASE("buildTwoBoneModel and the model form reject bad input with nothing written",
          "[ik][two_bone]") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    for (const auto& [l0, l1] : std::vector<std::pair<float, float>>{{0.0f, 0.3f},
                                                                     {0.3f, 0.0f},
                                                                     {-0.1f, 0.3f},
                                                                     {nan, 0.3f},
                                                                     {0.3f, inf},
                                                                     {3e38f, 3e38f},
                                                                     {2e6f, 0.3f}}) {
        const Result<TwoBoneModel> m = buildTwoBoneModel(l0, l1);
        REQUIRE_FALSE(m.ok());
        REQUIRE(m.error().find("length") != std::string::npos);
        REQUIRE(m.error().find('\n') == std::string::npos);
    }
    const TwoBoneModel model = buildTwoBoneModel(0.3f, 0.25f).value();
    REQUIRE(model.reach() == 0.3f + 0.25f);
    int cases[7] = {};
    for (int s = 0; s < 700; ++s) {
        Rng rng(uint64_t(s) + 900);
        TwoBoneGoal g;
        g.root_ws = rng.unitVector();
        g.target_ws = g.root_ws + rng.unitVector() * 0.3f;
        g.pole_ws = g.root_ws + rng.unitVector();
        g.use_pole = rng.below(2) == 0;
        std::array<vec3, 3> joints = {g.root_ws, g.root_ws + vec3(0, 0.3f, 0),
                                      g.root_ws + vec3(0, 0.55f, 0)};
        std::array<quat, 2> frames = {quat(1, 0, 0, 0), quat(1, 0, 0, 0)};
        // Which value, lane and frame are spoiled are drawn independently of the case.
        const uint32_t pick = rng.below(3), lane = rng.below(3), frame = rng.below(2);
        const float bad = pick == 0 ? nan : (pick == 1 ? inf : -inf);
        size_t frame_count = 2;
        const TwoBoneModel* m = &model;
        const TwoBoneModel unbuilt;
        const int which = s % 7;
        ++cases[which];
        switch (which) {
            case 0: g.target_ws[lane] = bad; break;
            case 1: g.root_ws[lane] = bad; break;
            case 2:  // the hint in use
                if (g.use_pole)
                    g.pole_ws[lane] = bad;
                else
                    joints[1][lane] = bad;
                break;
            case 3: frames[frame] = quat(1.1f, 0.0f, 0.0f, 0.0f); break;  // not unit
            case 4: frames[frame][lane] = nan; break;
            case 5:
                if (rng.below(2) == 0)
                    frame_count = rng.below(2) == 0 ? 1 : 3;  // one frame, or three
                else
                    g.root_frame_ws = quat(rng.below(2) == 0 ? 0.0f : 1.5f, 0.0f, 0.0f, 0.0f);
                break;
            default: m = &unbuilt; break;  // a model that was never built
        }
        std::array<quat, 3> frame_store = {frames[0], frames[1], quat(1, 0, 0, 0)};
        const auto joints_before = joints;
        const auto frames_before = frame_store;
        const SolveResult r =
            solveTwoBone(*m, g, joints, std::span(frame_store.data(), frame_count));
        REQUIRE(r.status == SolveStatus::kInvalidInput);
        REQUIRE(std::memcmp(joints.data(), joints_before.data(), sizeof(joints)) == 0);
        REQUIRE(std::memcmp(frame_store.data(), frames_before.data(), sizeof(frame_store)) == 0);
    }
    for (int c : cases) REQUIRE(c == 100);
}

namespace {
/// Frames unit, each frame's +Y along its bone, bone lengths kept: what every solve that
/// is not invalid must leave, whatever the warm start.
void requireSoundLimb(const TestChain& c) {
    REQUIRE(allFinite(c));
    for (int b = 0; b < 2; ++b) {
        const vec3 d = c.joints[b + 1] - c.joints[b];
        REQUIRE(std::abs(glm::length(d) - c.lengths[b]) <= 1e-5f * c.lengths[b] + 1e-7f);
        if (c.frames.empty()) continue;
        REQUIRE(std::abs(glm::length(c.frames[b]) - 1.0f) < 1e-5f);
        if (glm::length(d) > 1e-6f)
            REQUIRE(glm::distance(c.frames[b] * vec3(0, 1, 0), glm::normalize(d)) < 1e-3f);
    }
}
}  // namespace

TEST_CASE("solveTwoBone keeps frames unit and on their bones from any start, in both forms",
          "[ik][two_bone]") {
    // Cold solves from random unit frames to targets anywhere in reach, near full
    // extension and folded included: an arc between nearly opposite directions is where
    // rounding in a frame's norm shows most (a target just short of full reach below a
    // root whose frames point up once gave frames of norm 1.001, which the next call then
    // refused). Each solve is repeated, and the repeat must not be refused.
    int solved = 0;
    for (int s = 0; s < 20000; ++s) {
        Rng rng(uint64_t(s) * 2654435761u + 5);
        TestChain c = randomChain(rng, 2, Limits::kFreeWithFrames);
        // Random unit frames, and the joints that go with them (the general form reads the
        // old directions from the joints, the closed form from the frames).
        for (quat& f : c.frames) f = randomRotation(rng);
        for (int b = 0; b < 2; ++b)
            c.joints[b + 1] = c.joints[b] + c.frames[b] * vec3(0, 1, 0) * c.lengths[b];
        c.pole = c.joints[0] + rng.unitVector() * rng.uniform(0.01f, 10.0f);
        c.use_pole = rng.below(4) != 0;
        const float reach = c.total(), inner = std::abs(c.lengths[0] - c.lengths[1]);
        const float r = rng.below(3) == 0 ? reach * (1.0f - std::pow(10.0f, -rng.uniform(2, 6)))
                                          : rng.uniform(inner, reach);
        const vec3 target = c.joints[0] + rng.unitVector() * r;
        for (int form = 0; form < 2; ++form) {
            TestChain w = c;
            for (int k = 0; k < 2; ++k) {
                const SolveResult res =
                    form == 0 ? viewForm(w.view(), target) : modelForm(w.view(), target);
                REQUIRE(res.status != SolveStatus::kInvalidInput);
                requireSoundLimb(w);
            }
            ++solved;
        }
    }
    REQUIRE(solved == 40000);
    SECTION("the reported case: just short of full reach, straight below, frames up") {
        const TwoBoneModel model = buildTwoBoneModel(0.3f, 0.25f).value();
        for (const float y : {-0.54999f, -0.549999f, -0.5499999f}) {
            TwoBoneGoal g;
            g.pole_ws = vec3(1, 0, 0);
            g.target_ws = vec3(0, y, 0);
            std::array<vec3, 3> joints = {vec3(0), vec3(0, 0.3f, 0), vec3(0, 0.55f, 0)};
            std::array<quat, 2> frames = {quat(1, 0, 0, 0), quat(1, 0, 0, 0)};
            for (int k = 0; k < 2; ++k) {
                REQUIRE(solveTwoBone(model, g, joints, frames).status !=
                        SolveStatus::kInvalidInput);
                for (const quat& f : frames) REQUIRE(std::abs(glm::length(f) - 1.0f) < 1e-5f);
            }
        }
    }
}

TEST_CASE("solveTwoBone keeps both bone lengths for far hints, near the reach line or huge",
          "[ik][two_bone]") {
    // A pole hundreds of meters away and within a micrometre of the reach line once put the
    // knee 5 cm from the root of a 30 cm bone: the hint's part along the line was not all
    // projected out. One at 3e20 m overflowed its square and dropped the knee's bend.
    for (int s = 0; s < 3000; ++s) {
        Rng rng(uint64_t(s) + 77);
        TestChain c = randomChain(rng, 2, s % 2 ? Limits::kFreeWithFrames : Limits::kFree);
        const vec3 target = reachableTarget(rng, c);
        const vec3 line = target - c.joints[0];
        if (glm::length(line) < 1e-3f) continue;
        const float far = s % 10 == 0 ? 3e20f : rng.uniform(10.0f, 1000.0f);
        c.pole = c.joints[0] + glm::normalize(line) * far +
                 rng.unitVector() * (far * std::pow(10.0f, -rng.uniform(4, 9)));
        c.use_pole = true;
        for (int form = 0; form < 2; ++form) {
            TestChain w = c;
            const SolveResult r =
                form == 0 ? viewForm(w.view(), target) : modelForm(w.view(), target);
            REQUIRE(r.status != SolveStatus::kInvalidInput);
            requireSoundLimb(w);
        }
    }
    SECTION("the reported case") {
        TestChain c;
        c.lengths = {0.3f, 0.25f};
        c.joints = {vec3(0), vec3(0, 0.3f, 0), vec3(0, 0.55f, 0)};
        c.pole = vec3(0.0f, 374.0f, 9.35f + 1e-6f);
        c.use_pole = true;
        REQUIRE(viewForm(c.view(), vec3(0.0f, 0.4f, 0.01f)).status != SolveStatus::kInvalidInput);
        requireSoundLimb(c);
    }
    SECTION("a reach too long to square is invalid input, with nothing written") {
        TestChain c;
        c.lengths = {0.3f, 0.25f};
        c.joints = {vec3(0), vec3(0, 0.3f, 0), vec3(0, 0.55f, 0)};
        const TestChain before = c;
        for (const vec3& t : {vec3(2e19f, 0, 0), vec3(0, -3e38f, 0)}) {
            REQUIRE(viewForm(c.view(), t).status == SolveStatus::kInvalidInput);
            REQUIRE(modelForm(c.view(), t).status == SolveStatus::kInvalidInput);
            REQUIRE(c.joints == before.joints);
            // The model form with a root away from joint 0: joint 0 is not moved either.
            const TwoBoneModel model = buildTwoBoneModel(0.3f, 0.25f).value();
            TwoBoneGoal g;
            g.root_ws = vec3(1, 2, 3);
            g.target_ws = t;
            REQUIRE(solveTwoBone(model, g, std::span<vec3, 3>(c.joints.data(), 3), {}).status ==
                    SolveStatus::kInvalidInput);
            REQUIRE(c.joints == before.joints);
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
