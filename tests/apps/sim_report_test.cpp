#include "report.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "tarsus/core/atomic_file.h"
#include "tarsus/core/rng.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"
#include "tarsus/world/analytic_ground.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::scene;
using namespace tarsus::sim;
namespace fs = std::filesystem;

TEST_CASE("reportToJson", "[io][report]") {
    SECTION("every field of random reports reads back, the pose hash as 16 hex digits") {
        for (uint64_t seed = 1; seed <= 100; ++seed) {
            Rng rng(seed);
            SimReport r;
            r.scene = "scene " + std::to_string(seed);
            r.creatures = rng.below(100000);
            r.frames = rng.nextU64() >> 20;
            r.seconds_simulated = rng.uniform(0, 1000);
            r.wall_seconds = rng.uniform(0, 1000);
            r.pose_hash = rng.nextU64();
            r.metrics.stance_slide_mm_max = rng.uniform(0, 10);
            r.metrics.ik_error_mm_p99 = rng.uniform(0, 10);
            r.metrics.footstep_failures = rng.nextU64() >> 30;
            r.metrics.nan_count = rng.below(10);
            r.metrics.distance_m = rng.uniform(0, 1e4);
            const size_t samples = rng.below(5);
            for (size_t i = 0; i < samples; ++i)
                r.timeline.push_back({rng.uniform(0, 600), rng.uniform(0, 60),
                                      int64_t(rng.below(1 << 24)), rng.below(10), rng.below(3)});
            r.peak_rss_kb = int64_t(rng.below(1 << 24));
            const size_t lost = rng.below(4) == 0 ? rng.below(150) : 0;
            for (size_t i = 0; i < lost; ++i) {
                LostCreature l{uint32_t(rng.below(1u << 20)), LostReason(rng.below(3)),
                               vec3(rng.uniform(-50, 50), rng.uniform(-50, 50), 0.0f)};
                if (rng.below(5) == 0) l.position_ws.y = std::numeric_limits<float>::quiet_NaN();
                r.lost.push_back({l, rng.below(2) ? "spider" : ""});
            }
            const auto j = nlohmann::json::parse(reportToJson(r));
            // The first 100 lost creatures, each with its id, creature, reason and position
            // (null when not finite).
            REQUIRE(j["lost"].size() == std::min<size_t>(lost, 100));
            for (size_t i = 0; i < j["lost"].size(); ++i) {
                const auto& e = j["lost"][i];
                const SimReport::Lost& l = r.lost[i];
                REQUIRE(e["id"].get<uint32_t>() == l.creature.id);
                REQUIRE(e["creature"] == l.name);
                REQUIRE(e["reason"] == lostReasonName(l.creature.reason));
                if (std::isfinite(l.creature.position_ws.y)) {
                    REQUIRE(e["position"][0].get<float>() == l.creature.position_ws.x);
                    REQUIRE(e["position"][1].get<float>() == l.creature.position_ws.y);
                } else {
                    REQUIRE(e["position"].is_null());
                }
            }
            REQUIRE(j["timeline"].size() == samples);
            for (size_t i = 0; i < samples; ++i) {
                const auto& e = j["timeline"][i];
                REQUIRE(e["t_s"].get<double>() == r.timeline[i].t_s);
                REQUIRE(e["wall_s"].get<double>() == r.timeline[i].wall_s);
                REQUIRE(e["rss_kb"].get<int64_t>() == r.timeline[i].rss_kb);
                REQUIRE(e["lost"].get<size_t>() == r.timeline[i].lost);
                REQUIRE(e["nan_count"].get<uint64_t>() == r.timeline[i].nan_count);
            }
            REQUIRE(j["lost_count"].get<size_t>() == (samples ? r.timeline.back().lost : 0));
            REQUIRE(j["peak_rss_kb"].get<int64_t>() == r.peak_rss_kb);
            REQUIRE(j["scene"] == r.scene);
            REQUIRE(j["creatures"].get<size_t>() == r.creatures);
            REQUIRE(j["frames"].get<uint64_t>() == r.frames);
            REQUIRE(j["seconds_simulated"].get<double>() == r.seconds_simulated);
            REQUIRE(j["wall_seconds"].get<double>() == r.wall_seconds);
            const std::string hex = j["pose_hash"];
            REQUIRE(hex.size() == 16);
            REQUIRE(std::stoull(hex, nullptr, 16) == r.pose_hash);
            const auto& m = j["metrics"];
            for (const char* key : {"stance_slide_mm_max", "stance_slide_mm_mean",
                                    "penetration_mm_max", "penetration_vertical_mm_max",
                                    "ik_error_mm_p99", "ik_error_mm_max", "overextension_count",
                                    "footstep_failures", "steps_taken", "distance_m", "nan_count"})
                REQUIRE(m.contains(key));
            REQUIRE(m["stance_slide_mm_max"].get<double>() == r.metrics.stance_slide_mm_max);
            REQUIRE(m["ik_error_mm_p99"].get<double>() == r.metrics.ik_error_mm_p99);
            REQUIRE(m["footstep_failures"].get<uint64_t>() == r.metrics.footstep_failures);
            REQUIRE(m["nan_count"].get<uint64_t>() == r.metrics.nan_count);
            REQUIRE(m["distance_m"].get<double>() == r.metrics.distance_m);
        }
    }
    SECTION("writeReport saves atomically and reports failures") {
        const fs::path dir = scene::test::scratchDir("report");
        SimReport r;
        r.pose_hash = 0xABCull;
        REQUIRE(writeReport(r, (dir / "r.json").string()).ok());
        REQUIRE(nlohmann::json::parse(*readFile((dir / "r.json").string()))["pose_hash"] ==
                "0000000000000abc");
        REQUIRE_FALSE(writeReport(r, (dir / "missing" / "r.json").string()).ok());
        fs::remove_all(dir);
    }
}

TEST_CASE("FootTrace", "[io][report][trace]") {
    SECTION("one row per foot per frame, each the foot's world position") {
        const world::AnalyticGround ground = world::AnalyticGround::plane();
        loco::Crowd crowd(ground, loco::CrowdSettings{});
        auto spider = loadCreature(scene::test::sourcePath("assets/creatures/spider.json"));
        auto ant = loadCreature(scene::test::sourcePath("assets/creatures/ant.json"));
        auto gait = loadGait(scene::test::sourcePath("assets/gaits/tripod.json"));
        REQUIRE((spider.ok() && ant.ok() && gait.ok()));
        REQUIRE(crowd.spawn(*spider, *gait, {vec3(0), 0.0f, vec3(0, 1, 0)}).ok());
        REQUIRE(crowd.spawn(*ant, *gait, {vec3(2, 0, 0), 0.0f, vec3(0, 1, 0)}).ok());
        FootTrace trace;
        const int frames = 5;
        for (int f = 0; f < frames; ++f) {
            crowd.step(1.0f / 60.0f);
            trace.addFrame(uint64_t(f), f / 60.0, crowd);
        }
        REQUIRE(trace.rows() == uint64_t(frames * (8 + 6)));
        std::istringstream in(trace.text());
        std::string line;
        std::getline(in, line);
        REQUIRE(line == "frame,time_s,creature,leg,x,y,z,stance");
        // The last frame's rows match the crowd's poses.
        std::vector<std::string> rows;
        while (std::getline(in, line)) rows.push_back(line);
        REQUIRE(rows.size() == trace.rows());
        const loco::CreatureId first = crowd.ids()[0];
        const vec3 foot = crowd.pose(first).leg(0).joints_ws.back();
        const std::string& row = rows[rows.size() - 14];
        double x = 0, y = 0, z = 0;
        unsigned long long frame = 0;
        unsigned id = 0, leg = 0;
        double t = 0;
        int stance = 0;
        REQUIRE(std::sscanf(row.c_str(), "%llu,%lf,%u,%u,%lf,%lf,%lf,%d", &frame, &t, &id, &leg, &x,
                            &y, &z, &stance) == 8);
        REQUIRE(frame == uint64_t(frames - 1));
        REQUIRE(id == first);
        REQUIRE(leg == 0);
        REQUIRE(x == Approx(foot.x).margin(1e-5));
        REQUIRE(y == Approx(foot.y).margin(1e-5));
        REQUIRE(z == Approx(foot.z).margin(1e-5));
    }
}

TEST_CASE("countLostCreatures", "[io][report][lost]") {
    auto spider = loadCreature(scene::test::sourcePath("assets/creatures/spider.json"));
    auto gait = loadGait(scene::test::sourcePath("assets/gaits/tripod.json"));
    REQUIRE((spider.ok() && gait.ok()));
    const world::Bounds square{vec3(-20, -1, -20), vec3(20, 1, 20)};
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        world::AnalyticGround ground = world::AnalyticGround::plane();
        loco::Crowd crowd(ground, loco::CrowdSettings{});
        const size_t n = 2 + rng.below(6);
        for (size_t i = 0; i < n; ++i) {
            const vec3 at(rng.uniform(-15, 15), 0.0f, rng.uniform(-15, 15));
            REQUIRE(crowd.spawn(*spider, *gait, {at, rng.uniform(-3, 3), vec3(0, 1, 0)}).ok());
        }
        crowd.step(1.0f / 60.0f);
        INFO("seed " << seed);
        // Standing on the ground, inside the square: none lost, also under a crate.
        REQUIRE(countLostCreatures(crowd, ground, square, world::AnalyticGround::kTerrainId) == 0);
        ground.addBox(vec3(-30, 2, -30), vec3(30, 3, 30), world::SurfaceTag::kWalkable);
        REQUIRE(countLostCreatures(crowd, ground, square, world::AnalyticGround::kTerrainId) == 0);
        // The terrain above every foot (a ground raised over them): all sunk. Raised by
        // less than the margin over the feet (a tenth of the creature's size): none lost.
        const world::AnalyticGround dip = world::AnalyticGround::plane(vec3(0, 1, 0), 0.005f);
        REQUIRE(countLostCreatures(crowd, dip, square, world::AnalyticGround::kTerrainId) == 0);
        const float raise = rng.uniform(0.5f, 1.5f);
        const world::AnalyticGround raised = world::AnalyticGround::plane(vec3(0, 1, 0), raise);
        const world::Bounds raised_square{vec3(-20, -1, -20), vec3(20, raise + 1.0f, 20)};
        REQUIRE(countLostCreatures(crowd, raised, raised_square,
                                   world::AnalyticGround::kTerrainId) == n);
        for (const LostCreature& l :
             findLostCreatures(crowd, raised, raised_square, world::AnalyticGround::kTerrainId)) {
            REQUIRE(l.reason == LostReason::kSunk);
            REQUIRE(crowd.contains(l.id));
            REQUIRE(l.position_ws == crowd.position(l.id));
        }
        // Bounds that leave them out (more than the 1 m margin): all lost.
        const float off = rng.uniform(40, 100);
        const world::Bounds away{vec3(off, -1, off), vec3(off + 10, 1, off + 10)};
        REQUIRE(countLostCreatures(crowd, ground, away, world::AnalyticGround::kTerrainId) == n);
        const auto outside =
            findLostCreatures(crowd, ground, away, world::AnalyticGround::kTerrainId);
        REQUIRE(std::all_of(outside.begin(), outside.end(), [](const LostCreature& l) {
            return l.reason == LostReason::kOutside;
        }));
        REQUIRE(std::string(lostReasonName(LostReason::kSunk)) == "sunk");
        const world::Bounds below{vec3(-20, 5, -20), vec3(20, 6, 20)};
        REQUIRE(countLostCreatures(crowd, ground, below, world::AnalyticGround::kTerrainId) == n);
    }
}
