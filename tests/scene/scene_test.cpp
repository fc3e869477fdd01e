#include "tarsus/scene/scene.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "tarsus/core/atomic_file.h"
#include "tarsus/core/rng.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/scene/assets.h"
#include "tarsus/world/analytic_ground.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::scene;
using tarsus::scene::test::contains;
using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

const std::string kAssets = scene::test::sourcePath("assets");

SceneDesc randomScene(uint64_t seed) {
    Rng rng(seed);
    SceneDesc s;
    s.name = "scene-" + std::to_string(seed);
    s.seed = rng.nextU64() >> 2;
    if (rng.below(3) == 0) {
        s.terrain.mesh_path = "meshes/ground-" + std::to_string(seed) + ".obj";
        s.terrain.up = rng.below(2) ? world::UpAxis::kZ : world::UpAxis::kY;
        s.terrain.scale = rng.uniform(0.01f, 100.0f);
    } else {
        s.terrain.procedural = world::defaultTerrainSettings(world::TerrainKind(rng.below(7)));
        s.terrain.procedural.seed = rng.nextU64() >> 2;
        s.terrain.procedural.size_m = rng.uniform(1.0f, 500.0f);
        s.terrain.procedural.cells = 1 + int(rng.below(1000));
        if (rng.below(2)) s.terrain.procedural.hills_amplitude_m = rng.uniform(0.0f, 5.0f);
        if (rng.below(2)) s.terrain.procedural.stair_count = 1 + int(rng.below(20));
        if (rng.below(2)) s.terrain.procedural.gap_depth_m = rng.uniform(0.1f, 5.0f);
    }
    const uint32_t n_obs = rng.below(6);
    for (uint32_t i = 0; i < n_obs; ++i) {
        SceneObstacle ob;
        ob.name = rng.below(2) ? "obstacle " + std::to_string(i) : "";
        ob.shape = world::ObstacleShape(rng.below(3));
        ob.size_m =
            vec3(rng.uniform(0.01f, 3.0f), rng.uniform(0.01f, 3.0f), rng.uniform(0.01f, 3.0f));
        ob.radius_m = rng.uniform(0.01f, 2.0f);
        ob.axis_length_m = rng.uniform(0.0f, 2.0f);
        ob.position_ws = vec3(rng.uniform(-20, 20), rng.uniform(0, 3), rng.uniform(-20, 20));
        ob.yaw_rad = rng.below(2) ? rng.uniform(-kPi, kPi) : 0.0f;
        ob.tag = rng.below(2) ? world::SurfaceTag::kForbidden : world::SurfaceTag::kWalkable;
        switch (rng.below(4)) {
            case 0: break;
            case 1:
                ob.motion.kind = world::MotionKind::kBackAndForth;
                ob.motion.amplitude_ws = rng.unitVector() * rng.uniform(0.1f, 3.0f);
                ob.motion.period_s = rng.uniform(0.5f, 20.0f);
                break;
            case 2:
                ob.motion.kind = world::MotionKind::kRotation;
                ob.motion.axis_ws = rng.unitVector();
                ob.motion.angular_speed_rad_s = rng.uniform(-3.0f, 3.0f);
                break;
            default:
                ob.motion.kind = world::MotionKind::kPath;
                for (uint32_t k = 0, m = 2 + rng.below(4); k < m; ++k)
                    ob.motion.path_ws.push_back(rng.unitVector() * 5.0f);
                ob.motion.speed_m_s = rng.uniform(0.0f, 2.0f);
                ob.motion.loop = rng.below(2) == 0;
                break;
        }
        s.obstacles.push_back(ob);
    }
    const uint32_t n_sp = rng.below(5);
    for (uint32_t i = 0; i < n_sp; ++i) {
        SceneSpawn sp;
        sp.creature = rng.below(2) ? "spider" : "../creatures/custom.json";
        if (rng.below(2)) sp.gait = "wave";
        sp.position_ws = vec3(rng.uniform(-20, 20), rng.uniform(-1, 1), rng.uniform(-20, 20));
        sp.place_on_ground = rng.below(4) != 0;
        if (rng.below(2)) sp.heading_rad = rng.uniform(-kPi, kPi);
        sp.count = 1 + int(rng.below(50));
        sp.spacing_m = rng.below(2) ? rng.uniform(0.1f, 2.0f) : 0.0f;
        if (rng.below(2)) {
            sp.goal_ws = rng.unitVector() * 10.0f;
        } else {
            for (uint32_t k = 0, m = rng.below(4); k < m; ++k)
                sp.path_ws.push_back(rng.unitVector());
        }
        s.spawns.push_back(sp);
    }
    s.camera.position_ws = rng.unitVector() * 20.0f;
    s.camera.target_ws = rng.unitVector();
    return s;
}

std::string sceneError(const std::string& text) {
    auto r = parseScene(text, "park.json");
    return r.ok() ? std::string("(loaded)") : r.error();
}

const char* kSmall = R"({
  "terrain": {"kind": "flat", "size": 20, "cells": 4},
  "obstacles": [{"shape": "box", "size": [1, 0.2, 1], "position": [3, 0.1, 0], "tag": "walkable"}],
  "spawns": [{"creature": "ant", "count": 4, "position": [0, 0, 0], "goal": [0, 0, 3]}]
})";

}  // namespace

TEST_CASE("sceneToJson and parseScene round trip", "[io][scene][property]") {
    SECTION("load(save(x)) == x for random scenes") {
        for (uint64_t seed = 1; seed <= 300; ++seed) {
            const SceneDesc s = randomScene(seed);
            const std::string text = sceneToJson(s);
            Warnings w;
            auto back = parseScene(text, "random.json", &w);
            CAPTURE(seed, back.ok() ? std::string() : back.error());
            REQUIRE(back.ok());
            REQUIRE(w.empty());
            REQUIRE(sameScene(*back, s));
            REQUIRE(sceneToJson(*back) == text);
        }
    }
    SECTION("saving through a file; a refused save keeps the old file") {
        const fs::path dir = scene::test::scratchDir("scene-rt");
        const std::string path = (dir / "s.json").string();
        const SceneDesc s = randomScene(5);
        REQUIRE(saveScene(s, path).ok());
        REQUIRE(sameScene(*loadScene(path), s));
        SceneDesc bad = s;
        bad.spawns.push_back(SceneSpawn{});  // no creature
        REQUIRE_FALSE(saveScene(bad, path).ok());
        REQUIRE(sameScene(*loadScene(path), s));
        fs::remove_all(dir);
    }
}

TEST_CASE("parseScene reads the file form", "[io][scene]") {
    SECTION("defaults, base folder and name from the file") {
        auto s = parseScene(kSmall, "some/where/park.json");
        REQUIRE(s.ok());
        REQUIRE(s->name == "park");
        REQUIRE(s->base_dir == "some/where");
        REQUIRE(s->terrain.procedural.kind == world::TerrainKind::kFlat);
        REQUIRE(s->terrain.procedural.size_m == 20.0f);
        REQUIRE(s->obstacles.size() == 1);
        REQUIRE(s->obstacles[0].size_m == vec3(1, 0.2f, 1));
        REQUIRE(s->spawns[0].count == 4);
        REQUIRE(s->spawns[0].goal_ws == vec3(0, 0, 3));
        REQUIRE(s->spawns[0].place_on_ground);
    }
    SECTION("a mesh terrain with up axis and scale") {
        auto s = parseScene(
            R"({"terrain": {"mesh": "../terrains/a.obj", "up": "z", "scale": 0.5}})", "x.json");
        REQUIRE(s.ok());
        REQUIRE(s->terrain.mesh_path == "../terrains/a.obj");
        REQUIRE(s->terrain.up == world::UpAxis::kZ);
        REQUIRE(s->terrain.scale == 0.5f);
    }
    SECTION("unknown keys are warned about by path") {
        Json j = Json::parse(kSmall);
        j["spawns"][0]["cuont"] = 3;
        j["terrain"]["params"] = {{"hills_amp", 1}};
        Warnings w;
        REQUIRE(parseScene(j.dump(), "park.json", &w).ok());
        REQUIRE(w.size() == 2);
        CAPTURE(w);
        REQUIRE(std::count(w.begin(), w.end(),
                           "park.json: spawns[0].cuont: unknown key, ignored") == 1);
        REQUIRE(std::count(w.begin(), w.end(),
                           "park.json: terrain.params.hills_amp: unknown key, ignored") == 1);
    }
}

TEST_CASE("parseScene rejects bad input with one-line errors", "[io][scene][errors]") {
    struct Case {
        const char* what;
        std::string text;
        std::string part;
    };
    auto with = [](auto&& edit) {
        Json j = Json::parse(kSmall);
        edit(j);
        return j.dump();
    };
    const std::vector<Case> cases = {
        {"empty file", "", "park.json: expected a JSON object, got an empty file"},
        {"malformed JSON", "{\"terrain\": {", "park.json: terrain: invalid JSON (line 1"},
        {"missing terrain", "{}", "park.json: terrain: required field missing"},
        {"unknown terrain kind", with([](Json& j) { j["terrain"]["kind"] = "moon"; }),
         "park.json: terrain.kind: must be \"flat\", \"hills\", \"ramp\", \"stairs\", "
         "\"boulders\", "
         "\"gaps\" or \"playground\", got string \"moon\""},
        {"both kind and mesh", with([](Json& j) { j["terrain"]["mesh"] = "a.obj"; }),
         "park.json: terrain: give either \"kind\" (procedural) or \"mesh\", not both"},
        {"bad up axis", R"({"terrain": {"mesh": "a.obj", "up": "x"}})",
         "park.json: terrain.up: must be \"y\" or \"z\", got string \"x\""},
        {"zero scale", R"({"terrain": {"mesh": "a.obj", "scale": 0}})",
         "park.json: terrain.scale: must be > 0, got 0"},
        {"terrain size NaN", with([](Json& j) { j["terrain"]["size"] = "NaN"; }),
         "park.json: terrain.size: must be a number, got string \"NaN\""},
        {"obstacles not an array", with([](Json& j) { j["obstacles"] = Json::object(); }),
         "park.json: obstacles: must be an array, got an object"},
        {"unknown shape", with([](Json& j) { j["obstacles"][0]["shape"] = "cone"; }),
         "park.json: obstacles[0].shape: must be \"box\", \"sphere\" or \"capsule\", got string "
         "\"cone\""},
        {"box without size", with([](Json& j) { j["obstacles"][0].erase("size"); }),
         "park.json: obstacles[0].size: required field missing"},
        {"negative box size", with([](Json& j) { j["obstacles"][0]["size"][1] = -0.2; }),
         "park.json: obstacles[0].size[1]: must be > 0, got -0.2"},
        {"sphere without radius", with([](Json& j) { j["obstacles"][0]["shape"] = "sphere"; }),
         "park.json: obstacles[0].radius: required field missing"},
        {"unknown tag", with([](Json& j) { j["obstacles"][0]["tag"] = "lava"; }),
         "park.json: obstacles[0].tag: must be \"walkable\" or \"forbidden\", got string \"lava\""},
        {"unknown motion", with([](Json& j) {
             j["obstacles"][0]["motion"] = {{"kind", "wobble"}};
         }),
         "park.json: obstacles[0].motion.kind: must be \"static\", \"back_and_forth\", "
         "\"rotation\" "
         "or \"path\", got string \"wobble\""},
        {"path motion with one point", with([](Json& j) {
             j["obstacles"][0]["motion"] = {{"kind", "path"}, {"path", {{0, 0, 0}}}};
         }),
         "park.json: obstacles[0].motion.path: must hold at least 2 points for \"path\", got 1"},
        {"back and forth without amplitude", with([](Json& j) {
             j["obstacles"][0]["motion"] = {{"kind", "back_and_forth"}};
         }),
         "park.json: obstacles[0].motion.amplitude: required field missing"},
        {"zero period", with([](Json& j) {
             j["obstacles"][0]["motion"] = {
                 {"kind", "back_and_forth"}, {"amplitude", {1, 0, 0}}, {"period_s", 0}};
         }),
         "park.json: obstacles[0].motion.period_s: must be > 0, got 0"},
        {"spawn without creature", with([](Json& j) { j["spawns"][0].erase("creature"); }),
         "park.json: spawns[0].creature: required field missing"},
        {"zero count", with([](Json& j) { j["spawns"][0]["count"] = 0; }),
         "park.json: spawns[0].count: must be an integer in [1, 100000], got 0"},
        {"goal and path", with([](Json& j) {
             j["spawns"][0]["path"] = {{1, 0, 1}};
         }),
         "park.json: spawns[0]: give either \"goal\" or \"path\", not both"},
        {"bad path point", with([](Json& j) {
             j["spawns"][0].erase("goal");
             j["spawns"][0]["path"] = {{1, 0, 1}, {1, 0}};
         }),
         "park.json: spawns[0].path[1]: must be an array of 3 numbers [x, y, z], got an array of "
         "2"},
        {"huge number", R"({"terrain": {"kind": "flat", "size": 1e999}})",
         "park.json: terrain.size: must be a finite number, got 1e999"},
    };
    for (const Case& c : cases) {
        SECTION(c.what) {
            const std::string e = sceneError(c.text);
            CAPTURE(e);
            REQUIRE(e.find('\n') == std::string::npos);
            REQUIRE(contains(e, c.part));
        }
    }
}

TEST_CASE("buildWorld and spawnScene", "[io][scene][world]") {
    SECTION("a small scene: terrain, obstacle and a grid of creatures walking to offset goals") {
        auto s = parseScene(kSmall, "park.json");
        REQUIRE(s.ok());
        auto w = buildWorld(*s);
        REQUIRE(w.ok());
        REQUIRE(w->obstacle_ids.size() == 1);
        // The crate's top is hit from above, the ground elsewhere.
        REQUIRE(w->world->groundBelow(vec3(3, 0, 0), vec3(0, 1, 0), 5, 5).point_ws.y ==
                Approx(0.2f).margin(1e-4));
        REQUIRE(w->world->groundBelow(vec3(-3, 0, 0), vec3(0, 1, 0), 5, 5).point_ws.y ==
                Approx(0.0f).margin(1e-4));
        loco::Crowd crowd(*w->world, loco::CrowdSettings{});
        auto ids = spawnScene(*s, crowd, *w->world, kAssets);
        CAPTURE(ids.ok() ? std::string() : ids.error());
        REQUIRE(ids.ok());
        REQUIRE(ids->size() == 4);
        REQUIRE(crowd.size() == 4);
        // A 2 x 2 grid around the spawn point, every creature facing its goal (+z).
        for (loco::CreatureId id : *ids) {
            const vec3 p = crowd.position(id);
            REQUIRE(std::abs(p.x) > 0.01f);
            REQUIRE(std::abs(p.z) > 0.01f);
            REQUIRE(std::abs(p.x) < 1.0f);
            REQUIRE(crowd.heading(id) == Approx(0.0f).margin(1e-4));
        }
        for (int i = 0; i < 120; ++i) crowd.step(1.0f / 60.0f);
        for (loco::CreatureId id : *ids) REQUIRE(crowd.position(id).z > 0.0f);
    }
    SECTION("a mesh terrain resolves relative to the scene file, with up axis and scale") {
        const fs::path dir = scene::test::scratchDir("scene-mesh");
        fs::create_directories(dir / "meshes");
        {
            // A 20 m square at file z = 0.5 (z up).
            std::ofstream f(dir / "meshes" / "ground.obj");
            f << "v -10 -10 0.5\nv 10 -10 0.5\nv 10 10 0.5\nv -10 10 0.5\nf 1 2 3\nf 1 3 4\n";
        }
        const std::string scene_path = (dir / "s.json").string();
        REQUIRE(writeFileAtomic(scene_path,
                                R"({"terrain": {"mesh": "meshes/ground.obj", "up": "z", "scale": 2},
                                    "spawns": [{"creature": "spider", "position": [1, 0, 1]}]})")
                    .ok());
        auto s = loadScene(scene_path);
        REQUIRE(s.ok());
        auto w = buildWorld(*s);
        CAPTURE(w.ok() ? std::string() : w.error());
        REQUIRE(w.ok());
        const world::RayHit hit = w->world->groundBelow(vec3(15, 0, 15), vec3(0, 1, 0), 10, 10);
        REQUIRE(hit.hit);
        REQUIRE(hit.point_ws.y == Approx(1.0f));
        REQUIRE(w->terrain_bounds.max_ws.x == Approx(20.0f));
        loco::Crowd crowd(*w->world, loco::CrowdSettings{});
        REQUIRE(spawnScene(*s, crowd, *w->world, kAssets).ok());
        REQUIRE(crowd.size() == 1);
        fs::remove_all(dir);
    }
    SECTION("errors name the scene, the path and the cause") {
        Json j = Json::parse(kSmall);
        j["terrain"]["params"] = {{"hills_octaves", 40}};
        auto s = parseScene(j.dump(), "park.json");
        REQUIRE(s.ok());
        auto w = buildWorld(*s);
        REQUIRE_FALSE(w.ok());
        CAPTURE(w.error());
        REQUIRE(contains(w.error(), "park.json: terrain.params.hills_octaves: must be in [1"));

        auto m = parseScene(R"({"terrain": {"mesh": "nowhere.obj"}})", "dir/park.json");
        REQUIRE(m.ok());
        auto wm = buildWorld(*m);
        REQUIRE_FALSE(wm.ok());
        CAPTURE(wm.error());
        REQUIRE(contains(wm.error(), "dir/park.json: terrain.mesh: dir/nowhere.obj"));

        j = Json::parse(kSmall);
        j["spawns"].push_back({{"creature", "dragon"}, {"position", {0, 0, 0}}});
        auto sc = parseScene(j.dump(), "park.json");
        auto ws = buildWorld(*sc);
        REQUIRE(ws.ok());
        loco::Crowd crowd(*ws->world, loco::CrowdSettings{});
        auto ids = spawnScene(*sc, crowd, *ws->world, kAssets);
        REQUIRE_FALSE(ids.ok());
        CAPTURE(ids.error());
        REQUIRE(
            contains(ids.error(), "park.json: spawns[1].creature: unknown creature \"dragon\""));

        j = Json::parse(kSmall);
        j["spawns"][0]["position"] = {500, 0, 0};
        sc = parseScene(j.dump(), "park.json");
        ws = buildWorld(*sc);
        loco::Crowd crowd2(*ws->world, loco::CrowdSettings{});
        ids = spawnScene(*sc, crowd2, *ws->world, kAssets);
        REQUIRE_FALSE(ids.ok());
        REQUIRE(contains(ids.error(), "park.json: spawns[0].position: no ground under"));

        j = Json::parse(kSmall);
        j["spawns"][0]["gait"] = "trot";
        sc = parseScene(j.dump(), "park.json");
        ws = buildWorld(*sc);
        loco::Crowd crowd3(*ws->world, loco::CrowdSettings{});
        ids = spawnScene(*sc, crowd3, *ws->world, kAssets);
        REQUIRE_FALSE(ids.ok());
        REQUIRE(contains(ids.error(), "park.json: spawns[0].gait: unknown gait \"trot\""));
    }
}

TEST_CASE("spawnScene keeps a group off the foot of a wall beside it", "[io][scene][spawn]") {
    // A tall walkable block (1 m, far more than half a spider's leg) beside a group: no
    // member is placed within (about) a third of the spacing of its walls, where its legs
    // would start inside them; none on its top (not connected); every member once.
    auto spider = loadCreatureRef("spider", ".", kAssets);
    REQUIRE(spider.ok());
    const float diameter = footprintDiameter(*spider);
    int moved = 0;
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        Rng rng(seed * 7u + 1u);
        INFO("seed " << seed);
        world::AnalyticGround ground = world::AnalyticGround::plane();
        const float x0 = rng.uniform(-1.0f, 1.0f), w = rng.uniform(1.0f, 3.0f);
        ground.addBox(vec3(x0, 0, -2), vec3(x0 + w, 1.0f, 2), world::SurfaceTag::kWalkable);
        SceneDesc scene;
        SceneSpawn sp;
        sp.creature = "spider";
        sp.count = 9 + int(rng.below(40));
        const float spacing = 1.5f * diameter;
        // The group's centre on the ground, at most a row or two from the block.
        sp.position_ws = vec3(x0 - rng.uniform(0.4f, 2.0f) * spacing, 0, rng.uniform(-1, 1));
        scene.spawns.push_back(sp);
        loco::Crowd crowd(ground, loco::CrowdSettings{});
        auto ids = spawnScene(scene, crowd, ground, kAssets);
        CAPTURE(ids.ok() ? std::string() : ids.error());
        REQUIRE(ids.ok());
        REQUIRE(crowd.size() == size_t(sp.count));
        // The spot's ring of 16 samples keeps a wall's corner at 0.78 of its radius at
        // least (a face at 0.98).
        const float clear = 0.78f * spacing / 3.0f;
        for (size_t a = 0; a < ids->size(); ++a) {
            const vec3 p = crowd.position((*ids)[a]);
            CAPTURE(p.x, p.y, p.z);
            REQUIRE(p.y < 0.5f);  // on the ground, not the block's top
            // Horizontal distance to the block.
            const float dx = std::max({x0 - p.x, 0.0f, p.x - (x0 + w)});
            const float dz = std::max({-2.0f - p.z, 0.0f, p.z - 2.0f});
            CHECK(std::hypot(dx, dz) >= clear);
            for (size_t b = 0; b < a; ++b) {
                const vec3 q = crowd.position((*ids)[b]);
                REQUIRE(glm::length(vec2(p.x - q.x, p.z - q.z)) > 0.5f * spacing);
            }
        }
        // The block is in the way of the plain grid (the property is not vacuous).
        const int cols = int(std::ceil(std::sqrt(double(sp.count))));
        moved += sp.position_ws.x + 0.5f * spacing * float(cols - 1) > x0 - clear;
    }
    CHECK(moved >= 6);
}

TEST_CASE("spawnScene stands a group on the ground at its own height", "[io][scene][spawn]") {
    // A street under a roof 4-6 m up (a slab wider than the group, on pillars far away): the
    // group stands on the street, walking to a goal under the roof, which stays where it is.
    // A group whose position is above the roof stands on it.
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        Rng rng(seed);
        INFO("seed " << seed);
        world::AnalyticGround ground = world::AnalyticGround::plane();
        const float roof = rng.uniform(4.0f, 6.0f);
        ground.addBox(vec3(-15, roof, -15), vec3(15, roof + 0.3f, 15),
                      world::SurfaceTag::kWalkable);
        for (const bool on_roof : {false, true}) {
            SceneDesc scene;
            SceneSpawn sp;
            sp.creature = rng.below(2) ? "spider" : "ant";
            sp.count = 1 + int(rng.below(12));
            sp.position_ws =
                vec3(rng.uniform(-3, 3), on_roof ? roof + 1.0f : rng.uniform(-0.2f, 0.5f),
                     rng.uniform(-3, 3));
            const vec3 goal = sp.position_ws + vec3(rng.uniform(-4, 4), 0.0f, rng.uniform(-4, 4));
            sp.goal_ws = goal;
            scene.spawns.push_back(sp);
            loco::Crowd crowd(ground, loco::CrowdSettings{});
            auto ids = spawnScene(scene, crowd, ground, kAssets);
            REQUIRE(ids.ok());
            REQUIRE(ids->size() == size_t(sp.count));
            for (const loco::CreatureId id : *ids) {
                const float y = crowd.position(id).y;
                CAPTURE(on_roof, y);
                if (on_roof)
                    CHECK(y > roof);
                else
                    CHECK(y < 1.0f);
            }
            if (sp.count == 1) {
                vec3 target(0.0f);
                REQUIRE(crowd.walkTarget(ids->front(), &target));
                CHECK(glm::length(vec2(target.x - goal.x, target.z - goal.z)) < 1e-4f);
            }
        }
    }
}

TEST_CASE("spawnScene warns of a top speed the gait cannot reach", "[io][scene][spawn]") {
    // The shipped centipede asks 0.14 m/s of a metachronal gait that reaches about 0.144;
    // a copy of it asking 0.4 m/s is warned about, once, and the spider not at all.
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    const fs::path dir = scene::test::scratchDir("speed-warning");
    std::string text;
    {
        std::ifstream in(fs::path(kAssets) / "creatures" / "centipede.json");
        text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const size_t at = text.find("\"max_speed_mps\": 0.14");
    REQUIRE(at != std::string::npos);
    text.replace(at, std::string("\"max_speed_mps\": 0.14").size(), "\"max_speed_mps\": 0.4");
    const std::string fast = (dir / "fast-centipede.json").string();
    std::ofstream(fast) << text;
    SceneDesc scene;
    for (const std::string& c : {fast, std::string("spider"), fast}) {
        SceneSpawn sp;
        sp.creature = c;
        sp.position_ws = vec3(float(scene.spawns.size()) * 3.0f, 0, 0);
        scene.spawns.push_back(sp);
    }
    loco::Crowd crowd(ground, loco::CrowdSettings{});
    Warnings warnings;
    REQUIRE(spawnScene(scene, crowd, ground, kAssets, {}, &warnings).ok());
    REQUIRE(warnings.size() == 1);
    const std::string& w = warnings.front();
    CHECK(contains(w, "fast-centipede.json: limits.max_speed_mps: 0.4 m/s"));
    CHECK(contains(w, "reaches, 0.144 m/s"));
    CHECK(w.find('\n') == std::string::npos);
    auto centipede = loadCreatureRef(fast, ".", kAssets);
    auto gait = loadGaitRef(centipede->default_gait, ".", kAssets);
    REQUIRE((centipede.ok() && gait.ok()));
    CHECK(loco::reachableSpeed(*centipede, *gait) == Approx(0.1439).epsilon(1e-3));
    // Every shipped creature's file asks for a speed its default gait reaches.
    for (const char* name :
         {"spider", "ant", "beetle", "crab", "centipede", "harvestman", "robot5", "mite"}) {
        auto c = loadCreatureRef(name, ".", kAssets);
        auto g = loadGaitRef(c->default_gait, ".", kAssets);
        REQUIRE((c.ok() && g.ok()));
        INFO(name);
        CHECK(c->limits.max_speed_mps <= loco::reachableSpeed(*c, *g));
    }
}

TEST_CASE("spawnScene keeps a group out of a pit beside it", "[io][scene][spawn]") {
    // A plateau at height 0 over a floor at -3, cut by a crevasse across x: a group whose
    // grid would reach into the crevasse has no member down there, every member is
    // placed once, and goals beside the crevasse do not send anybody into it.
    auto spider = loadCreatureRef("spider", ".", kAssets);
    REQUIRE(spider.ok());
    const float diameter = footprintDiameter(*spider);
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        Rng rng(seed);
        INFO("seed " << seed);
        const float gap_lo = rng.uniform(-2.0f, 2.0f), gap_w = rng.uniform(1.5f, 4.0f);
        world::AnalyticGround ground = world::AnalyticGround::plane(vec3(0, 1, 0), -3.0f);
        ground.addBox(vec3(-60, -3, -60), vec3(gap_lo, 0, 60), world::SurfaceTag::kWalkable);
        ground.addBox(vec3(gap_lo + gap_w, -3, -60), vec3(60, 0, 60), world::SurfaceTag::kWalkable);
        SceneDesc scene;
        SceneSpawn sp;
        sp.creature = "spider";
        sp.count = 9 + int(rng.below(60));
        sp.spacing_m = rng.below(2) ? rng.uniform(1.0f, 2.0f) * diameter : 0.0f;
        const float spacing = sp.spacing_m > 0.0f ? sp.spacing_m : 1.5f * diameter;
        // The group's centre on the plateau, at most two rows from the crevasse's edge.
        sp.position_ws = vec3(gap_lo - rng.uniform(0.3f, 2.0f) * spacing, 0, rng.uniform(-5, 5));
        scene.spawns.push_back(sp);
        loco::Crowd crowd(ground, loco::CrowdSettings{});
        auto ids = spawnScene(scene, crowd, ground, kAssets);
        CAPTURE(ids.ok() ? std::string() : ids.error());
        REQUIRE(ids.ok());
        REQUIRE(crowd.size() == size_t(sp.count));
        for (size_t a = 0; a < ids->size(); ++a) {
            const vec3 p = crowd.position((*ids)[a]);
            CAPTURE(p.x, p.y, p.z);
            REQUIRE(p.y > -1.0f);  // standing on the plateau, not on the crevasse's floor
            for (size_t b = 0; b < a; ++b) {
                const vec3 q = crowd.position((*ids)[b]);
                REQUIRE(glm::length(vec2(p.x - q.x, p.z - q.z)) > 0.5f * spacing);
            }
        }
    }
    for (uint64_t seed = 1; seed <= 4; ++seed) {
        // Goals at the crevasse's edge: a group walking there stays on the plateau.
        Rng rng(100 + seed);
        INFO("goal seed " << seed);
        world::AnalyticGround ground = world::AnalyticGround::plane(vec3(0, 1, 0), -3.0f);
        ground.addBox(vec3(-60, -3, -60), vec3(0, 0, 60), world::SurfaceTag::kWalkable);
        ground.addBox(vec3(3, -3, -60), vec3(60, 0, 60), world::SurfaceTag::kWalkable);
        SceneDesc scene;
        SceneSpawn sp;
        sp.creature = "spider";
        sp.count = 9;
        sp.position_ws = vec3(-6.0f, 0, rng.uniform(-3, 3));
        sp.goal_ws = vec3(-rng.uniform(0.2f, 0.6f) * diameter, 0, sp.position_ws.z);
        scene.spawns.push_back(sp);
        loco::Crowd crowd(ground, loco::CrowdSettings{});
        auto ids = spawnScene(scene, crowd, ground, kAssets);
        REQUIRE(ids.ok());
        for (int f = 0; f < 60 * 20; ++f) crowd.step(1.0f / 60.0f);
        for (loco::CreatureId id : *ids) {
            const vec3 p = crowd.position(id);
            CAPTURE(p.x, p.y, p.z);
            REQUIRE(p.y > -1.0f);
            REQUIRE(p.x < 0.5f);
            REQUIRE(p.x > -3.0f);  // it did walk to its goal
        }
    }
}

TEST_CASE("loadScene on every shipped scene", "[io][scene][assets]") {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(scene::test::sourcePath("assets/scenes")))
        if (e.path().extension() == ".json") files.push_back(e.path().string());
    REQUIRE(files.size() >= 3);
    REQUIRE(fs::exists(scene::test::sourcePath("assets/scenes/playground.json")));
    for (const std::string& file : files) {
        SECTION(fs::path(file).stem().string()) {
            Warnings warnings;
            auto s = loadScene(file, &warnings);
            CAPTURE(file, s.ok() ? std::string() : s.error(), warnings);
            REQUIRE(s.ok());
            REQUIRE(warnings.empty());
            REQUIRE(sceneToJson(*s) == *readFile(file));
            auto w = buildWorld(*s);
            CAPTURE(w.ok() ? std::string() : w.error());
            REQUIRE(w.ok());
            loco::Crowd crowd(*w->world, loco::CrowdSettings{});
            auto ids = spawnScene(*s, crowd, *w->world, kAssets);
            CAPTURE(ids.ok() ? std::string() : ids.error());
            REQUIRE(ids.ok());
            size_t expected = 0;
            for (const SceneSpawn& sp : s->spawns) expected += size_t(sp.count);
            REQUIRE(crowd.size() == expected);
        }
    }
    SECTION("the playground has every shipped creature, crates of both tags and a mover") {
        auto s = loadScene(scene::test::sourcePath("assets/scenes/playground.json"));
        REQUIRE(s.ok());
        REQUIRE(s->terrain.procedural.kind == world::TerrainKind::kPlayground);
        for (const auto& e : fs::directory_iterator(scene::test::sourcePath("assets/creatures"))) {
            const std::string name = e.path().stem().string();
            CAPTURE(name);
            REQUIRE(std::any_of(s->spawns.begin(), s->spawns.end(),
                                [&](const SceneSpawn& sp) { return sp.creature == name; }));
        }
        auto has = [&](auto pred) {
            return std::any_of(s->obstacles.begin(), s->obstacles.end(), pred);
        };
        REQUIRE(has([](const SceneObstacle& o) { return o.tag == world::SurfaceTag::kWalkable; }));
        REQUIRE(has([](const SceneObstacle& o) { return o.tag == world::SurfaceTag::kForbidden; }));
        REQUIRE(has([](const SceneObstacle& o) {
            return o.tag == world::SurfaceTag::kWalkable &&
                   o.motion.kind != world::MotionKind::kStatic;
        }));
    }
}

TEST_CASE("findAssetsDir and creature references", "[io][assets]") {
    SECTION("an explicit folder wins; a folder without creatures/ is refused") {
        REQUIRE(*findAssetsDir(kAssets) == fs::path(kAssets).lexically_normal().string());
        const fs::path dir = scene::test::scratchDir("no-assets");
        auto r = findAssetsDir(dir.string());
        REQUIRE_FALSE(r.ok());
        REQUIRE(contains(r.error(), "not an assets folder"));
        fs::remove_all(dir);
    }
    SECTION("TARSUS_ASSETS is used when no folder is given") {
        ::setenv("TARSUS_ASSETS", kAssets.c_str(), 1);
        auto r = findAssetsDir();
        ::unsetenv("TARSUS_ASSETS");
        REQUIRE(r.ok());
        REQUIRE(*r == fs::path(kAssets).lexically_normal().string());
    }
    SECTION("names resolve in the assets folder, files against the base folder") {
        REQUIRE_FALSE(isFileReference("spider"));
        REQUIRE(isFileReference("spider.json"));
        REQUIRE(isFileReference("my/spider"));
        REQUIRE(creaturePath("ant", "scenes", "A") == "A/creatures/ant.json");
        REQUIRE(creaturePath("../c/ant.json", "scenes/x", "A") == "scenes/c/ant.json");
        REQUIRE(gaitPath("wave", "s", "A") == "A/gaits/wave.json");
        auto c = loadCreatureRef("spider", ".", kAssets);
        REQUIRE(c.ok());
        REQUIRE(c->legs.size() == 8);
        auto bad = loadCreatureRef("dragon", ".", kAssets);
        REQUIRE_FALSE(bad.ok());
        REQUIRE(contains(bad.error(), "unknown creature \"dragon\""));
        REQUIRE(contains(bad.error(), "spider"));  // lists the known names
    }
}
