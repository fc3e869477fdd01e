// The leg handle: classification, limits on every solve, walking, batch = single.

#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <vector>

#include "tarsus/core/rng.h"
#include "tarsus/ik/leg.h"

using namespace tarsus;
using namespace tarsus::ik;

namespace {

enum class Hip { kCone, kEllipticalTwist, kYaw, kPitch, kFree };

struct TestLeg {
    std::vector<float> lengths;
    std::vector<JointConstraint> constraints;
    std::vector<quat> rest_local;
    quat root{1, 0, 0, 0};
    vec3 hip{0};
    vec3 pole_rs{0};  // bend hint, root space, relative to the hip
    LegModel model;

    LegModelDesc desc() const { return {lengths, constraints, rest_local}; }
    LegGoal goal(const vec3& target) const {
        LegGoal g;
        g.hip_ws = hip;
        g.root_frame_ws = root;
        g.target_ws = target;
        g.pole_ws = hip + root * pole_rs;
        return g;
    }
};

/// A creature-like leg of `n` bones in the root frame's XY plane (knees about Z), with
/// limits built around the rest pose as the creature files do; a random root frame.
TestLeg makeLeg(Rng& rng, Hip hip, size_t n) {
    TestLeg t;
    t.root = glm::angleAxis(rng.uniform(0.0f, kPi), rng.unitVector());
    t.hip = vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    t.lengths.resize(n);
    std::vector<vec3> j(n + 1, vec3(0));
    const float angles[] = {0.35f, 0.7f, -0.8f, -1.5f, -1.9f, -2.2f, -2.4f, -2.5f};
    for (size_t i = 0; i < n; ++i) {
        t.lengths[i] = i == 0 ? rng.uniform(0.02f, 0.05f) : rng.uniform(0.06f, 0.14f);
        const float a = angles[i] + rng.uniform(-0.1f, 0.1f);
        j[i + 1] = j[i] + vec3(std::cos(a), std::sin(a), 0.0f) * t.lengths[i];
    }
    std::vector<quat> frames(n);
    initFrames(j, quat(1, 0, 0, 0), vec3(0, 1, 0), frames);
    t.rest_local.resize(n);
    localRotations(frames, quat(1, 0, 0, 0), t.rest_local);
    t.pole_rs = vec3(0.05f, 0.4f, 0.0f);
    if (hip == Hip::kFree) return t;
    const vec3 z(0, 0, 1);
    for (size_t i = 0; i < n; ++i) {
        const quat parent = i == 0 ? quat(1, 0, 0, 0) : frames[i - 1];
        const vec3 dir_ps = glm::conjugate(parent) * (frames[i] * kBoneAxis_ls);
        const vec3 lateral_ps = glm::conjugate(parent) * z;
        const float lo = -rng.uniform(0.5f, 1.3f), hi = rng.uniform(0.5f, 1.3f);
        JointConstraint c;
        if (i > 0 || hip == Hip::kPitch) {
            c = JointConstraint::hinge(lateral_ps,
                                       glm::normalize(projectOnPlane(dir_ps, lateral_ps)), lo, hi);
        } else if (hip == Hip::kYaw) {
            const vec3 up(0, 1, 0);
            c = JointConstraint::hinge(up, glm::normalize(projectOnPlane(dir_ps, up)), -0.6f, 0.6f);
        } else if (hip == Hip::kCone) {
            c = JointConstraint::cone(dir_ps, rng.uniform(0.5f, 1.0f));
        } else {
            const vec3 ref = glm::normalize(projectOnPlane(lateral_ps, dir_ps));
            const quat swing = rotationBetween(kBoneAxis_ls, dir_ps);
            const quat tw = glm::conjugate(swing) * t.rest_local[0];
            const float rest_twist = wrapAngle(2.0f * std::atan2(tw.y, tw.w));
            const float w = rng.uniform(0.15f, 0.4f);
            c = JointConstraint::ellipticalCone(dir_ps, ref, rng.uniform(0.4f, 0.8f),
                                                rng.uniform(0.3f, 0.7f))
                    .withTwist(std::max(-kPi + 0.05f, rest_twist - w),
                               std::min(kPi - 0.05f, rest_twist + w));
        }
        t.constraints.push_back(c);
    }
    auto built = buildLegModel(t.desc());
    INFO((built.ok() ? std::string() : built.error()));
    REQUIRE(built.ok());
    t.model = built.value();
    return t;
}

/// A local rotation inside `c` (5 % inside its ranges), for a hinge relative to the rest.
quat randomLocal(Rng& rng, const JointConstraint& c, const quat& rest) {
    const auto inside = [&](float lo, float hi) {
        const float m = 0.05f * (hi - lo);
        return rng.uniform(lo + m, hi - m);
    };
    if (c.type == ConstraintType::kHinge)
        return glm::normalize(glm::angleAxis(inside(c.min_rad, c.max_rad), c.axis_ps) * rest);
    const vec3 b = glm::cross(c.axis_ps, c.ref_ps);
    const float psi = rng.uniform(0.0f, kTwoPi);
    const float ex = std::cos(psi) / c.half_angle_rad, ey = std::sin(psi) / c.half_angle_b_rad;
    const float phi = rng.uniform() * 0.95f / std::sqrt(ex * ex + ey * ey);
    const vec3 u = c.ref_ps * std::cos(psi) + b * std::sin(psi);
    const vec3 dir = c.axis_ps * std::cos(phi) + u * std::sin(phi);
    const float twist = inside(std::max(c.twist_min_rad, -kPi), std::min(c.twist_max_rad, kPi));
    return rotationBetween(kBoneAxis_ls, dir) * glm::angleAxis(twist, kBoneAxis_ls);
}

/// The foot of a random pose inside the limits.
vec3 reachableTarget(Rng& rng, const TestLeg& t) {
    quat f = t.root;
    vec3 p = t.hip;
    for (size_t i = 0; i < t.lengths.size(); ++i) {
        f = glm::normalize(f * randomLocal(rng, t.constraints[i], t.rest_local[i]));
        p += (f * kBoneAxis_ls) * t.lengths[i];
    }
    return p;
}

/// Lengths kept, frames along the bones and every joint inside its limits.
void requireValidPose(const TestLeg& t, const LegState& state, const std::vector<vec3>& joints) {
    const size_t n = t.lengths.size();
    std::vector<quat> frames(n), local(n);
    REQUIRE(legFrames(t.model, t.root, state, joints, frames));
    localRotations(frames, t.root, local);
    for (size_t i = 0; i < n; ++i) {
        INFO("bone " << i);
        REQUIRE(glm::distance(joints[i], joints[i + 1]) == Approx(t.lengths[i]).margin(1e-5));
        REQUIRE(glm::distance(glm::normalize(joints[i + 1] - joints[i]), frames[i] * kBoneAxis_ls) <
                1e-3f);
        REQUIRE(satisfies(t.constraints[i], local[i], 2e-3f));
    }
}

std::vector<vec3> restJoints(const TestLeg& t) {
    std::vector<vec3> j(t.lengths.size() + 1);
    t.model.restPose(t.goal(t.hip), j);
    return j;
}

/// A walking foot path around the rest foot: stance drags it back a fifth of the reach
/// along the root frame's Z, swing lifts it forward again.
std::vector<vec3> walk(const TestLeg& t, size_t frames) {
    const vec3 foot = restJoints(t).back();
    // A leg that cannot turn its plane walks in it.
    const bool pitch = t.model.shape() == LegShape::kPitchHip;
    const vec3 fwd = t.root * (pitch ? vec3(1, 0, 0) : vec3(0, 0, 1)), up = t.root * vec3(0, 1, 0);
    const float half = 0.1f * t.model.reach();
    std::vector<vec3> path;
    for (size_t f = 0; f < frames; ++f) {
        const int phase = int(f % 24);
        vec3 p = foot;
        if (phase < 16) {
            p += fwd * (half - 2.0f * half * float(phase) / 16.0f);
        } else {
            const float s = float(phase - 16) / 8.0f;
            p +=
                fwd * (-half + 2.0f * half * s) + up * (0.1f * t.model.reach() * std::sin(kPi * s));
        }
        path.push_back(p);
    }
    return path;
}

const Hip kPlanarHips[] = {Hip::kCone, Hip::kEllipticalTwist, Hip::kYaw, Hip::kPitch};

}  // namespace

TEST_CASE("buildLegModel classifies and validates legs", "[ik][leg]") {
    SECTION("creature legs are planar, each hip kind its shape") {
        const std::pair<Hip, LegShape> cases[] = {{Hip::kCone, LegShape::kBallHip},
                                                  {Hip::kEllipticalTwist, LegShape::kBallHip},
                                                  {Hip::kYaw, LegShape::kYawHip},
                                                  {Hip::kPitch, LegShape::kPitchHip}};
        for (int s = 0; s < 20; ++s)
            for (const auto& [hip, shape] : cases) {
                Rng rng(uint64_t(s) + 1);
                const size_t n = 2 + rng.below(5);
                const TestLeg t = makeLeg(rng, hip, n);
                INFO("seed " << s << " bones " << n);
                REQUIRE(t.model.shape() == shape);
                REQUIRE(t.model.boneCount() == n);
                REQUIRE(t.model.reach() == Approx(chainLength(t.lengths)));
            }
    }
    SECTION("knees that are not parallel, and unconstrained legs, take the general path") {
        Rng rng(7);
        TestLeg t = makeLeg(rng, Hip::kCone, 4);
        t.constraints[2].axis_ps = glm::normalize(t.constraints[2].axis_ps + vec3(0.3f, 0, 0));
        t.constraints[2].ref_ps =
            glm::normalize(projectOnPlane(t.constraints[2].ref_ps, t.constraints[2].axis_ps));
        auto general = buildLegModel(t.desc());
        REQUIRE(general.ok());
        REQUIRE(general->shape() == LegShape::kGeneral);
        Rng rng2(8);
        const TestLeg free = makeLeg(rng2, Hip::kFree, 3);
        auto unconstrained = buildLegModel(free.desc());
        REQUIRE(unconstrained.ok());
        REQUIRE(unconstrained->shape() == LegShape::kGeneral);
    }
    SECTION("bad descriptions are refused with the bone and field named") {
        Rng rng(9);
        TestLeg t = makeLeg(rng, Hip::kCone, 4);
        TestLeg a = t;
        a.lengths[1] = 0.0f;
        auto r = buildLegModel(a.desc());
        REQUIRE(!r.ok());
        REQUIRE(r.error().find("bones[1].length_m") != std::string::npos);
        TestLeg b = t;
        b.lengths[2] = std::numeric_limits<float>::quiet_NaN();
        REQUIRE(buildLegModel(b.desc()).error().find("bones[2].length_m") != std::string::npos);
        TestLeg c = t;
        c.constraints[3].axis_ps = vec3(0.0f, 2.0f, 0.0f);
        REQUIRE(buildLegModel(c.desc()).error().find("bones[3].constraint") != std::string::npos);
        TestLeg d = t;
        d.rest_local[0] = quat(2.0f, 0.0f, 0.0f, 0.0f);
        REQUIRE(buildLegModel(d.desc()).error().find("bones[0].rest_local_ls") !=
                std::string::npos);
        TestLeg e = t;
        e.constraints.pop_back();
        REQUIRE(buildLegModel(e.desc()).error().find("constraints") != std::string::npos);
        const std::vector<float> many(kMaxLegBones + 1, 0.1f);
        REQUIRE(!buildLegModel(LegModelDesc{many, {}, {}}).ok());
        REQUIRE(!buildLegModel(LegModelDesc{}).ok());
    }
}

TEST_CASE("solveLeg keeps every joint inside its limits", "[ik][leg]") {
    FabrikSettings s;
    s.max_iterations = 30;
    for (Hip hip : kPlanarHips) {
        int reached = 0, general_reached = 0, total = 0;
        for (int seed = 0; seed < 150; ++seed) {
            Rng rng(uint64_t(seed) * 7919u + uint64_t(hip));
            const TestLeg t = makeLeg(rng, hip, 2 + rng.below(5));
            std::vector<vec3> j = restJoints(t);
            LegState state = t.model.restState();
            const bool far = seed % 5 == 0;
            const vec3 target =
                far ? t.hip + rng.unitVector() * t.model.reach() * 1.5f : reachableTarget(rng, t);
            const SolveResult r = solveLeg(t.model, s, t.goal(target), j, state);
            INFO("hip " << int(hip) << " seed " << seed << " status " << toString(r.status));
            REQUIRE(r.status != SolveStatus::kInvalidInput);
            REQUIRE(r.error_m == Approx(glm::distance(j.back(), target)).margin(1e-5));
            REQUIRE(j[0] == t.hip);
            requireValidPose(t, state, j);
            if (far) {
                REQUIRE(r.status == SolveStatus::kUnreachable);
                continue;
            }
            ++total;
            reached += r.status == SolveStatus::kReached;
            if (r.status == SolveStatus::kReached) REQUIRE(r.error_m <= s.tolerance_m);
            // The general constrained FABRIK on the same leg, start and target.
            std::vector<vec3> gj = restJoints(t);
            std::vector<quat> gf(t.lengths.size());
            forwardKinematics(t.model.restLocals(), t.lengths, t.root, gj, gf);
            ChainView cv;
            cv.joints_ws = gj;
            cv.lengths_m = t.lengths;
            cv.constraints = t.constraints;
            cv.frames_ws = gf;
            cv.root_frame_ws = t.root;
            cv.pole_ws = t.goal(target).pole_ws;
            cv.use_pole = true;
            general_reached += solveFabrik(s, cv, target).status == SolveStatus::kReached;
        }
        // Cold from the rest pose to a random pose's foot, the knees may have to swing
        // through a limit, which FABRIK does not do (and the pole may pick another plane
        // than the random pose's): the planar solve must do at least as well as the
        // general constrained FABRIK.
        INFO("hip " << int(hip) << " reached " << reached << " general " << general_reached
                    << " of " << total);
        CHECK(reached >= general_reached);
    }
}

TEST_CASE("solveLeg follows a walking foot exactly", "[ik][leg]") {
    for (Hip hip : kPlanarHips) {
        int reached = 0, frames = 0;
        for (int seed = 0; seed < 8; ++seed) {
            Rng rng(uint64_t(seed) * 131u + 5);
            const TestLeg t = makeLeg(rng, hip, 3 + rng.below(3));
            std::vector<vec3> j = restJoints(t);
            LegState state = t.model.restState();
            const std::vector<vec3> path = walk(t, 96);
            int leg_reached = 0;
            for (size_t f = 0; f < path.size(); ++f) {
                const SolveResult r =
                    solveLeg(t.model, FabrikSettings{}, t.goal(path[f]), j, state);
                leg_reached += r.status == SolveStatus::kReached;
                INFO("hip " << int(hip) << " seed " << seed << " frame " << f);
                requireValidPose(t, state, j);
            }
            reached += leg_reached;
            frames += int(path.size());
            // Ball hips with a free twist and yaw hips turn their plane freely: every frame.
            if (hip == Hip::kCone || hip == Hip::kYaw) CHECK(leg_reached >= int(path.size()) - 1);
        }
        // Pitch hips (a fixed plane, limits that may stop the walk) and hips whose twist
        // limit holds the plane (turned about the hip–target line, then the general path):
        // floors below what was measured (0.86 and 0.73 over these seeds).
        const double rate = double(reached) / double(frames);
        INFO("hip " << int(hip) << " walk reached " << rate);
        CHECK(rate >= (hip == Hip::kPitch ? 0.8 : hip == Hip::kEllipticalTwist ? 0.65 : 0.99));
    }
}

TEST_CASE("solveLeg gives up only on a target it could not reach in the iterations left",
          "[ik][leg]") {
    // A leg stops iterating once its last gain, kept for every iteration left, would not
    // bring it to the tolerance (FABRIK's gains shrink as it converges, so the projection
    // is optimistic). From the same start the passes are the same, so a solve with ten
    // times the iterations follows the short one step for step: whenever it reaches a
    // target the short one gave up on, it must have needed more iterations than the short
    // one had. Yaw and pitch hips: one run of the passes (no hip-limit rounds).
    constexpr int kShort = 12;
    int early = 0, cases = 0;
    for (Hip hip : {Hip::kYaw, Hip::kPitch}) {
        for (int seed = 0; seed < 300; ++seed) {
            Rng rng(uint64_t(seed) * 104729u + uint64_t(hip));
            const TestLeg t = makeLeg(rng, hip, 2 + rng.below(4));
            // Within the reach, often outside the limits.
            const vec3 target =
                t.hip + rng.unitVector() * t.model.reach() * rng.uniform(0.3f, 0.95f);
            FabrikSettings shrt, lng;
            shrt.max_iterations = kShort;
            lng.max_iterations = 10 * kShort;
            std::vector<vec3> js = restJoints(t), jl = js;
            LegState ss = t.model.restState(), sl = ss;
            const SolveResult rs = solveLeg(t.model, shrt, t.goal(target), js, ss, {}, false);
            const SolveResult rl = solveLeg(t.model, lng, t.goal(target), jl, sl, {}, false);
            INFO("hip " << int(hip) << " seed " << seed << " short " << toString(rs.status)
                        << " in " << rs.iterations << ", long " << toString(rl.status) << " in "
                        << rl.iterations);
            requireValidPose(t, ss, js);
            if (rs.status == SolveStatus::kReached) {
                // Reached within the short budget: the long solve takes the same steps.
                REQUIRE(rl.status == SolveStatus::kReached);
                REQUIRE(rl.iterations == rs.iterations);
                continue;
            }
            ++cases;
            if (rs.iterations < kShort) ++early;
            if (rl.status == SolveStatus::kReached) REQUIRE(rl.iterations > kShort);
        }
    }
    // The rule saves work: most solves that miss stop before the limit.
    INFO(early << " of " << cases << " missed solves stopped early");
    CHECK(cases >= 50);
    CHECK(early * 2 >= cases);
}

TEST_CASE("solveLeg keeps a converged pose when solved again", "[ik][leg]") {
    // Callers solve every leg of a creature when one is due: a leg already on its target
    // must come back unchanged, with no iteration. (Twist-limited hips are left out: their
    // bend plane is turned to the twist limit from the goal's plane, so a second solve may
    // start from another plane than the one the pose is in.)
    for (Hip hip : {Hip::kCone, Hip::kYaw, Hip::kPitch}) {
        for (int seed = 0; seed < 60; ++seed) {
            Rng rng(uint64_t(seed) * 613u + uint64_t(hip));
            const TestLeg t = makeLeg(rng, hip, 2 + rng.below(5));
            std::vector<vec3> j = restJoints(t);
            LegState state = t.model.restState();
            const LegGoal goal = t.goal(reachableTarget(rng, t));
            if (solveLeg(t.model, FabrikSettings{}, goal, j, state).status != SolveStatus::kReached)
                continue;
            const std::vector<vec3> before = j;
            const SolveResult again = solveLeg(t.model, FabrikSettings{}, goal, j, state);
            INFO("hip " << int(hip) << " seed " << seed);
            REQUIRE(again.status == SolveStatus::kReached);
            REQUIRE(again.iterations == 0);
            for (size_t k = 0; k < j.size(); ++k) REQUIRE(glm::distance(j[k], before[k]) < 1e-5f);
        }
    }
}

TEST_CASE("solveLegs solves eight legs as solveLeg does", "[ik][leg][batch]") {
    // With and without the general fallback for lanes a hip limit holds (a caller with
    // its own recovery opts out of it, in both solvers alike).
    for (bool general : {true, false})
        for (Hip hip : kPlanarHips) {
            for (size_t legs : {size_t(8), size_t(6), size_t(19)}) {
                Rng rng(uint64_t(hip) * 17u + legs);
                const size_t n = 3 + rng.below(3);
                std::vector<TestLeg> t;
                std::vector<LegModel> models;
                for (size_t l = 0; l < legs; ++l) {
                    Rng leg_rng(rng.below(1u << 30));
                    t.push_back(makeLeg(leg_rng, hip, n));
                    // One shape per group: same hip kind and bone count, own lengths and limits.
                    models.push_back(t.back().model);
                }
                auto group = LegGroup::build(models);
                REQUIRE(group.ok());
                std::vector<vec3> batch_j, single_j;
                std::vector<LegState> batch_s, single_s;
                for (const TestLeg& leg : t) {
                    const std::vector<vec3> r = restJoints(leg);
                    batch_j.insert(batch_j.end(), r.begin(), r.end());
                    batch_s.push_back(leg.model.restState());
                }
                single_j = batch_j;
                single_s = batch_s;
                std::vector<LegGoal> goals(legs);
                std::vector<SolveResult> results(legs);
                for (int frame = 0; frame < 24; ++frame) {
                    for (size_t l = 0; l < legs; ++l)
                        goals[l] = t[l].goal(walk(t[l], 24)[size_t(frame)]);
                    solveLegs(*group, FabrikSettings{}, goals, batch_j, batch_s, results, general);
                    for (size_t l = 0; l < legs; ++l) {
                        std::span<vec3> sj(single_j.data() + l * (n + 1), n + 1);
                        const SolveResult r = solveLeg(t[l].model, FabrikSettings{}, goals[l], sj,
                                                       single_s[l], {}, general);
                        INFO("general " << general << " hip " << int(hip) << " legs " << legs
                                        << " frame " << frame << " leg " << l);
                        REQUIRE(results[l].status == r.status);
                        REQUIRE(results[l].error_m == Approx(r.error_m).margin(2e-5));
                        for (size_t k = 0; k <= n; ++k)
                            REQUIRE(glm::distance(batch_j[l * (n + 1) + k], sj[k]) < 1e-4f);
                    }
                    // The frames of all legs at once are each leg's own frames.
                    std::vector<quat> batch_f(legs * n), single_f(n);
                    REQUIRE(legFrames(*group, goals, batch_s, batch_j, batch_f));
                    for (size_t l = 0; l < legs; ++l) {
                        REQUIRE(legFrames(
                            t[l].model, goals[l].root_frame_ws, batch_s[l],
                            std::span<const vec3>(batch_j.data() + l * (n + 1), n + 1), single_f));
                        for (size_t k = 0; k < n; ++k) {
                            INFO("frames: hip " << int(hip) << " legs " << legs << " frame "
                                                << frame << " leg " << l << " bone " << k);
                            // q and -q are the same rotation.
                            REQUIRE(std::abs(glm::dot(batch_f[l * n + k], single_f[k])) >
                                    1.0f - 1e-5f);
                        }
                    }
                }
            }
        }
    SECTION("mismatched sizes and shapes are refused") {
        Rng rng(3);
        const TestLeg a = makeLeg(rng, Hip::kCone, 3);
        const TestLeg b = makeLeg(rng, Hip::kYaw, 3);
        REQUIRE(!LegGroup::build(std::vector<LegModel>{a.model, b.model}).ok());
        REQUIRE(!LegGroup::build(std::vector<LegModel>{}).ok());
        auto g = LegGroup::build(std::vector<LegModel>{a.model});
        REQUIRE(g.ok());
        std::vector<LegGoal> goals(2, a.goal(a.hip));
        std::vector<vec3> joints(7);
        std::vector<LegState> states(2);
        std::vector<SolveResult> results(2);
        solveLegs(*g, FabrikSettings{}, goals, joints, states, results);
        REQUIRE(results[0].status == SolveStatus::kInvalidInput);
        std::vector<quat> frames(6);
        REQUIRE_FALSE(legFrames(*g, goals, states, joints, frames));  // 7 joints for 2 legs
    }
}

TEST_CASE("solveLeg refuses bad goals and solves general legs", "[ik][leg]") {
    SECTION("NaN or infinite goals leave the leg untouched") {
        Rng rng(11);
        const TestLeg t = makeLeg(rng, Hip::kEllipticalTwist, 4);
        std::vector<vec3> j = restJoints(t);
        const std::vector<vec3> before = j;
        LegState state = t.model.restState();
        const float nan = std::numeric_limits<float>::quiet_NaN();
        const float inf = std::numeric_limits<float>::infinity();
        for (const vec3& bad : {vec3(nan, 0, 0), vec3(0, inf, 0)}) {
            REQUIRE(solveLeg(t.model, FabrikSettings{}, t.goal(bad), j, state).status ==
                    SolveStatus::kInvalidInput);
            LegGoal g = t.goal(t.hip);
            g.pole_ws = bad;
            REQUIRE(solveLeg(t.model, FabrikSettings{}, g, j, state).status ==
                    SolveStatus::kInvalidInput);
            REQUIRE(std::memcmp(j.data(), before.data(), j.size() * sizeof(vec3)) == 0);
        }
        std::vector<vec3> short_j(3);
        REQUIRE(solveLeg(t.model, FabrikSettings{}, t.goal(t.hip), short_j, state).status ==
                SolveStatus::kInvalidInput);
    }
    SECTION("a leg of another shape keeps its frames and its limits") {
        for (int seed = 0; seed < 30; ++seed) {
            Rng rng(uint64_t(seed) + 100);
            TestLeg t = makeLeg(rng, Hip::kCone, 4);
            t.constraints[2].axis_ps = glm::normalize(t.constraints[2].axis_ps + vec3(0.4f, 0, 0));
            t.constraints[2].ref_ps =
                glm::normalize(projectOnPlane(t.constraints[2].ref_ps, t.constraints[2].axis_ps));
            t.model = buildLegModel(t.desc()).value();
            std::vector<vec3> j = restJoints(t);
            std::vector<quat> frames(4), local(4);
            forwardKinematics(t.rest_local, t.lengths, t.root, j, frames);
            LegState state;
            REQUIRE(solveLeg(t.model, FabrikSettings{}, t.goal(j.back()), j, state).status ==
                    SolveStatus::kInvalidInput);  // frames are its state
            const SolveResult r = solveLeg(t.model, FabrikSettings{},
                                           t.goal(reachableTarget(rng, t)), j, state, frames);
            REQUIRE(r.status != SolveStatus::kInvalidInput);
            localRotations(frames, t.root, local);
            for (size_t i = 0; i < 4; ++i) REQUIRE(satisfies(t.constraints[i], local[i], 2e-3f));
        }
    }
}
