// Each stage of the frame called alone, on tables holding creatures set up by hand, over
// analytic grounds (frame.h). The whole frame is tested end to end in crowd_test.cpp and
// shipped_creatures_test.cpp; these pin each stage's own contract.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "frame.h"
#include "plausibility.h"
#include "shipped.h"
#include "tarsus/core/rng.h"
#include "tarsus/world/analytic_ground.h"
#include "tarsus/world/world.h"
#include "test_creatures.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {

// A crowd's tables and everything a stage needs, without the Crowd around them.
struct Bench {
    const world::GroundQuery& ground;
    CrowdSettings settings;
    CrowdTables tables;
    MetricsBlock metrics;
    uint64_t rays = 0;
    FrameScratch scratch;
    std::vector<std::shared_ptr<const CreatureModel>> models;

    explicit Bench(const world::GroundQuery& g) : ground(g) {}

    Creature& spawn(const CreatureDesc& desc, const GaitDesc& gait, const SpawnDesc& at,
                    uint64_t seed) {
        auto m = buildCreatureModel(desc);
        REQUIRE(m.ok());
        models.push_back(*m);
        Creature& c = tables.creatures.emplace_back();
        c.model = models.back();
        c.id = CreatureId(tables.creatures.size() - 1);
        c.seed = seed;
        tables.append(c);
        initCreature(c, tables.legs(c), gait, at, ground);
        return c;
    }
    StageContext context(float dt = 1.0f / 60.0f) {
        StageContext ctx;
        ctx.ground = &ground;
        ctx.settings = &settings;
        ctx.dt_s = dt;
        ctx.metrics = &metrics;
        ctx.rays = &rays;
        ctx.scratch = &scratch;
        return ctx;
    }
    std::vector<LegArrays> views;
    Block all() { return makeBlock(tables, 0, uint32_t(tables.creatures.size()), views); }
    void run(void (*stage)(const Block&, const StageContext&)) { stage(all(), context()); }
    /// Every stage in order (the whole frame), `frames` times.
    void frames(int frames) {
        for (int f = 0; f < frames; ++f)
            for (const Stage& s : kFrameStages) s.run(all(), context());
    }
};

SpawnDesc at(const vec3& p, float heading = 0.0f) { return SpawnDesc{p, heading, vec3(0, 1, 0)}; }

float boneLength(const LegArrays& L, const LegModel& l, size_t k) {
    return glm::length(L.joints_ws[l.joint_begin + k + 1] - L.joints_ws[l.joint_begin + k]);
}

}  // namespace

TEST_CASE("CrowdTables keeps each creature's rows through removals", "[locomotion][tables]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        const std::vector<CreatureDesc> kinds = test::allCreatures();
        const int n = 3 + int(rng.below(8));
        for (int k = 0; k < n; ++k)
            b.spawn(kinds[rng.below(uint32_t(kinds.size()))], GaitDesc{},
                    at(vec3(rng.uniform(-5, 5), 0, rng.uniform(-5, 5)), rng.uniform(-3, 3)),
                    seed * 100 + uint64_t(k));
        // Remember every survivor's joints, remove a few, pack, compare.
        std::vector<std::vector<vec3>> joints(static_cast<size_t>(n));
        for (const Creature& c : b.tables.creatures) {
            const LegArrays L = b.tables.legs(c);
            joints[c.id].assign(L.joints_ws, L.joints_ws + c.model->joint_count);
        }
        const int removals = 1 + int(rng.below(uint32_t(n - 1)));
        for (int r = 0; r < removals; ++r)
            b.tables.remove(rng.below(uint32_t(b.tables.creatures.size())));
        b.tables.compact();
        REQUIRE(b.tables.dead_legs == 0);
        size_t legs = 0;
        for (const Creature& c : b.tables.creatures) {
            const LegArrays L = b.tables.legs(c);
            for (uint32_t j = 0; j < c.model->joint_count; ++j)
                CHECK(L.joints_ws[j] == joints[c.id][j]);
            legs += c.legCount();
        }
        CHECK(b.tables.flags.size() == legs);
        CHECK(b.tables.creatures.size() == size_t(n - removals));
    }
}

TEST_CASE("lodProfile does less at every coarser level", "[locomotion][lod]") {
    const LodProfile& full = lodProfile(LodLevel::kFull);
    const LodProfile& reduced = lodProfile(LodLevel::kReduced);
    const LodProfile& coarse = lodProfile(LodLevel::kCoarse);
    const LodProfile& off = lodProfile(LodLevel::kOffscreen);
    auto candidates = [](const PlannerEffort& e) { return 1 + e.rings * e.sectors; };
    CHECK(candidates(full.planner) > candidates(reduced.planner));
    CHECK(candidates(reduced.planner) > candidates(coarse.planner));
    auto feelerRate = [](const LodProfile& p) { return float(p.feelers) / float(p.feeler_period); };
    CHECK(feelerRate(full) > feelerRate(reduced));
    CHECK(feelerRate(reduced) > feelerRate(coarse));
    CHECK(feelerRate(off) == 0.0f);
    CHECK(full.body_samples > coarse.body_samples);
    CHECK(off.body_ray_period > coarse.body_ray_period);
    CHECK(full.ground_contact);
    CHECK_FALSE(coarse.ground_contact);
    CHECK(coarse.solve_period > full.solve_period);
    CHECK(full.legs);
    CHECK_FALSE(off.legs);
}

TEST_CASE("stageController walks toward the goal within the gait's speed", "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0), rng.uniform(-3, 3)), seed);
        const vec3 goal(rng.uniform(-4, 4), 0, rng.uniform(2, 4));
        c.ctrl.goal_ws = goal;
        c.ctrl.mode = DriveMode::kGoal;
        const float top = 0.95f * c.gait.stride_m * c.gait.tempo_max_hz;
        const float d0 = glm::length(c.ctrl.root_ws - goal);
        for (int f = 0; f < 240; ++f) {
            b.run(stageController);
            CHECK(glm::length(c.ctrl.velocity_ws) <= top * 1.001f + 1e-6f);
        }
        CHECK(glm::length(c.ctrl.root_ws - goal) < d0);
    }
}

TEST_CASE("stageController keeps a body nudged past a cliff's edge from walking on into the void",
          "[locomotion][stages]") {
    // Ground level at 0 for x < 0, a 50 m drop at x = 0. Another stage (a pinned hip held
    // where it was) may carry the body a hair past the edge: a goal beyond it must not
    // take it farther, and a goal behind it brings it back.
    const world::AnalyticGround ground({vec2(-200, 0), vec2(0, 0), vec2(0, -50), vec2(200, -50)},
                                       vec3(0, 1, 0), vec3(1, 0, 0));
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(-0.3f, 0, 0), kPi / 2), seed);
        c.ctrl.mode = DriveMode::kGoal;
        c.ctrl.goal_ws = vec3(rng.uniform(2, 5), 0, rng.uniform(-1, 1));
        float x_max = -1.0f;
        for (int f = 0; f < 240; ++f) {
            if (f == 120) c.ctrl.root_ws.x = std::max(c.ctrl.root_ws.x, 0.0f) + 1e-4f;
            b.run(stageController);
            if (f >= 120) x_max = std::max(x_max, c.ctrl.root_ws.x);
        }
        INFO("seed " << seed);
        CHECK(x_max <= 2e-4f);
        c.ctrl.goal_ws = vec3(-2.0f, 0, 0);
        for (int f = 0; f < 120; ++f) b.run(stageController);
        CHECK(c.ctrl.root_ws.x < 0.0f);
    }
}

TEST_CASE("stageGait touches down on the chosen point and asks out-of-reach legs to lift",
          "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0)), seed);
        const LegArrays L = b.tables.legs(c);
        const size_t swing = rng.below(uint32_t(c.legCount()));
        const vec3 target = L.planted_ws[swing] + vec3(rng.uniform(-0.02f, 0.02f), 0, 0.03f);
        L.curve[swing] = makeSwingCurve(L.planted_ws[swing], target, vec3(0, 1, 0), 0.02f, vec3(0));
        L.flags[swing] |= kLegSwing;
        L.swing_progress[swing] = 0.999f;
        L.swing_cycles[swing] = 0.3f;
        size_t far = (swing + 1) % c.legCount();
        L.planted_ws[far] =
            hipOf(c.model->legs[far], L) + vec3(0, 0, 2.0f * c.model->legs[far].reach_m);
        b.run(stageGait);
        CHECK_FALSE(L.flags[swing] & kLegSwing);
        CHECK(L.planted_ws[swing] == target);
        CHECK(L.stance_cycles[swing] == 0.0f);
        CHECK((L.flags[far] & (kLegWantsLift | kLegUrgentLift)) ==
              (kLegWantsLift | kLegUrgentLift));
    }
}

TEST_CASE("stageSupport keeps a tripod down and grants urgent lifts", "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::insect(), GaitDesc{}, at(vec3(0)), seed);
        REQUIRE(c.legCount() == 6);
        c.walking = true;
        const LegArrays L = b.tables.legs(c);
        // Every leg wants to lift: at most three may (a tripod stays down).
        for (size_t i = 0; i < 6; ++i) L.flags[i] |= kLegWantsLift;
        b.run(stageSupport);
        int lifted = 0;
        for (size_t i = 0; i < 6; ++i) lifted += (L.flags[i] & kLegLiftRequest) ? 1 : 0;
        CHECK(lifted <= 3);
        CHECK(lifted >= 1);
        // An urgent lift is granted whatever the support.
        for (size_t i = 0; i < 6; ++i) L.flags[i] &= ~(kLegLiftRequest | kLegWantsLift | kLegHeld);
        for (size_t i = 0; i < 3; ++i) L.flags[i] |= kLegSwing;
        const size_t urgent = 3 + rng.below(3);
        L.flags[urgent] |= kLegWantsLift | kLegUrgentLift;
        b.run(stageSupport);
        CHECK(L.flags[urgent] & kLegLiftRequest);
    }
}

TEST_CASE("stagePlanner starts a swing onto the ground within reach", "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0), rng.uniform(-3, 3)), seed);
        const LegArrays L = b.tables.legs(c);
        const size_t i = rng.below(uint32_t(c.legCount()));
        L.flags[i] |= kLegLiftRequest;
        L.swing_cycles[i] = 0.35f;
        b.run(stagePlanner);
        REQUIRE(L.flags[i] & kLegSwing);
        CHECK_FALSE(L.flags[i] & kLegLiftRequest);
        const vec3 t = L.curve[i].target_ws;
        CHECK(std::abs(t.y) < 1e-4f);
        CHECK(glm::length(t - hipOf(c.model->legs[i], L)) <= c.model->legs[i].reach_m);
        CHECK(b.rays > 0);
    }
}

TEST_CASE("stageSwing sets every leg's IK target", "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0)), seed);
        const LegArrays L = b.tables.legs(c);
        const size_t i = rng.below(uint32_t(c.legCount()));
        L.curve[i] = makeSwingCurve(L.planted_ws[i], L.planted_ws[i] + vec3(0, 0, 0.04f),
                                    vec3(0, 1, 0), 0.02f, vec3(0));
        L.target_geom[i] = world::kNoGeometry;  // held up: nothing to re-check
        L.flags[i] |= kLegSwing;
        L.swing_progress[i] = rng.uniform(0.1f, 0.9f);
        L.swing_cycles[i] = 0.35f;
        b.run(stageSwing);
        for (size_t k = 0; k < c.legCount(); ++k) {
            const vec3 want =
                k == i ? L.curve[k].at(smoothstep01(L.swing_progress[k])) : L.planted_ws[k];
            CHECK(glm::length(L.ik_target_ws[k] - want) < 1e-6f);
        }
    }
}

TEST_CASE("stagePelvis settles the body at its standing height", "[locomotion][stages]") {
    for (float h : {0.0f, 0.3f, -0.2f}) {
        const world::AnalyticGround ground = world::AnalyticGround::plane(vec3(0, 1, 0), h);
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0, h, 0)), 3);
        c.pelvis.height_m += 0.05f;  // start too high
        for (int f = 0; f < 240; ++f) b.run(stagePelvis);
        const float stand = c.model->desc.body.standing_height_m;
        const LegArrays L = b.tables.legs(c);
        CHECK(std::abs(L.body[0].position_ws.y - (h + stand)) < 0.1f * stand);
    }
}

TEST_CASE("stageLegs and stageRecovery put feet on their targets with exact bones",
          "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::allCreatures()[seed % test::allCreatures().size()], GaitDesc{},
                              at(vec3(0)), seed);
        const LegArrays L = b.tables.legs(c);
        const CreatureModel& m = *c.model;
        // Targets moved a little from the planted feet, within reach.
        for (size_t i = 0; i < c.legCount(); ++i) {
            const vec3 hip = hipOf(m.legs[i], L);
            vec3 t = L.planted_ws[i] +
                     vec3(rng.uniform(-1, 1), 0, rng.uniform(-1, 1)) * (0.1f * m.legs[i].reach_m);
            if (glm::length(t - hip) > 0.9f * m.legs[i].reach_m)
                t = hip + (t - hip) * (0.9f * m.legs[i].reach_m / glm::length(t - hip));
            L.ik_target_ws[i] = t;
        }
        b.run(stageLegs);
        b.run(stageRecovery);
        for (size_t i = 0; i < c.legCount(); ++i) {
            const LegModel& l = m.legs[i];
            CHECK(L.flags[i] & kLegSolveDue);
            CHECK(glm::length(L.joints_ws[l.joint_begin + l.bone_count] - L.ik_target_ws[i]) <
                  1e-3f * l.reach_m);
            for (size_t k = 0; k < l.bone_count; ++k)
                CHECK(std::abs(boneLength(L, l, k) - m.lengths_m[l.bone_begin + k]) <
                      1e-4f * l.reach_m);
        }
    }
}

TEST_CASE(
    "stageLegs solves a creature of one leg shape eight at a time, as the leg solver "
    "solves each leg",
    "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    int batched = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::allCreatures()[seed % test::allCreatures().size()], GaitDesc{},
                              at(vec3(0)), seed);
        const LegArrays L = b.tables.legs(c);
        const CreatureModel& m = *c.model;
        if (!m.leg_group) continue;
        ++batched;
        // Targets anywhere around the planted feet, some beyond what the limits allow, with
        // the body turned and moved: the batch must match the one-leg solve everywhere.
        for (size_t i = 0; i < c.legCount(); ++i) {
            const vec3 hip = hipOf(m.legs[i], L);
            vec3 t = L.planted_ws[i] +
                     vec3(rng.uniform(-1, 1), rng.uniform(-0.5f, 0.5f), rng.uniform(-1, 1)) *
                         (0.4f * m.legs[i].reach_m);
            if (glm::length(t - hip) > 1.1f * m.legs[i].reach_m)
                t = hip + (t - hip) * (1.1f * m.legs[i].reach_m / glm::length(t - hip));
            L.ik_target_ws[i] = t;
        }
        L.body[0].position_ws += vec3(rng.uniform(-0.01f, 0.01f), 0.0f, rng.uniform(-0.01f, 0.01f));
        // The expected poses: each leg alone, from the same warm start moved with its hip.
        std::vector<std::vector<vec3>> joints(c.legCount());
        std::vector<std::vector<quat>> frames(c.legCount());
        std::vector<ik::SolveResult> expected(c.legCount());
        const ik::FabrikSettings fs = legFabrikSettings(c, b.settings);
        for (size_t i = 0; i < c.legCount(); ++i) {
            const LegModel& l = m.legs[i];
            const ik::ChainView ch = legChain(c, L, i);
            joints[i].assign(ch.joints_ws.begin(), ch.joints_ws.end());
            frames[i].resize(l.bone_count);
            ik::LegState state = L.bend[i];
            const ik::LegGoal goal{hipOf(l, L), ch.root_frame_ws, L.ik_target_ws[i], ch.pole_ws};
            expected[i] = ik::solveLeg(m.ik_legs[i], fs, goal, joints[i], state, frames[i], false);
        }
        b.run(stageLegs);
        for (size_t i = 0; i < c.legCount(); ++i) {
            const LegModel& l = m.legs[i];
            INFO("seed " << seed << " leg " << i);
            CHECK(L.flags[i] & kLegSolveDue);
            CHECK(bool(L.flags[i] & kLegReached) ==
                  (expected[i].status == ik::SolveStatus::kReached));
            CHECK(L.solve_error_m[i] == Approx(expected[i].error_m).margin(1e-5));
            for (size_t k = 0; k <= l.bone_count; ++k)
                CHECK(glm::distance(L.joints_ws[l.joint_begin + k], joints[i][k]) <
                      1e-4f * l.reach_m);
            // The frames follow the new joints (recovered after the batch).
            for (size_t k = 0; k < l.bone_count; ++k)
                CHECK(std::abs(glm::dot(L.frames_ws[l.bone_begin + k], frames[i][k])) > 0.9999f);
        }
    }
    CHECK(batched >= 10);
}

TEST_CASE("stageRecovery keeps a constrained pose a hair off its target, within the limits",
          "[locomotion][stages]") {
    // The limits win over precision: a pose the limits hold within two solve tolerances of
    // its target is kept as solved; only one farther off runs the unconstrained rung.
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    int kept = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0)), seed);
        const LegArrays L = b.tables.legs(c);
        const CreatureModel& m = *c.model;
        for (size_t i = 0; i < c.legCount(); ++i) L.ik_target_ws[i] = L.planted_ws[i];
        b.run(stageLegs);
        std::vector<std::vector<vec3>> before(c.legCount());
        std::vector<float> error(c.legCount());
        int expected_fallbacks = 0;
        const float tol = legFabrikSettings(c, b.settings).tolerance_m;
        for (size_t i = 0; i < c.legCount(); ++i) {
            const LegModel& l = m.legs[i];
            // As if the limits had held the foot this far off.
            L.flags[i] = (L.flags[i] | kLegSolveDue | kLegTriedLimits) & ~(kLegReached | kLegSwing);
            error[i] = L.solve_error_m[i] = rng.uniform(0.1f, 4.0f) * tol;
            if (error[i] > 2.0f * tol) ++expected_fallbacks;
            before[i].assign(L.joints_ws + l.joint_begin,
                             L.joints_ws + l.joint_begin + l.bone_count + 1);
        }
        b.metrics = MetricsBlock{};
        b.run(stageRecovery);
        CHECK(int(b.metrics.recovery[size_t(Rung::kFreeFallback)]) == expected_fallbacks);
        // The unconstrained solve from a warm pose 2 to 4 tolerances off gets closer: kept.
        CHECK(b.metrics.recovery_wins[size_t(Rung::kFreeFallback)] ==
              b.metrics.recovery[size_t(Rung::kFreeFallback)]);
        for (size_t i = 0; i < c.legCount(); ++i) {
            if (error[i] > 2.0f * tol) continue;
            ++kept;
            const LegModel& l = m.legs[i];
            for (size_t k = 0; k <= l.bone_count; ++k)
                CHECK(L.joints_ws[l.joint_begin + k] == before[i][k]);
            CHECK(L.solve_error_m[i] == error[i]);
            CHECK(!(L.flags[i] & kLegReached));
        }
    }
    CHECK(kept > 40);
}

namespace {

// The largest joint-limit excess of one leg's pose in the tables. unit: radian
float legExcess(const CreatureModel& m, const LegArrays& L, size_t i) {
    const LegModel& l = m.legs[i];
    std::vector<plaus::LimitCheck> checks;
    for (size_t k = 0; k < l.bone_count; ++k)
        checks.push_back(plaus::makeLimitCheck(m.constraints[l.bone_begin + k], 0.0f));
    std::vector<plaus::JointExcess> e(l.bone_count);
    plaus::legJointExcess(std::span<const vec3>(L.joints_ws + l.joint_begin, l.bone_count + 1),
                          std::span<const quat>(L.frames_ws + l.bone_begin, l.bone_count),
                          L.body[l.body_segment].orientation_ws * l.leg_frame_bs, checks, e);
    float worst = 0.0f;
    for (const plaus::JointExcess& x : e) worst = std::max({worst, x.swing_rad, x.twist_rad});
    return worst;
}

}  // namespace

TEST_CASE("stageRecovery tries the limits again from the rest pose before it gives them up",
          "[locomotion][stages]") {
    // A leg folded the wrong way (knees under the hip-foot line, outside their hinges) whose
    // constrained solve stalled there: the target is reachable within the limits, so the
    // ladder's solve from the rest pose reaches it within them and the limits are kept.
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    int legs = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        const CreatureDesc d = seed % 2 ? test::spider() : test::loadShipped("harvestman").creature;
        Creature& c = b.spawn(d, GaitDesc{}, at(vec3(0)), seed);
        const LegArrays L = b.tables.legs(c);
        const CreatureModel& m = *c.model;
        const float tol = legFabrikSettings(c, b.settings).tolerance_m;
        for (size_t i = 0; i < c.legCount(); ++i) L.ik_target_ws[i] = L.planted_ws[i];
        b.run(stageLegs);
        for (size_t i = 0; i < c.legCount(); ++i) {
            const LegModel& l = m.legs[i];
            const vec3 hip = L.joints_ws[l.joint_begin];
            const vec3 foot = L.joints_ws[l.joint_begin + l.bone_count];
            const vec3 up = c.ctrl.up_ws;
            // Mirror the interior joints below the hip-foot line, lengths kept.
            for (size_t k = 1; k < l.bone_count; ++k) {
                vec3& j = L.joints_ws[l.joint_begin + k];
                const vec3 along = glm::normalize(foot - hip);
                const vec3 rel = j - hip;
                const vec3 off = rel - along * glm::dot(rel, along);
                j -= 2.0f * up * glm::dot(off, up) * rng.uniform(0.9f, 1.0f);
            }
            L.flags[i] = (L.flags[i] | kLegSolveDue | kLegTriedLimits) & ~(kLegReached | kLegSwing);
            L.solve_error_m[i] = rng.uniform(5.0f, 50.0f) * tol;
        }
        b.metrics = MetricsBlock{};
        b.run(stageRecovery);
        CHECK(b.metrics.recovery[size_t(Rung::kColdRestart)] == c.legCount());
        CHECK(b.metrics.recovery_wins[size_t(Rung::kColdRestart)] == c.legCount());
        CHECK(b.metrics.recovery[size_t(Rung::kFreeFallback)] == 0);
        CHECK(b.metrics.recovery_wins[size_t(Rung::kFreeFallback)] == 0);
        for (size_t i = 0; i < c.legCount(); ++i) {
            const LegModel& l = m.legs[i];
            INFO("seed " << seed << " leg " << i);
            CHECK(glm::distance(L.joints_ws[l.joint_begin + l.bone_count], L.ik_target_ws[i]) <
                  2.0f * tol);
            CHECK(glm::degrees(legExcess(m, L, i)) < 0.5f);
            ++legs;
        }
    }
    CHECK(legs >= 160);
}

TEST_CASE("stageGroundContact lifts a knee out of the ground", "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0)), seed);
        const LegArrays L = b.tables.legs(c);
        const CreatureModel& m = *c.model;
        const size_t i = rng.below(uint32_t(c.legCount()));
        const LegModel& l = m.legs[i];
        // Fold the leg so that its second joint is under the ground, foot still on target.
        L.ik_target_ws[i] = L.planted_ws[i];
        vec3& knee = L.joints_ws[l.joint_begin + 2];
        knee.y = -0.3f * m.lengths_m[l.bone_begin + 1];
        L.flags[i] |= kLegSolveDue | kLegReached;
        L.flags[i] &= ~kLegSwing;
        b.run(stageGroundContact);
        for (size_t k = 1; k < l.bone_count; ++k)
            CHECK(L.joints_ws[l.joint_begin + k].y > -0.01f * l.reach_m);
        CHECK(b.metrics.recovery[size_t(Rung::kLiftOver)] >= 1);
        // Over a plane the first push clears the knee with the foot on target: lift_over's
        // own pose is kept, and no later rung runs or wins.
        CHECK(b.metrics.recovery_wins[size_t(Rung::kLiftOver)] >= 1);
        CHECK(b.metrics.recovery_wins[size_t(Rung::kLiftOver)] <=
              b.metrics.recovery[size_t(Rung::kLiftOver)]);
        CHECK(b.metrics.recovery[size_t(Rung::kBlocked)] == 0);
        CHECK(b.metrics.recovery_wins[size_t(Rung::kBlocked)] == 0);
    }
}

namespace {
// A spider standing at rest on `b`'s ground, every leg planted on its target and due to
// be solved, after one ground contact stage (every joint probed once).
// A leg of `c` and one of its interior joints, at random: leg i, joint k of it, row j.
struct InteriorJoint {
    size_t i, k;
    uint32_t j;
};
InteriorJoint anyInteriorJoint(const Creature& c, Rng& rng) {
    const size_t i = rng.below(uint32_t(c.legCount()));
    const LegModel& l = c.model->legs[i];
    const size_t k = 1 + rng.below(uint32_t(l.bone_count - 1));
    return {i, k, l.joint_begin + uint32_t(k)};
}

Creature& plantedAndProbed(Bench& b, uint64_t seed) {
    Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0)), seed);
    const LegArrays L = b.tables.legs(c);
    for (size_t i = 0; i < c.legCount(); ++i) {
        L.ik_target_ws[i] = L.planted_ws[i];
        L.flags[i] = (L.flags[i] | kLegSolveDue | kLegReached) & ~kLegSwing;
    }
    b.run(stageGroundContact);
    return c;
}
}  // namespace

TEST_CASE("stageGroundContact probes only the joints their last probe no longer vouches for",
          "[locomotion][stages]") {
    // A leg cleared by its last lift: each interior joint is probed again only once it has
    // moved by more than half its clearance then (or the LOD's travel cap), one ray a
    // joint. A joint that moved into the ground that way is found and lifted out.
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    int probed_alone = 0, lifted = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = plantedAndProbed(b, seed);
        const LegArrays L = b.tables.legs(c);
        const CreatureModel& m = *c.model;
        size_t interior = 0;
        for (size_t i = 0; i < c.legCount(); ++i) {
            INFO("seed " << seed << " leg " << i);
            REQUIRE(L.flags[i] & kLegGroundKnown);
            interior += m.legs[i].bone_count - 1;
        }
        CHECK(b.rays >= interior);  // every joint probed once at first
        // Nothing moved: no joint is probed.
        b.rays = 0;
        b.run(stageGroundContact);
        CHECK(b.rays == 0);
        // One interior joint of one leg moved past its allowance, sideways, staying above
        // the ground: that joint alone is probed.
        const auto [i, k, j] = anyInteriorJoint(c, rng);
        const LegModel& l = m.legs[i];
        const float clear = L.probe_clear_m[j];
        REQUIRE(clear > 0.0f);
        const float allowed =
            std::min(0.5f * clear, lodProfile(c.lod).ground_probe_travel * l.reach_m);
        // Within its allowance (sideways, over the plane): no probe.
        const vec3 from = L.joints_ws[j];
        L.joints_ws[j] = from + vec3(0.8f * allowed, 0.0f, 0.0f);
        b.rays = 0;
        b.run(stageGroundContact);
        CHECK(b.rays == 0);
        // Past it: that joint alone is probed.
        L.joints_ws[j] = from + vec3(1.2f * allowed, 0.0f, 0.0f);
        b.rays = 0;
        b.run(stageGroundContact);
        CHECK(b.rays == 1);
        CHECK(L.probe_ws[j] == L.joints_ws[j]);
        CHECK(int(L.probe_age[j]) == 0);
        ++probed_alone;
        // The same joint pushed under the ground: probed, found and lifted out.
        L.joints_ws[j].y = -0.2f * m.lengths_m[l.bone_begin + k - 1];
        b.rays = 0;
        b.run(stageGroundContact);
        CHECK(b.rays >= 1);
        for (size_t q = 1; q < l.bone_count; ++q)
            CHECK(L.joints_ws[l.joint_begin + q].y > -0.01f * l.reach_m);
        ++lifted;
    }
    CHECK(probed_alone == 20);
    CHECK(lifted == 20);
}

TEST_CASE(
    "stageGroundContact vouches without a ray for a joint with no surface within its "
    "travel cap",
    "[locomotion][stages]") {
    // A joint that needs a probe but has nothing within the LOD's travel cap of it in any
    // direction (the ground's broad phase says so) is vouched for as a probe would: clear
    // by the cap, from where it is now. Near the ground, or beside a wall, it is probed.
    auto w = test::flatWorld(8.0f);
    world::ObstacleDesc wall;
    wall.half_extents_m = vec3(0.05f, 0.5f, 0.5f);
    wall.pose_ws = glm::translate(mat4(1.0f), vec3(2.0f, 0.5f, 0.0f));
    REQUIRE(w->addObstacle(wall).ok());
    w->commit();
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        CAPTURE(seed);
        Rng rng(seed);
        Bench b(*w);
        Creature& c = plantedAndProbed(b, seed);
        const LegArrays L = b.tables.legs(c);
        const auto [i, k, j] = anyInteriorJoint(c, rng);
        const LegModel& l = c.model->legs[i];
        REQUIRE(L.flags[i] & kLegGroundKnown);
        const float cap = lodProfile(c.lod).ground_probe_travel * l.reach_m;
        const vec3 from = L.joints_ws[j];
        // High above the flat ground, past its allowance: no ray, vouched for by the cap.
        const vec3 high(from.x, std::max(from.y + 1.2f * cap, 1.5f * cap + 0.01f), from.z);
        L.joints_ws[j] = high;
        b.rays = 0;
        b.run(stageGroundContact);
        CHECK(b.rays == 0);
        CHECK(L.probe_ws[j] == high);
        CHECK(L.probe_clear_m[j] == cap);
        CHECK(int(L.probe_age[j]) <= 1);  // vouched before the frame's ages advance
        // Down to within the cap of the ground (past the new allowance): probed.
        L.joints_ws[j] = vec3(high.x, 0.5f * cap, high.z);
        b.rays = 0;
        b.run(stageGroundContact);
        CHECK(b.rays == 1);
        // High again, but beside the wall: probed.
        L.joints_ws[j] = vec3(1.95f - 0.5f * cap, 1.5f * cap + 0.01f, 0.0f);
        b.rays = 0;
        b.run(stageGroundContact);
        CHECK(b.rays == 1);
    }
}

TEST_CASE("stageGroundContact probes a joint near where a plan met relief at its margin",
          "[locomotion][stages]") {
    // Near relief (the box where a plan of any of the creature's legs met it), a joint is
    // probed again once it moves by its margin over the ground (at most 5.2 % of its leg's
    // reach), not by half its clearance: a wall beside it is met while it is shallow. Relief
    // met a leg's reach away from the joint leaves it its usual allowance.
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    int near_probed = 0, far_skipped = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = plantedAndProbed(b, seed);
        const LegArrays L = b.tables.legs(c);
        const CreatureModel& m = *c.model;
        const auto [i, k, j] = anyInteriorJoint(c, rng);
        const LegModel& l = m.legs[i];
        const float allowed =
            std::min(0.5f * L.probe_clear_m[j], lodProfile(c.lod).ground_probe_travel * l.reach_m);
        // A move past any margin and within the allowance (sideways, over the plane).
        const float move = 0.8f * allowed;
        if (!(move > 0.06f * l.reach_m)) continue;
        const vec3 from = L.joints_ws[j];
        const size_t other = (i + 1 + rng.below(uint32_t(c.legCount() - 1))) % c.legCount();
        // Relief a leg's reach and more away from every joint of the creature.
        const vec3 far = from + vec3(0.0f, 0.0f, 4.0f * m.leg_span_m + 2.0f * l.reach_m);
        L.relief[other] = ReliefBox{far, far + vec3(0.01f)};
        L.joints_ws[j] = from + vec3(move, 0.0f, 0.0f);
        b.rays = 0;
        b.run(stageGroundContact);
        CHECK(b.rays == 0);
        far_skipped += b.rays == 0;
        // Relief met (by another leg's plan) right where the joint moved: probed.
        L.joints_ws[j] = from;
        b.rays = 0;
        b.run(stageGroundContact);
        REQUIRE(b.rays == 0);
        L.relief[other] = ReliefBox{from - vec3(0.005f), from + vec3(0.005f)};
        L.joints_ws[j] = from + vec3(move, 0.0f, 0.0f);
        b.run(stageGroundContact);
        CHECK(b.rays == 1);
        near_probed += b.rays == 1;
    }
    CHECK(near_probed >= 10);
    CHECK(far_skipped == near_probed);
}

TEST_CASE("stageMetrics measures every leg after its final pose", "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    Bench b(ground);
    Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0)), 5);
    b.frames(8);
    CHECK(b.metrics.any_ik);
    CHECK(b.metrics.slide_count > 0);
    // A planted foot moved off its joint by 2 mm is measured as 2 mm of slide.
    const LegArrays L = b.tables.legs(c);
    size_t i = 0;
    while (i + 1 < c.legCount() && (L.flags[i] & kLegSwing)) ++i;
    REQUIRE_FALSE(L.flags[i] & kLegSwing);
    L.planted_ws[i] += vec3(0.002f, 0, 0);
    MetricsBlock before = b.metrics;
    b.run(stageMetrics);
    CHECK(b.metrics.slide_max_nm >= 1'999'000);
    CHECK(before.slide_max_nm < 1'000'000);
}

TEST_CASE("The frame's stages in order keep a spider walking", "[locomotion][stages]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (uint64_t seed = 1; seed <= 4; ++seed) {
        Bench b(ground);
        Creature& c = b.spawn(test::spider(), GaitDesc{}, at(vec3(0)), seed);
        c.ctrl.goal_ws = vec3(0, 0, 2);
        c.ctrl.mode = DriveMode::kGoal;
        b.frames(360);
        CHECK(c.steps > 8);
        CHECK(c.ctrl.root_ws.z > 0.5f);
        CHECK(b.metrics.slide_max_nm < 100'000);  // 0.1 mm
    }
}

TEST_CASE("Shipped creatures' legs take the leg solver", "[locomotion][model]") {
    for (const char* name :
         {"spider", "ant", "beetle", "crab", "centipede", "harvestman", "robot5", "mite"}) {
        const test::Shipped sc = test::loadShipped(name);
        auto m = buildCreatureModel(sc.creature);
        REQUIRE(m.ok());
        for (size_t i = 0; i < (*m)->ik_legs.size(); ++i) {
            INFO(name << " leg " << i << ": " << ik::toString((*m)->ik_legs[i].shape()));
            CHECK((*m)->ik_legs[i].isPlanar());
        }
    }
}

TEST_CASE("predictSegment foresees where every segment's hips will be", "[locomotion][stages]") {
    // Segments behind the head follow its path, facing the segment ahead: their hips are
    // not where the body's velocity would carry them. Over turning walks of a centipede,
    // the body is moved as the controller predicts (predictPose) 1 and 6 frames ahead,
    // and each hip is compared with where predictSegment put it, and with the velocity's
    // guess.
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    const test::Shipped sh = test::loadShipped("centipede");
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        Rng rng(seed);
        Bench b(ground);
        Creature& c = b.spawn(sh.creature, sh.gait, at(vec3(0), rng.uniform(-3, 3)), seed);
        c.ctrl.mode = DriveMode::kGoal;
        c.ctrl.goal_ws = vec3(rng.uniform(-4, 4), 0, rng.uniform(2, 4));
        const LegArrays L = b.tables.legs(c);
        const size_t n = c.legCount();
        double err_max = 0, err_sum = 0, guess_sum = 0;
        b.frames(60);
        for (int k = 0; k < 12; ++k) {
            b.frames(15);
            const int ahead = k % 2 == 0 ? 1 : 6;
            const float t = float(ahead) / 60.0f;
            std::vector<vec3> predicted(n), guessed(n);
            for (size_t i = 0; i < n; ++i) {
                const LegModel& l = c.model->legs[i];
                predicted[i] = hipAhead(c, L, l, t);
                guessed[i] = hipOf(l, L) + c.ctrl.velocity_ws * t;
            }
            // The body moved as predicted, in one step or frame by frame.
            for (int f = 0; f < ahead; ++f) {
                const PredictedPose p = predictPose(c.ctrl, 1.0f / 60.0f);
                const quat turn = glm::angleAxis(p.heading_rad - c.ctrl.heading_rad, c.ctrl.up_ws);
                c.ctrl.root_ws = p.root_ws;
                c.ctrl.heading_rad = p.heading_rad;
                updateBody(c, L, glm::normalize(turn * L.body[0].orientation_ws));
            }
            for (size_t i = 0; i < n; ++i) {
                const LegModel& l = c.model->legs[i];
                const vec3 hip = hipOf(l, L);
                const double e = glm::length(predicted[i] - hip) / l.reach_m;
                err_max = std::max(err_max, e);
                err_sum += e;
                guess_sum += glm::length(guessed[i] - hip) / l.reach_m;
            }
        }
        INFO("seed " << seed << ": prediction error mean " << err_sum / double(12 * n) << ", max "
                     << err_max << " reaches; velocity's guess mean "
                     << guess_sum / double(12 * n));
        CHECK(err_max < 1e-4);
        CHECK(err_sum < 0.25 * guess_sum);
    }
}

TEST_CASE("legChain's root frame and pole follow the body at every level of detail",
          "[locomotion][stages][lod]") {
    // The stages read each leg's chain root frame and bend pole from the tables, derived
    // when the body moves: after every frame, and whatever level of detail a creature
    // passed through (offscreen creatures skip the derivation and get it back on waking),
    // they must be what the body's transform gives now.
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (const char* name : {"spider", "centipede", "crab"}) {
        const test::Shipped sh = test::loadShipped(name);
        for (uint64_t seed = 1; seed <= 4; ++seed) {
            Rng rng(seed * 31 + 7);
            Bench b(ground);
            Creature& c = b.spawn(sh.creature, sh.gait, at(vec3(0), rng.uniform(-3, 3)), seed);
            c.ctrl.mode = DriveMode::kGoal;
            c.ctrl.goal_ws = vec3(rng.uniform(-3, 3), 0, rng.uniform(1, 3));
            const LegArrays L = b.tables.legs(c);
            size_t checked = 0;
            for (int round = 0; round < 12; ++round) {
                const auto level = LodLevel(rng.below(4));
                setCreatureLod(c, L, level, ground);
                const int frames = 1 + int(rng.below(20));
                for (int f = 0; f < frames; ++f) {
                    b.frames(1);
                    if (!lodProfile(c.lod).legs) continue;
                    for (size_t i = 0; i < c.legCount(); ++i) {
                        const LegModel& l = c.model->legs[i];
                        const BodyTransform& t = L.body[l.body_segment];
                        const ik::ChainView ch = legChain(c, L, i);
                        INFO(name << " seed " << seed << " level " << lodName(c.lod) << " leg "
                                  << i);
                        REQUIRE(ch.root_frame_ws ==
                                glm::normalize(t.orientation_ws * l.leg_frame_bs));
                        REQUIRE(ch.pole_ws == bodyPoint(t, l.hip_bs + l.bend_hint_bs * l.reach_m));
                        ++checked;
                    }
                }
            }
            CHECK(checked > 0);
        }
    }
}
