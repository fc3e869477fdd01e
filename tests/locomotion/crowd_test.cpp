#include "tarsus/locomotion/crowd.h"

#include <catch2/catch.hpp>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "frame.h"
#include "tarsus/core/rng.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/world/analytic_ground.h"
#include "test_creatures.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {

constexpr float kDt = 1.0f / 60.0f;

float planarDistance(const vec3& a, const vec3& b, const vec3& up) {
    return glm::length(projectOnPlane(a - b, up));
}

void checkQuality(const Metrics& m, bool expect_steps = true) {
    INFO("slide max " << m.stance_slide_mm_max << " mean " << m.stance_slide_mm_mean << " pen "
                      << m.penetration_mm_max << " ik p99 " << m.ik_error_mm_p99 << " max "
                      << m.ik_error_mm_max << " over " << m.overextension_count << " failures "
                      << m.footstep_failures << " steps " << m.steps_taken);
    CHECK(m.stance_slide_mm_max <= 0.1);
    CHECK(m.penetration_mm_max <= 5.0);
    CHECK(m.ik_error_mm_p99 <= 1.0);
    CHECK(m.nan_count == 0);
    if (expect_steps) CHECK(m.steps_taken > 0);
}

// Per-leg observations over a run.
struct Watch {
    std::vector<uint64_t> touchdowns;
    std::vector<bool> was_swing;
    std::vector<float> last_touchdown_s;
    float min_stance_s = 1e9f;
    int min_stance_legs = 1 << 30;
    void reset(size_t legs) {
        touchdowns.assign(legs, 0);
        was_swing.assign(legs, false);
        last_touchdown_s.assign(legs, -1.0f);
    }
    void observe(const PoseView& p, float t_s) {
        int stance = 0;
        for (size_t i = 0; i < p.leg_count; ++i) {
            const bool swing = !p.leg(i).in_stance;
            stance += swing ? 0 : 1;
            if (was_swing[i] && !swing) {
                ++touchdowns[i];
                last_touchdown_s[i] = t_s;
            }
            if (!was_swing[i] && swing && last_touchdown_s[i] >= 0.0f)
                min_stance_s = std::min(min_stance_s, t_s - last_touchdown_s[i]);
            was_swing[i] = swing;
        }
        min_stance_legs = std::min(min_stance_legs, stance);
    }
    uint64_t minTouchdowns() const {
        return *std::min_element(touchdowns.begin(), touchdowns.end());
    }
};

// Walks one creature to a goal; returns the final planar distance to it.
float walk(Crowd& crowd, CreatureId id, const vec3& goal, float seconds, Watch* watch,
           const vec3& up = vec3(0, 1, 0)) {
    crowd.setGoal(id, goal);
    if (watch) watch->reset(crowd.pose(id).leg_count);
    for (int f = 0; f < int(seconds / kDt); ++f) {
        crowd.step(kDt);
        if (watch) watch->observe(crowd.pose(id), float(f) * kDt);
    }
    return planarDistance(crowd.position(id), goal, up);
}

SpawnDesc at(const vec3& p, float heading = 0.0f, const vec3& up = vec3(0, 1, 0)) {
    return SpawnDesc{p, heading, up};
}

}  // namespace

TEST_CASE("Crowd walks every creature on flat ground", "[locomotion][crowd]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (const CreatureDesc& c : test::allCreatures()) {
        for (int seed = 0; seed < 2; ++seed) {
            SECTION(c.name + " seed " + std::to_string(seed)) {
                Rng rng(uint64_t(21 + 1000 * seed + c.legs.size()));
                CrowdSettings s;
                s.seed = rng.nextU64();
                Crowd crowd(ground, s);
                const GaitDesc g = c.legs.size() > 8 ? test::gait(GaitPattern::kMetachronal)
                                                     : test::gait(GaitPattern::kTripod);
                auto id = crowd.spawn(c, g, at(vec3(0), rng.uniform(-kPi, kPi)));
                REQUIRE(id.ok());
                const float a = rng.uniform(-kPi, kPi);
                const vec3 goal(2.0f * std::cos(a), 0.0f, 2.0f * std::sin(a));
                Watch w;
                const float d = walk(crowd, *id, goal, 16.0f, &w);
                CHECK(d < 0.25f);
                checkQuality(crowd.metrics());
                CHECK(w.minTouchdowns() >= 2);
                if (c.legs.size() >= 6) CHECK(w.min_stance_legs >= 3);
            }
        }
    }
}

TEST_CASE("Crowd reaches a goal 20 m away with every leg stepping", "[locomotion][crowd]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (const CreatureDesc& c : {test::spider(), test::harvestman()}) {
        SECTION(c.name) {
            Crowd crowd(ground, CrowdSettings{});
            auto id = crowd.spawn(c, test::gait(GaitPattern::kTripod), at(vec3(0)));
            REQUIRE(id.ok());
            Watch w;
            const float d = walk(crowd, *id, vec3(20, 0, 0), 75.0f, &w);
            CHECK(d < 0.25f);
            CHECK(w.minTouchdowns() >= 20);
            const Metrics m = crowd.metrics();
            checkQuality(m);
            CHECK(m.distance_m > 19.0);
            CHECK(m.distance_m < 24.0);
        }
    }
}

TEST_CASE("Crowd on ramps and stairs", "[locomotion][crowd][terrain]") {
    // Profiles padded with far knots (AnalyticGround's flat extensions are only
    // float-exact far from their ends).
    const float slope = 0.35f;  // below the test creatures' 0.6 rad limit
    const float run = 1.0f / std::tan(slope) * 0.6f;
    std::vector<vec2> ramp = {vec2(-100, 0), vec2(0.6f, 0), vec2(0.6f + run, 0.6f),
                              vec2(100, 0.6f)};
    std::vector<vec2> stairs = {vec2(-100, 0)};
    for (int k = 0; k < 6; ++k) {
        const float s = 0.6f + 0.3f * float(k);
        stairs.push_back(vec2(s, 0.025f * float(k)));
        stairs.push_back(vec2(s, 0.025f * float(k + 1)));
    }
    stairs.push_back(vec2(100, 0.15f));
    for (const auto& [name, knots] : {std::pair{"ramp", ramp}, std::pair{"stairs", stairs}}) {
        for (const CreatureDesc& c : {test::spider(), test::insect()}) {
            SECTION(std::string(name) + " " + c.name) {
                const world::AnalyticGround ground(knots, vec3(0, 1, 0), vec3(1, 0, 0));
                Crowd crowd(ground, CrowdSettings{});
                auto id = crowd.spawn(c, test::gait(GaitPattern::kTripod), at(vec3(0), kPi / 2));
                REQUIRE(id.ok());
                const vec3 goal(3.0f, ground.heightAt(vec3(3, 0, 0)), 0.0f);
                const float d = walk(crowd, *id, goal, 20.0f, nullptr);
                CHECK(d < 0.25f);
                checkQuality(crowd.metrics());
                // The body stands on the ground at the goal.
                const float h = crowd.position(*id).y - ground.heightAt(crowd.position(*id));
                CHECK(h == Approx(c.body.standing_height_m).margin(0.03));
            }
        }
    }
}

TEST_CASE("Crowd spawns a foot on ground only where its leg reaches it", "[locomotion][crowd]") {
    // A creature spawned at a ledge's edge has rest feet over the drop. Snapped down to the
    // floor below, out of the leg's reach, a foot was held at the end of a leg stretched
    // toward it (in the bench's crowd, through the ledge, where no swing arc could leave
    // from: every re-plan of its first swing failed). After a spawn every foot holds its
    // target, within its leg's reach and out of the ground; those with ground in reach
    // stand on it.
    const CreatureDesc c = test::spider();
    float reach = 0.0f;
    for (const auto& l : c.legs) {
        float r = 0.0f;
        for (const auto& seg : l.segments) r += seg.length_m;
        reach = std::max(reach, r);
    }
    const float rise = 0.8f * reach;
    const world::AnalyticGround ground = world::AnalyticGround::step(0.0f, rise);
    int over_drop = 0, on_ground = 0, feet = 0;
    for (int seed = 0; seed < 24; ++seed) {
        Rng rng(uint64_t(4000 + seed));
        Crowd crowd(ground, CrowdSettings{});
        // The body over the upper level, within a leg's reach of the edge.
        const vec3 p(rng.uniform(0.05f, 0.6f) * reach, rise, rng.uniform(-1.0f, 1.0f));
        auto id = crowd.spawn(c, test::gait(GaitPattern::kTripod), at(p, rng.uniform(-kPi, kPi)));
        REQUIRE(id.ok());
        const PoseView pose = crowd.pose(*id);
        for (size_t i = 0; i < pose.leg_count; ++i) {
            const LegPoseView l = pose.leg(i);
            const vec3 hip = l.joints_ws.front(), foot = l.joints_ws.back();
            float leg_reach = 0.0f;
            for (const auto& seg : c.legs[i].segments) leg_reach += seg.length_m;
            const float h = ground.heightAt(l.target_ws);
            INFO("seed " << seed << " leg " << i << " target " << l.target_ws.x << ", "
                         << l.target_ws.y << ", " << l.target_ws.z << " ground " << h);
            REQUIRE(glm::length(l.target_ws - hip) <= leg_reach * (1.0f + 1e-4f));
            REQUIRE(glm::length(foot - l.target_ws) < 1e-3f);
            REQUIRE(l.target_ws.y >= h - 1e-3f);
            ++feet;
            over_drop += l.target_ws.x < 0.0f;
            on_ground += l.target_ws.y <= h + 1e-3f;
        }
    }
    // The spawns put feet over the drop, and most feet on the ground.
    INFO(over_drop << " feet over the drop, " << on_ground << " of " << feet << " on the ground");
    CHECK(over_drop >= 12);
    CHECK(on_ground * 2 >= feet);
}

TEST_CASE("Crowd with another up vector", "[locomotion][crowd][terrain]") {
    // Walking on a wall: the ground's up is +x. Nothing in locomotion assumes +y.
    const vec3 up(1, 0, 0);
    const world::AnalyticGround ground = world::AnalyticGround::plane(up);
    Crowd crowd(ground, CrowdSettings{});
    auto id = crowd.spawn(test::spider(), test::gait(GaitPattern::kTripod), at(vec3(0), 0.3f, up));
    REQUIRE(id.ok());
    const vec3 goal(0.0f, 1.5f, 1.0f);
    const float d = walk(crowd, *id, goal, 16.0f, nullptr, up);
    CHECK(d < 0.25f);
    checkQuality(crowd.metrics());
    CHECK(crowd.position(*id).x == Approx(test::spider().body.standing_height_m).margin(0.02));
}

TEST_CASE("Crowd gait phases match the pattern", "[locomotion][crowd][gait]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    const CreatureDesc c = test::insect();
    Crowd crowd(ground, CrowdSettings{});
    auto id = crowd.spawn(c, test::gait(GaitPattern::kTripod), at(vec3(0)));
    REQUIRE(id.ok());
    crowd.setDesiredVelocity(*id, vec3(0, 0, 0.15f), 0.0f);
    auto leg = [&](const char* name) {
        for (size_t i = 0; i < c.legs.size(); ++i)
            if (c.legs[i].name == name) return i;
        return size_t(0);
    };
    const size_t a[3] = {leg("L1"), leg("R2"), leg("L3")}, b[3] = {leg("R1"), leg("L2"), leg("R3")};
    int frames_a_swing = 0, frames_b_swing = 0, frames_mixed = 0;
    for (int f = 0; f < 60 * 6; ++f) {
        crowd.step(kDt);
        if (f < 60) continue;
        const PoseView p = crowd.pose(*id);
        for (int k = 0; k < 3; ++k) {
            const float d = std::abs(wrap01(p.leg(a[k]).phase - p.leg(b[k]).phase) - 0.5f);
            CHECK(d < 1e-4f);
            CHECK(std::abs(wrap01(p.leg(a[k]).phase - p.leg(a[0]).phase + 0.5f) - 0.5f) < 1e-4f);
        }
        bool sa = false, sb = false;
        for (int k = 0; k < 3; ++k) {
            sa |= !p.leg(a[k]).in_stance;
            sb |= !p.leg(b[k]).in_stance;
        }
        frames_a_swing += sa && !sb;
        frames_b_swing += sb && !sa;
        frames_mixed += sa && sb;
    }
    // The two tripods swing in turn, never together.
    CHECK(frames_a_swing > 60);
    CHECK(frames_b_swing > 60);
    CHECK(frames_mixed == 0);
}

TEST_CASE("Crowd never lands on forbidden crates", "[locomotion][crowd][planner]") {
    for (int seed = 0; seed < 3; ++seed) {
        SECTION("seed " + std::to_string(seed)) {
            Rng rng(uint64_t(33 + seed));
            world::AnalyticGround ground = world::AnalyticGround::plane();
            for (int k = 0; k < 10; ++k) {
                const vec3 c(rng.uniform(-0.3f, 0.3f), 0.0f, rng.uniform(0.3f, 2.7f));
                const vec3 h(rng.uniform(0.03f, 0.06f), rng.uniform(0.01f, 0.03f),
                             rng.uniform(0.03f, 0.06f));
                ground.addBox(c - vec3(h.x, 0, h.z), c + h, world::SurfaceTag::kForbidden);
            }
            CrowdSettings s;
            s.seed = rng.nextU64();
            Crowd crowd(ground, s);
            auto id = crowd.spawn(test::spider(), test::gait(GaitPattern::kTripod), at(vec3(0)));
            REQUIRE(id.ok());
            crowd.setGoal(*id, vec3(0, 0, 3));
            int landings = 0;
            for (int f = 0; f < 60 * 16; ++f) {
                crowd.step(kDt);
                const PoseView p = crowd.pose(*id);
                for (size_t i = 0; i < p.leg_count; ++i) {
                    if (!p.leg(i).in_stance) continue;
                    const vec3 foot = p.leg(i).target_ws;
                    for (const world::AnalyticBox& b : ground.boxes()) {
                        const bool inside = foot.x >= b.min_ws.x && foot.x <= b.max_ws.x &&
                                            foot.z >= b.min_ws.z && foot.z <= b.max_ws.z;
                        landings += inside;
                    }
                }
            }
            CHECK(landings == 0);
            CHECK(planarDistance(crowd.position(*id), vec3(0, 0, 3), vec3(0, 1, 0)) < 0.3f);
            checkQuality(crowd.metrics());
        }
    }
}

TEST_CASE("Crowd steps around a moving obstacle", "[locomotion][crowd][planner]") {
    world::AnalyticGround ground = world::AnalyticGround::plane();
    // A forbidden crate sliding across the spider's path.
    const uint32_t box = ground.addBox(vec3(-0.8f, 0.0f, 0.9f), vec3(-0.6f, 0.02f, 1.1f),
                                       world::SurfaceTag::kForbidden);
    Crowd crowd(ground, CrowdSettings{});
    auto id = crowd.spawn(test::spider(), test::gait(GaitPattern::kTripod), at(vec3(0)));
    REQUIRE(id.ok());
    crowd.setGoal(*id, vec3(0, 0, 2.5f));
    std::vector<bool> was_swing(8, false);
    int bad_touchdowns = 0, touchdowns = 0;
    for (int f = 0; f < 60 * 14; ++f) {
        const float t = float(f) * kDt;
        ground.setBoxOffset(box, vec3(std::min(1.4f, 0.1f * t), 0.0f, 0.0f));
        crowd.step(kDt);
        const PoseView p = crowd.pose(*id);
        const vec3 lo = ground.boxes()[0].min_ws + ground.boxes()[0].offset_ws;
        const vec3 hi = ground.boxes()[0].max_ws + ground.boxes()[0].offset_ws;
        for (size_t i = 0; i < p.leg_count; ++i) {
            const bool swing = !p.leg(i).in_stance;
            if (was_swing[i] && !swing) {
                ++touchdowns;
                const vec3 foot = p.leg(i).target_ws;
                bad_touchdowns +=
                    foot.x >= lo.x && foot.x <= hi.x && foot.z >= lo.z && foot.z <= hi.z;
            }
            was_swing[i] = swing;
        }
    }
    CHECK(touchdowns > 40);
    CHECK(bad_touchdowns == 0);
    CHECK(planarDistance(crowd.position(*id), vec3(0, 0, 2.5f), vec3(0, 1, 0)) < 0.3f);
    checkQuality(crowd.metrics());
}

TEST_CASE("Crowd gait change while walking", "[locomotion][crowd][gait]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    for (GaitPattern to : {GaitPattern::kWave, GaitPattern::kRipple, GaitPattern::kTetrapod}) {
        SECTION(gaitPatternName(to)) {
            const CreatureDesc c = test::insect();
            Crowd crowd(ground, CrowdSettings{});
            auto id = crowd.spawn(c, test::gait(GaitPattern::kTripod), at(vec3(0)));
            REQUIRE(id.ok());
            crowd.setDesiredVelocity(*id, vec3(0, 0, 0.12f), 0.0f);
            Watch w;
            w.reset(c.legs.size());
            for (int f = 0; f < 60 * 8; ++f) {
                if (f == 60 * 3) REQUIRE(crowd.setGait(*id, test::gait(to)).ok());
                crowd.step(kDt);
                w.observe(crowd.pose(*id), float(f) * kDt);
            }
            checkQuality(crowd.metrics());
            // No double lift: every stance lasts a good part of a cycle.
            const float tempo_max = test::gait(to).tempo_max_hz;
            CHECK(w.min_stance_s > 0.2f * 0.5f / tempo_max);
            CHECK(w.min_stance_legs >= 3);
            CHECK(w.minTouchdowns() >= 4);
            CHECK(crowd.position(*id).z > 0.5f);
        }
    }
    SECTION("an invalid gait is refused with the field's name") {
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(test::insect(), test::gait(GaitPattern::kTripod), at(vec3(0)));
        REQUIRE(id.ok());
        GaitDesc bad = test::gait(GaitPattern::kExplicit);
        bad.phase_offsets = {0.0f, 0.5f};
        const Status s = crowd.setGait(*id, bad);
        REQUIRE_FALSE(s.ok());
        CHECK(s.error().find("phase_offsets") != std::string::npos);
        CHECK_FALSE(crowd.setGait(12345, test::gait(GaitPattern::kWave)).ok());
    }
}

TEST_CASE("Crowd is deterministic across thread counts", "[locomotion][crowd][determinism]") {
    world::AnalyticGround ground = world::AnalyticGround::plane();
    ground.addBox(vec3(0.5f, 0.0f, 0.5f), vec3(0.7f, 0.03f, 0.7f), world::SurfaceTag::kForbidden);
    auto run = [&](int threads, int block) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        CrowdSettings s;
        s.seed = 99;
        s.block_size = block;
        Crowd crowd(ground, s);
        Rng rng(5);
        const std::vector<CreatureDesc> kinds = test::allCreatures();
        for (int k = 0; k < 24; ++k) {
            const CreatureDesc& c = kinds[size_t(k) % kinds.size()];
            const GaitDesc g = c.legs.size() > 8 ? test::gait(GaitPattern::kMetachronal)
                                                 : test::gait(GaitPattern::kTripod);
            auto id = crowd.spawn(
                c, g, at(vec3(rng.uniform(-1, 1), 0, rng.uniform(-1, 1)), rng.uniform(-3, 3)));
            REQUIRE(id.ok());
            crowd.setGoal(*id, vec3(rng.uniform(-2, 2), 0, rng.uniform(-2, 2)));
        }
        for (int f = 0; f < 90; ++f) crowd.step(kDt);
        return std::pair{crowd.poseHash(), crowd.metrics().steps_taken};
    };
    const auto one = run(1, 4);
    const auto two = run(2, 4);
    const auto two_big = run(2, 64);
    CHECK(one.first == two.first);
    CHECK(one.first == two_big.first);
    CHECK(one.second == two.second);
    CHECK(one.second > 0);
}

TEST_CASE("Crowd separation steering", "[locomotion][crowd][controller]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    auto gap = [&](float gain) {
        CrowdSettings s;
        s.separation_gain = gain;
        Crowd crowd(ground, s);
        auto a = crowd.spawn(test::insect(), test::gait(GaitPattern::kTripod), at(vec3(-1, 0, 0)));
        auto b = crowd.spawn(test::insect(), test::gait(GaitPattern::kTripod), at(vec3(1, 0, 0)));
        REQUIRE(a.ok());
        REQUIRE(b.ok());
        // Both want the same point.
        crowd.setGoal(*a, vec3(0));
        crowd.setGoal(*b, vec3(0));
        for (int f = 0; f < 60 * 12; ++f) crowd.step(kDt);
        checkQuality(crowd.metrics());
        return glm::length(crowd.position(*a) - crowd.position(*b));
    };
    const float without = gap(0.0f), with = gap(1.0f);
    CHECK(without < 0.06f);
    CHECK(with > 2.0f * without);
    CHECK(with > 0.08f);
}

TEST_CASE("buildCreatureModel radius is one segment's footprint",
          "[locomotion][crowd][controller]") {
    // Rest feet are in their own segment's body space: the footprint radius (crowd
    // separation) is the farthest rest foot from its segment's origin across the up
    // axis, whatever the number of segments and their spacing.
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        const uint32_t segments = 2 + uint32_t(rng.uniform() * 22.0f);
        CreatureDesc c = test::centipede(segments);
        c.body.segment_spacing_m = rng.uniform(0.01f, 0.1f);
        INFO("seed " << seed << ": " << segments << " segments, spacing "
                     << c.body.segment_spacing_m << " m");
        float want = 0.0f;
        for (const LegDesc& l : c.legs)
            want = std::max(want, glm::length(vec2(l.rest_foot_bs.x, l.rest_foot_bs.z)));
        auto m = buildCreatureModel(c);
        REQUIRE(m.ok());
        CHECK(std::abs((*m)->radius_m - std::max(0.01f, want)) <= 1e-6f);
        // The same legs on one segment give the same radius.
        CreatureDesc one = test::centipede(1);
        auto m1 = buildCreatureModel(one);
        REQUIRE(m1.ok());
        CHECK(std::abs((*m)->radius_m - (*m1)->radius_m) <= 1e-6f);
    }
}

TEST_CASE("Crowd standing, turning and degenerate input", "[locomotion][crowd]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    SECTION("zero speed: the legs settle and stepping stops") {
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(test::spider(), test::gait(GaitPattern::kTripod), at(vec3(0)));
        REQUIRE(id.ok());
        crowd.setDesiredVelocity(*id, vec3(0, 0, 0.3f), 0.0f);
        for (int f = 0; f < 120; ++f) crowd.step(kDt);
        crowd.setDesiredVelocity(*id, vec3(0), 0.0f);
        for (int f = 0; f < 180; ++f) crowd.step(kDt);
        const uint64_t steps = crowd.stepsTaken(*id);
        for (int f = 0; f < 120; ++f) crowd.step(kDt);
        CHECK(crowd.stepsTaken(*id) == steps);
        const PoseView p = crowd.pose(*id);
        for (size_t i = 0; i < p.leg_count; ++i) CHECK(p.leg(i).in_stance);
        checkQuality(crowd.metrics());
    }
    SECTION("turns on the spot") {
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(test::spider(), test::gait(GaitPattern::kTripod), at(vec3(0)));
        REQUIRE(id.ok());
        crowd.setDesiredVelocity(*id, vec3(0), 3.0f);
        for (int f = 0; f < 60 * 5; ++f) crowd.step(kDt);
        CHECK(crowd.heading(*id) == Approx(3.0f).margin(0.05));
        CHECK(planarDistance(crowd.position(*id), vec3(0), vec3(0, 1, 0)) < 0.05f);
        CHECK(crowd.stepsTaken(*id) > 8);
        checkQuality(crowd.metrics());
    }
    SECTION("a crab walks sideways") {
        CreatureDesc crab = test::spider();
        crab.limits.preferred_direction_bs = vec3(1, 0, 0);
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(crab, test::gait(GaitPattern::kTripod), at(vec3(0)));
        REQUIRE(id.ok());
        const float d = walk(crowd, *id, vec3(0, 0, 2), 14.0f, nullptr);
        CHECK(d < 0.25f);
        // Body +x points along the travel direction (+z).
        const quat q = crowd.pose(*id).body[0].orientation_ws;
        CHECK(glm::dot(q * vec3(1, 0, 0), vec3(0, 0, 1)) > 0.95f);
        checkQuality(crowd.metrics());
    }
    SECTION("huge speed and bad frame times are clamped") {
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(test::insect(), test::gait(GaitPattern::kTripod), at(vec3(0)));
        REQUIRE(id.ok());
        crowd.setDesiredVelocity(*id, vec3(1e9f, 0, 0), 1e9f);
        for (int f = 0; f < 240; ++f) crowd.step(kDt);
        crowd.step(0.0f);
        crowd.step(std::nanf(""));
        crowd.step(10.0f);
        crowd.setDesiredVelocity(*id, vec3(std::nanf(""), 0, 0), std::nanf(""));
        for (int f = 0; f < 30; ++f) crowd.step(kDt);
        const PoseView p = crowd.pose(*id);
        CHECK(glm::length(p.velocity_ws) <= test::insect().limits.max_speed_mps * 1.01f);
        for (size_t i = 0; i < p.leg_count; ++i)
            for (const vec3& j : p.leg(i).joints_ws) CHECK(isFinite(j));
        const Metrics m = crowd.metrics();
        CHECK(m.nan_count == 0);
        CHECK(m.stance_slide_mm_max <= 0.1);
    }
    SECTION("spawn refuses bad input with the field's name") {
        Crowd crowd(ground, CrowdSettings{});
        CreatureDesc c = test::spider();
        c.legs[2].segments[0].length_m = 0.0f;
        auto r = crowd.spawn(c, test::gait(GaitPattern::kTripod), at(vec3(0)));
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().find("legs[2].segments[0].length_m") != std::string::npos);
        GaitDesc g;
        g.duty_factor_slow = 0.0f;
        r = crowd.spawn(test::spider(), g, at(vec3(0)));
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().find("duty_factor_slow") != std::string::npos);
        r = crowd.spawn(test::spider(), GaitDesc{}, at(vec3(0), 0.0f, vec3(0)));
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().find("up_ws") != std::string::npos);
        CHECK(crowd.size() == 0);
        // Unknown ids are ignored.
        crowd.setGoal(7, vec3(1));
        crowd.remove(7);
        crowd.step(kDt);
    }
    SECTION("duty factor extremes are accepted inside (0, 1) and stay planted") {
        for (float duty : {0.05f, 0.95f}) {
            Crowd crowd(ground, CrowdSettings{});
            GaitDesc g = test::gait(GaitPattern::kWave);
            g.duty_factor_slow = duty;
            g.duty_factor_fast = duty;
            auto id = crowd.spawn(test::insect(), g, at(vec3(0)));
            REQUIRE(id.ok());
            crowd.setDesiredVelocity(*id, vec3(0, 0, 0.1f), 0.0f);
            for (int f = 0; f < 60 * 4; ++f) crowd.step(kDt);
            const Metrics m = crowd.metrics();
            CHECK(m.nan_count == 0);
            CHECK(m.stance_slide_mm_max <= 0.1);
            CHECK(m.steps_taken > 0);
        }
    }
}

TEST_CASE("Crowd carries feet on a moving platform", "[locomotion][crowd][planner]") {
    world::AnalyticGround ground = world::AnalyticGround::plane();
    const uint32_t platform =
        ground.addBox(vec3(-1, 0, -1), vec3(1, 0.2f, 1), world::SurfaceTag::kWalkable);
    Crowd crowd(ground, CrowdSettings{});
    auto id = crowd.spawn(test::spider(), test::gait(GaitPattern::kTripod), at(vec3(0, 0.2f, 0)));
    REQUIRE(id.ok());
    const vec3 start = crowd.position(*id);
    for (int f = 1; f <= 180; ++f) {
        ground.setBoxOffset(platform, vec3(0.1f * float(f) * kDt, 0.0f, 0.0f));
        crowd.step(kDt);
    }
    CHECK(crowd.position(*id).x - start.x == Approx(0.3f).margin(0.02));
    checkQuality(crowd.metrics(), false);
}

TEST_CASE("Crowd level of detail", "[locomotion][crowd][lod]") {
    // Stairs: on flat ground every level's planner settles on the nominal footprint at
    // once, and full and reduced detail cast the same rays.
    const world::AnalyticGround ground =
        world::AnalyticGround::stairs(0.1f, 0.12f, 0.02f, 40, vec3(0, 1, 0), vec3(0, 0, 1));
    auto rays = [&](float camera_distance, LodLevel* level) {
        CrowdSettings s;
        s.lod.enabled = true;
        Crowd crowd(ground, s);
        crowd.setCamera(vec3(camera_distance, 0, 0));
        std::vector<CreatureId> ids;
        for (int k = 0; k < 4; ++k) {
            auto id = crowd.spawn(test::spider(), test::gait(GaitPattern::kTripod),
                                  at(vec3(0, 0, float(k))));
            REQUIRE(id.ok());
            crowd.setDesiredVelocity(*id, vec3(0, 0, 0.3f), 0.0f);
            ids.push_back(*id);
        }
        for (int f = 0; f < 180; ++f) crowd.step(kDt);
        *level = crowd.pose(ids[0]).lod;
        const vec3 before = crowd.position(ids[0]);
        crowd.step(kDt);
        CHECK(crowd.position(ids[0]).z > before.z);  // the body moves at every level
        CHECK(crowd.metrics().nan_count == 0);
        return crowd.totalStageTimes().rays;
    };
    LodLevel full, reduced, coarse, off;
    const uint64_t r_full = rays(5.0f, &full);
    const uint64_t r_reduced = rays(30.0f, &reduced);
    const uint64_t r_coarse = rays(80.0f, &coarse);
    const uint64_t r_off = rays(500.0f, &off);
    CHECK(full == LodLevel::kFull);
    CHECK(reduced == LodLevel::kReduced);
    CHECK(coarse == LodLevel::kCoarse);
    CHECK(off == LodLevel::kOffscreen);
    CHECK(r_full > r_reduced);
    CHECK(r_reduced > r_coarse);
    CHECK(r_coarse > r_off);
}

TEST_CASE("Crowd state size, pose view and debug drawing", "[locomotion][crowd]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    // 5.5 KB: 4.2 KB of rows (docs/architecture.md: the ground contact stage keeps each
    // joint's last probe, which saves most of its rays, and each leg's box of the relief
    // its last plan met, which saves two more) and the tables' spare capacity.
    SECTION("at most 5.5 KB per eight-legged creature") {
        Crowd crowd(ground, CrowdSettings{});
        REQUIRE(crowd.spawn(test::spider(), GaitDesc{}, at(vec3(0))).ok());
        const size_t one = crowd.stateBytes();
        for (int k = 1; k < 101; ++k)
            REQUIRE(crowd.spawn(test::spider(), GaitDesc{}, at(vec3(float(k), 0, 0))).ok());
        const size_t per = (crowd.stateBytes() - one) / 100;
        INFO("bytes per spider: " << per);
        CHECK(per <= 5632);
        CHECK(crowd.size() == 101);
    }
    SECTION("pose view: bone lengths and local rotations") {
        Crowd crowd(ground, CrowdSettings{});
        const CreatureDesc c = test::spider();
        auto id = crowd.spawn(c, GaitDesc{}, at(vec3(0)));
        REQUIRE(id.ok());
        crowd.setGoal(*id, vec3(1, 0, 1));
        for (int f = 0; f < 60; ++f) crowd.step(kDt);
        const PoseView p = crowd.pose(*id);
        REQUIRE(p.leg_count == c.legs.size());
        REQUIRE(p.body.size() == 1);
        for (size_t i = 0; i < p.leg_count; ++i) {
            const LegPoseView l = p.leg(i);
            REQUIRE(l.joints_ws.size() == c.legs[i].segments.size() + 1);
            for (size_t k = 0; k + 1 < l.joints_ws.size(); ++k) {
                CHECK(glm::length(l.joints_ws[k + 1] - l.joints_ws[k]) ==
                      Approx(c.legs[i].segments[k].length_m).epsilon(1e-4));
                // Chaining local rotations reproduces the world frames.
                quat q = l.root_frame_ws;
                for (size_t b = 0; b <= k; ++b) q = q * l.localRotation(b);
                CHECK(std::abs(glm::dot(q, l.frames_ws[k])) == Approx(1.0f).margin(1e-4));
            }
            CHECK(glm::length(l.joints_ws[0] - (p.body[0].position_ws +
                                                p.body[0].orientation_ws * c.legs[i].hip_bs)) <
                  1e-5f);
        }
    }
    SECTION("segmented body follows its own path") {
        Crowd crowd(ground, CrowdSettings{});
        const CreatureDesc c = test::centipede();
        auto id = crowd.spawn(c, test::gait(GaitPattern::kMetachronal), at(vec3(0)));
        REQUIRE(id.ok());
        const std::vector<vec3> path = {vec3(0, 0, 0.6f), vec3(0.6f, 0, 0.6f)};
        crowd.setPath(*id, path);
        for (int f = 0; f < 60 * 10; ++f) crowd.step(kDt);
        const PoseView p = crowd.pose(*id);
        REQUIRE(p.body.size() == c.body.segment_count);
        for (size_t k = 1; k < p.body.size(); ++k)
            CHECK(glm::length(p.body[k].position_ws - p.body[k - 1].position_ws) ==
                  Approx(c.body.segment_spacing_m).margin(0.01));
        checkQuality(crowd.metrics());
    }
    SECTION("debug drawing emits geometry") {
        struct Counter : DebugDraw {
            int lines = 0, points = 0, spheres = 0, texts = 0;
            void line(const vec3&, const vec3&, Color) override { ++lines; }
            void point(const vec3&, float, Color) override { ++points; }
            void sphere(const vec3&, float, Color) override { ++spheres; }
            void text(const vec3&, std::string_view, Color) override { ++texts; }
        } counter;
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(test::spider(), GaitDesc{}, at(vec3(0)));
        REQUIRE(id.ok());
        crowd.setGoal(*id, vec3(0, 0, 1));
        crowd.setDebugDraw(&counter);
        for (int f = 0; f < 60; ++f) crowd.step(kDt);
        CHECK(counter.points > 0);   // candidates
        CHECK(counter.lines > 0);    // trajectories, support polygon
        CHECK(counter.spheres > 0);  // chosen footprints
        CHECK(counter.texts > 0);    // LOD label
        crowd.setDebugDraw(nullptr);
        crowd.drawDebug(counter);
    }
}

TEST_CASE("Crowd shares one model between equal creatures", "[locomotion][crowd]") {
    // Two equal descriptions whose joint descriptions differ only in their padding bytes
    // (one built over memory filled with ones) share one model: the second and the third
    // spawns cost the same bytes, with no second model.
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    CreatureDesc a = test::spider();
    CreatureDesc b = a;
    for (LegDesc& l : b.legs)
        for (SegmentDesc& s : l.segments) {
            alignas(JointDesc) unsigned char raw[sizeof(JointDesc)];
            std::memset(raw, 0xFF, sizeof raw);
            JointDesc* j = new (raw) JointDesc(s.joint);
            std::memcpy(static_cast<void*>(&s.joint), j, sizeof(JointDesc));
        }
    Crowd crowd(ground, CrowdSettings{});
    REQUIRE(crowd.spawn(a, GaitDesc{}, at(vec3(0))).ok());
    const size_t one = crowd.stateBytes();
    REQUIRE(crowd.spawn(b, GaitDesc{}, at(vec3(1, 0, 0))).ok());
    const size_t two = crowd.stateBytes();
    REQUIRE(crowd.spawn(a, GaitDesc{}, at(vec3(2, 0, 0))).ok());
    const size_t three = crowd.stateBytes();
    // (The second and third spawns each add one creature's rows; a model of a spider holds
    // several kilobytes.)
    CHECK(two - one <= three - two + 1024);
}

TEST_CASE("Crowd pose: each leg's last plan's refusals", "[locomotion][crowd][planner]") {
    for (int seed = 0; seed < 3; ++seed) {
        // Forbidden slabs all around: some plan refuses candidates on them, and the pose
        // says so for the leg that planned.
        Rng rng(uint64_t(71 + seed));
        world::AnalyticGround ground = world::AnalyticGround::plane();
        for (int k = 0; k < 30; ++k) {
            const vec3 c(rng.uniform(-0.4f, 0.4f), 0.0f, rng.uniform(0.0f, 2.0f));
            ground.addBox(c - vec3(0.04f, 0, 0.04f), c + vec3(0.04f, 0.005f, 0.04f),
                          world::SurfaceTag::kForbidden);
        }
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(test::spider(), test::gait(GaitPattern::kTripod), at(vec3(0)));
        REQUIRE(id.ok());
        for (size_t i = 0; i < crowd.pose(*id).leg_count; ++i)
            CHECK(crowd.pose(*id).leg(i).last_plan_rejected.forbidden == 0);
        crowd.setGoal(*id, vec3(0, 0, 2));
        int forbidden = 0;
        for (int f = 0; f < 600; ++f) {
            crowd.step(kDt);
            const PoseView p = crowd.pose(*id);
            for (size_t i = 0; i < p.leg_count; ++i)
                forbidden = std::max(forbidden, int(p.leg(i).last_plan_rejected.forbidden));
        }
        CHECK(forbidden > 0);
    }
}
