// Live changes through the Crowd API (the demo's sliders): creature descriptions,
// LOD settings, solver iterations and debug drawing options.
#include <catch2/catch.hpp>

#include <vector>

#include "tarsus/core/rng.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/world/analytic_ground.h"
#include "test_creatures.h"

using namespace tarsus;
using namespace tarsus::loco;
using namespace tarsus::loco::test;

namespace {
constexpr float kDt = 1.0f / 60.0f;

struct CountingDraw final : DebugDraw {
    int lines = 0, spheres = 0, texts = 0;
    void line(const vec3&, const vec3&, Color) override { ++lines; }
    void point(const vec3&, float, Color) override {}
    void sphere(const vec3&, float, Color) override { ++spheres; }
    void text(const vec3&, std::string_view, Color) override { ++texts; }
};
}  // namespace

TEST_CASE("Crowd::setCreature changes limits live and keeps the pose", "[locomotion][crowd]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    SECTION("a faster speed limit makes the creature walk farther, feet stay planted") {
        for (uint64_t seed = 1; seed <= 4; ++seed) {
            Rng rng(seed);
            CrowdSettings cs;
            cs.seed = seed;
            Crowd slow(ground, cs), fast(ground, cs);
            CreatureDesc c = spider();
            c.limits.max_speed_mps = rng.uniform(0.1f, 0.2f);
            const GaitDesc g = gait(GaitPattern::kTripod);
            auto a = slow.spawn(c, g, {});
            auto b = fast.spawn(c, g, {});
            REQUIRE(a.ok());
            REQUIRE(b.ok());
            for (Crowd* cr : {&slow, &fast}) cr->setGoal(0, vec3(0, 0, 50));
            for (int i = 0; i < 30; ++i) {
                slow.step(kDt);
                fast.step(kDt);
            }
            const vec3 before = fast.position(*b);
            CreatureDesc quick = c;
            quick.limits.max_speed_mps = c.limits.max_speed_mps * 2.5f;
            quick.body.standing_height_m = c.body.standing_height_m * 1.1f;
            REQUIRE(fast.setCreature(*b, quick).ok());
            // The pose is kept at the change: the body has not jumped.
            REQUIRE(glm::length(fast.position(*b) - before) < 1e-6f);
            for (int i = 0; i < 240; ++i) {
                slow.step(kDt);
                fast.step(kDt);
            }
            REQUIRE(fast.position(*b).z > slow.position(*a).z + 0.1f);
            const Metrics m = fast.metrics();
            CHECK(m.nan_count == 0);
            CHECK(m.stance_slide_mm_max <= 0.1);
        }
    }
    SECTION("a different leg structure is refused with a message, and nothing changes") {
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(spider(), gait(GaitPattern::kTripod), {});
        REQUIRE(id.ok());
        const uint64_t h = crowd.poseHash();
        Status st = crowd.setCreature(*id, insect());
        REQUIRE_FALSE(st.ok());
        REQUIRE(st.error().find("leg structure") != std::string::npos);
        CreatureDesc bad = spider();
        bad.legs[0].segments[1].length_m = -1.0f;
        st = crowd.setCreature(*id, bad);
        REQUIRE_FALSE(st.ok());
        REQUIRE(st.error().find("legs[0].segments[1]") != std::string::npos);
        REQUIRE_FALSE(crowd.setCreature(12345, spider()).ok());
        REQUIRE(crowd.poseHash() == h);
    }
}

TEST_CASE("Crowd settings change live", "[locomotion][crowd]") {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    SECTION("LOD thresholds move creatures between levels, and bad values are repaired") {
        CrowdSettings cs;
        cs.lod.enabled = true;
        Crowd crowd(ground, cs);
        std::vector<CreatureId> ids;
        for (int i = 0; i < 6; ++i) {
            SpawnDesc sd;
            sd.position_ws = vec3(float(i) * 10.0f, 0, 0);
            ids.push_back(*crowd.spawn(insect(), gait(GaitPattern::kTripod), sd));
        }
        crowd.setCamera(vec3(0, 1, 0));
        crowd.step(kDt);
        int far_full = 0;
        for (auto id : ids) far_full += crowd.pose(id).lod == LodLevel::kFull;
        LodSettings near;
        near.enabled = true;
        near.full_m = 5;
        near.reduced_m = 8;
        near.coarse_m = 12;
        near.hysteresis_m = 0.5f;
        crowd.setLodSettings(near);
        crowd.step(kDt);
        int near_full = 0, off = 0;
        for (auto id : ids) {
            near_full += crowd.pose(id).lod == LodLevel::kFull;
            off += crowd.pose(id).lod == LodLevel::kOffscreen;
        }
        REQUIRE(near_full < far_full);
        REQUIRE(off > 0);
        LodSettings broken = near;
        broken.full_m = NAN;
        broken.reduced_m = -3;
        crowd.setLodSettings(broken);
        for (int i = 0; i < 30; ++i) crowd.step(kDt);
        REQUIRE(crowd.metrics().nan_count == 0);
    }
    SECTION("solver iterations are clamped and the legs still reach") {
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(spider(), gait(GaitPattern::kTripod), {});
        crowd.setGoal(*id, vec3(0, 0, 5));
        for (int it : {0, -5, 1, 3, 100000}) {
            crowd.setIkIterations(it);
            for (int i = 0; i < 20; ++i) crowd.step(kDt);
        }
        REQUIRE(crowd.settings().ik_iterations == 1000);
        REQUIRE(crowd.metrics().nan_count == 0);
    }
    SECTION("debug drawing honours its options") {
        Crowd crowd(ground, CrowdSettings{});
        auto id = crowd.spawn(spider(), gait(GaitPattern::kTripod), {});
        crowd.setGoal(*id, vec3(0, 0, 5));
        for (int i = 0; i < 20; ++i) crowd.step(kDt);
        CountingDraw all, none, lod_only;
        crowd.drawDebug(all);
        crowd.drawDebug(none, DebugDrawOptions{false, false, false});
        crowd.drawDebug(lod_only, DebugDrawOptions{true, false, false});
        REQUIRE(all.lines > 0);
        REQUIRE(none.lines + none.spheres + none.texts == 0);
        REQUIRE(lod_only.lines == 0);
        REQUIRE(lod_only.texts == 1);
        REQUIRE(lod_only.spheres == 1);
    }
}
