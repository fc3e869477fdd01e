// gltf::addSceneGeometry: the playground's terrain and obstacles in a recording, the
// moving ones animated: validated by Khronos, and every obstacle where the world had it
// at every sampled frame, as assimp reads the file.

#include <catch2/catch.hpp>

#include "readers.h"
#include "tarsus/gltf/recorder.h"
#include "tarsus/gltf/scene_export.h"
#include "tarsus/scene/scene.h"
#include "walk.h"

using namespace tarsus;
using namespace tarsus::gltf;
using namespace tarsus::gltf::test;

TEST_CASE("addSceneGeometry writes the terrain and animates the moving obstacles",
          "[gltf][scene]") {
    auto desc = scene::loadScene(std::string(TARSUS_SOURCE_DIR) + "/assets/scenes/playground.json");
    REQUIRE(desc.ok());
    auto built = scene::buildWorld(*desc);
    REQUIRE(built.ok());
    world::World& world = *built->world;
    size_t moving = 0;
    for (const auto& ob : desc->obstacles) moving += ob.motion.kind != world::MotionKind::kStatic;
    REQUIRE(moving >= 2);
    for (float fps : {0.0f, 20.0f}) {
        SECTION(fps > 0.0f ? "sampled at 20 Hz" : "every frame") {
            const std::string path = outDir() + "/scene-" + std::to_string(int(fps)) + ".glb";
            loco::Crowd crowd(world, {});
            REQUIRE(crowd
                        .spawn(shippedCreature("beetle"), shippedGait("tripod"),
                               {desc->spawns.front().position_ws, 0.0f, vec3(0, 1, 0)})
                        .ok());
            ExportSettings s;
            s.sample_hz = fps;
            Recorder rec(s);
            rec.start(path);
            REQUIRE(addSceneGeometry(rec, *desc, *built).ok());
            std::vector<double> times;
            std::vector<std::vector<mat4>> xf;  // per recorded frame, per obstacle
            for (int f = 0; f <= 120; ++f) {
                const double t = f / 60.0;
                world.update(float(t));
                world.commit();
                if (f > 0) crowd.step(1.0f / 60.0f);
                const size_t before = rec.frames();
                rec.recordFrame(crowd, t, &world);
                if (rec.frames() == before) continue;
                times.push_back(t);
                xf.emplace_back();
                for (uint32_t id : built->obstacle_ids)
                    xf.back().push_back(world.geometryTransform(id));
            }
            CHECK(rec.frames() == (fps > 0.0f ? 41u : 121u));
            auto st = rec.stop();
            INFO((st.ok() ? std::string() : st.error()));
            REQUIRE(st.ok());
            const Validation v = khronosValidate(path);
            INFO(v.text);
            CHECK(v.errors == 0);
            CHECK(v.warnings == 0);
            const AssimpFile af(path);
            REQUIRE(af.nodes.count("terrain") == 1);
            float worst = 0.0f;
            size_t animated = 0;
            for (size_t i = 0; i < desc->obstacles.size(); ++i) {
                const auto& ob = desc->obstacles[i];
                const std::string name =
                    "obstacle_" + std::to_string(i) + (ob.name.empty() ? "" : "_" + ob.name);
                REQUIRE(af.nodes.count(name) == 1);
                animated += af.channels.count(name);
                for (size_t f = 0; f < times.size(); ++f) {
                    // The obstacle's origin and a point a metre out along its local x
                    // (which a spinning obstacle moves).
                    const mat4& m = xf[f][i];
                    worst = std::max(worst, glm::length(af.position(name, times[f]) - vec3(m[3])));
                    const vec3 out = vec3(m * vec4(1.0f, 0.0f, 0.0f, 1.0f));
                    worst = std::max(worst,
                                     glm::length(af.position(name, times[f], vec3(1, 0, 0)) - out));
                }
            }
            INFO("worst obstacle origin error " << worst * 1e3f << " mm");
            CHECK(animated == moving);
            CHECK(worst < 1e-4f);
        }
    }
}
