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
#include "tarsus/world/world.h"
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
            // Every field, plausibility included, with a value of its own.
            for (const loco::MetricField& f : loco::metricFields()) {
                if (f.real)
                    r.metrics.*f.real = rng.uniform(0, 1e3);
                else
                    r.metrics.*f.count = rng.nextU64() >> 24;
            }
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
            for (const char* key : {"joint_limit_violation_share",
                                    "joint_limit_beyond_2deg_share",
                                    "joint_limit_deg_max",
                                    "joint_limit_cone_deg_max",
                                    "joint_limit_twist_deg_max",
                                    "joint_limit_hinge_deg_max",
                                    "leg_contact_share",
                                    "leg_contact_depth_mm_max",
                                    "foot_order_swap_share",
                                    "tilt_rate_degps_p99",
                                    "tilt_rate_degps_max",
                                    "vertical_accel_g_max",
                                    "height_jump_mm_max",
                                    "few_planted_share",
                                    "body_overlap_pair_frames",
                                    "joint_inside_pair_frames",
                                    "joints_inside",
                                    "feet_contact_pair_frames",
                                    "goal_reached_share",
                                    "progress_share",
                                    "stuck_s"})
                REQUIRE(m.contains(key));
            REQUIRE(m.contains("recovery"));
            REQUIRE(m["recovery"].size() == loco::kRecoveryRungs);
            REQUIRE(m.contains("recovery_wins"));
            REQUIRE(m["recovery_wins"].size() == loco::kRecoveryRungs);
            for (size_t k = 0; k < loco::kRecoveryRungs; ++k) {
                const char* rung = loco::recoveryRungName(loco::RecoveryRung(k));
                REQUIRE(m["recovery"][rung].get<uint64_t>() == r.metrics.recovery[k]);
                REQUIRE(m["recovery_wins"][rung].get<uint64_t>() == r.metrics.recovery_wins[k]);
            }
            // and "recovery", "recovery_wins"
            REQUIRE(m.size() == loco::metricFields().size() + 2);
            for (const loco::MetricField& f : loco::metricFields()) {
                INFO(f.name);
                if (f.real)
                    REQUIRE(m[f.name].get<double>() == r.metrics.*f.real);
                else
                    REQUIRE(m[f.name].get<uint64_t>() == r.metrics.*f.count);
            }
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

namespace {

// A CSV line split at commas (the record's names hold none here).
std::vector<std::string> fields(const std::string& line) {
    std::vector<std::string> out(1);
    for (char c : line) {
        if (c == ',')
            out.emplace_back();
        else
            out.back() += c;
    }
    return out;
}

}  // namespace

TEST_CASE("PoseRecord", "[io][report][record]") {
    SECTION("every body segment and joint of every creature, every frame, as the crowd has them") {
        const world::AnalyticGround ground = world::AnalyticGround::plane();
        loco::Crowd crowd(ground, loco::CrowdSettings{});
        auto spider = loadCreature(scene::test::sourcePath("assets/creatures/spider.json"));
        auto centipede = loadCreature(scene::test::sourcePath("assets/creatures/centipede.json"));
        auto gait = loadGait(scene::test::sourcePath("assets/gaits/tripod.json"));
        auto wave = loadGait(scene::test::sourcePath("assets/gaits/metachronal.json"));
        REQUIRE((spider.ok() && centipede.ok() && gait.ok() && wave.ok()));
        auto a = crowd.spawn(*spider, *gait, {vec3(0), 0.0f, vec3(0, 1, 0)});
        auto b = crowd.spawn(*centipede, *wave, {vec3(2, 0, 0), 0.0f, vec3(0, 1, 0)});
        REQUIRE((a.ok() && b.ok()));
        crowd.setGoal(*a, vec3(0, 0, 3));
        const fs::path dir = scene::test::scratchDir("record");
        const std::string path = (dir / "r.csv").string();
        PoseRecord record;
        REQUIRE(record.open(path).ok());
        const auto name = [&](loco::CreatureId id) {
            return std::string(id == *a ? "spider" : "centipede");
        };
        const int frames = 4;
        for (int f = 0; f < frames; ++f) {
            crowd.step(1.0f / 60.0f);
            record.addFrame(uint64_t(f), f / 60.0, crowd, name);
        }
        REQUIRE_FALSE(fs::exists(path));  // only once saved
        REQUIRE(record.save().ok());
        const auto text = readFile(path);
        REQUIRE(text.ok());
        // Rows per frame: body segments, and every joint of every leg.
        uint64_t per_frame = 0;
        for (const loco::CreatureId id : crowd.ids()) {
            const loco::PoseView p = crowd.pose(id);
            per_frame += p.body.size();
            for (size_t i = 0; i < p.leg_count; ++i) per_frame += p.leg(i).joints_ws.size();
        }
        REQUIRE(record.rows() == frames * per_frame);
        std::istringstream in(*text);
        std::string line;
        std::getline(in, line);
        REQUIRE(line == PoseRecord::kHeader);
        const size_t columns = fields(line).size();
        uint64_t rows = 0;
        size_t checked_joints = 0, checked_bodies = 0;
        while (std::getline(in, line)) {
            ++rows;
            const std::vector<std::string> f = fields(line);
            REQUIRE(f.size() == columns);
            if (std::stoull(f[0]) != uint64_t(frames - 1)) continue;
            const loco::CreatureId id = loco::CreatureId(std::stoul(f[2]));
            REQUIRE(f[3] == name(id));
            const loco::PoseView p = crowd.pose(id);
            const vec3 xyz(std::stof(f[7]), std::stof(f[8]), std::stof(f[9]));
            if (f[4] == "body") {
                const loco::BodyTransform& t = p.body[std::stoul(f[5])];
                REQUIRE(glm::length(xyz - t.position_ws) < 1e-5f);
                REQUIRE(std::abs(std::stof(f[10]) - t.orientation_ws.w) < 1e-6f);
                // The goal on segment 0 of the creature walking to one, else empty.
                if (f[5] == "0" && id == *a) {
                    REQUIRE(std::stof(f[18]) == Approx(3.0f));
                } else {
                    REQUIRE(f[16].empty());
                }
                ++checked_bodies;
            } else {
                REQUIRE(f[4] == "joint");
                const loco::LegPoseView leg = p.leg(std::stoul(f[5]));
                const size_t k = std::stoul(f[6]);
                REQUIRE(glm::length(xyz - leg.joints_ws[k]) < 1e-5f);
                REQUIRE(f[10].empty() == (k == leg.frames_ws.size()));
                if (k < leg.frames_ws.size())
                    REQUIRE(std::abs(std::stof(f[13]) - leg.frames_ws[k].z) < 1e-6f);
                REQUIRE(std::stof(f[14]) == Approx(leg.phase).margin(1e-5));
                REQUIRE(f[15] == (leg.in_stance ? "1" : "0"));
                ++checked_joints;
            }
        }
        REQUIRE(rows == record.rows());
        REQUIRE(checked_bodies > 2);
        REQUIRE(checked_joints > 40);
        fs::remove_all(dir);
    }
    SECTION("a record that cannot be created says where; one not saved leaves the old file") {
        const fs::path dir = scene::test::scratchDir("record-bad");
        PoseRecord missing;
        const Status st = missing.open((dir / "no-such-folder" / "r.csv").string());
        REQUIRE_FALSE(st.ok());
        CHECK(st.error().find("no-such-folder/r.csv") != std::string::npos);
        const std::string path = (dir / "r.csv").string();
        REQUIRE(writeFileAtomic(path, "old").ok());
        {
            const world::AnalyticGround ground = world::AnalyticGround::plane();
            loco::Crowd crowd(ground, loco::CrowdSettings{});
            PoseRecord unsaved;
            REQUIRE(unsaved.open(path).ok());
            unsaved.addFrame(0, 0.0, crowd, nullptr);
        }
        CHECK(*readFile(path) == "old");
        size_t files = 0;
        for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
        CHECK(files == 1);  // no temporary file left behind
        fs::remove_all(dir);
    }
}

namespace {

// A quad at height y over [x0, x1] × [z0, z1], facing up.
void addQuad(world::TriangleMesh& m, float y, float x0, float x1, float z0, float z1) {
    const uint32_t b = uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(),
                       {vec3(x0, y, z0), vec3(x1, y, z0), vec3(x1, y, z1), vec3(x0, y, z1)});
    m.triangles.push_back({b, b + 2, b + 1});
    m.triangles.push_back({b, b + 3, b + 2});
}

// A closed box.
void addBox(world::TriangleMesh& m, const vec3& lo, const vec3& hi) {
    const uint32_t b = uint32_t(m.positions.size());
    for (int k = 0; k < 8; ++k)
        m.positions.push_back(vec3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z));
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                             {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& f : faces) {
        m.triangles.push_back({b + uint32_t(f[0]), b + uint32_t(f[1]), b + uint32_t(f[2])});
        m.triangles.push_back({b + uint32_t(f[0]), b + uint32_t(f[2]), b + uint32_t(f[3])});
    }
}

}  // namespace

TEST_CASE("findLostCreatures under the terrain's overhangs", "[io][report][lost]") {
    auto spider = loadCreature(scene::test::sourcePath("assets/creatures/spider.json"));
    auto gait = loadGait(scene::test::sourcePath("assets/gaits/tripod.json"));
    REQUIRE((spider.ok() && gait.ok()));
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        Rng rng(seed);
        INFO("seed " << seed);
        // A street (y = 0) under a roof 4-6 m up: a closed slab, or a one-sided scan of it.
        const float roof = rng.uniform(4.0f, 6.0f);
        for (const bool closed : {true, false}) {
            world::TriangleMesh mesh;
            addQuad(mesh, 0.0f, -20, 20, -20, 20);
            if (closed)
                addBox(mesh, vec3(-10, roof, -10), vec3(10, roof + 0.5f, 10));
            else
                addQuad(mesh, roof, -10, 10, -10, 10);
            world::World w;
            REQUIRE(w.setTerrain(mesh).ok());
            w.commit();
            loco::Crowd crowd(w, loco::CrowdSettings{});
            const size_t n = 2 + rng.below(4);
            for (size_t i = 0; i < n; ++i)
                REQUIRE(crowd
                            .spawn(*spider, *gait,
                                   {vec3(rng.uniform(-8, 8), 0, rng.uniform(-8, 8)), 0.0f,
                                    vec3(0, 1, 0)})
                            .ok());
            crowd.step(1.0f / 60.0f);
            const world::Bounds bounds = mesh.bounds();
            CHECK(countLostCreatures(crowd, w, bounds, world::World::kTerrainId) == 0);
        }
        // Feet inside a closed block of terrain: sunk.
        world::TriangleMesh block;
        addQuad(block, 0.0f, -20, 20, -20, 20);
        world::World w;
        REQUIRE(w.setTerrain(block).ok());
        w.commit();
        loco::Crowd crowd(w, loco::CrowdSettings{});
        REQUIRE(crowd.spawn(*spider, *gait, {vec3(0), 0.0f, vec3(0, 1, 0)}).ok());
        crowd.step(1.0f / 60.0f);
        // (A closed block that the ground's surface does not run through.)
        world::TriangleMesh solid;
        addBox(solid, vec3(-5, -1, -5), vec3(5, rng.uniform(0.3f, 2.0f), 5));
        world::World inside;
        REQUIRE(inside.setTerrain(solid).ok());
        inside.commit();
        const auto lost =
            findLostCreatures(crowd, inside, solid.bounds(), world::World::kTerrainId);
        REQUIRE(lost.size() == 1);
        CHECK(lost[0].reason == LostReason::kSunk);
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
