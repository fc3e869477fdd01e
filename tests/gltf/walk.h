#pragma once
// A short walk of a few creatures on flat analytic ground, recorded to glTF while the
// expected joint positions of every frame are kept, for the readers to be checked against.

#include <catch2/catch.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tarsus/core/rng.h"
#include "tarsus/gltf/recorder.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/scene/assets.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/world/analytic_ground.h"

namespace tarsus::gltf::test {

inline std::string outDir() {
    const std::filesystem::path d = std::filesystem::temp_directory_path() / "tarsus-gltf-tests";
    std::filesystem::create_directories(d);
    return d.string();
}

inline loco::CreatureDesc shippedCreature(const std::string& name) {
    auto c =
        scene::loadCreature(std::string(TARSUS_SOURCE_DIR) + "/assets/creatures/" + name + ".json");
    INFO(name << ": " << (c.ok() ? std::string() : c.error()));
    REQUIRE(c.ok());
    return *c;
}

inline loco::GaitDesc shippedGait(const std::string& name) {
    const std::string assets = std::string(TARSUS_SOURCE_DIR) + "/assets";
    auto g = scene::loadGaitRef(name, assets, assets);
    INFO(name << ": " << (g.ok() ? std::string() : g.error()));
    REQUIRE(g.ok());
    return *g;
}

/// One creature's pose in one frame, as tarsus had it.
struct PoseSample {
    std::vector<vec3> body_ws;               ///< per body segment. unit: meter
    std::vector<std::vector<vec3>> legs_ws;  ///< per leg: hip, joints, foot. unit: meter
    std::vector<uint8_t> stance;             ///< per leg: planted
};

struct Walk {
    std::vector<double> times_s;                 ///< per recorded frame
    std::vector<loco::CreatureId> ids;           ///< in spawn order
    std::vector<std::string> names;              ///< node prefix of each ("spider_0")
    std::vector<std::vector<PoseSample>> poses;  ///< [frame][creature]
    ExportStats stats;
};

/// Spawns `creatures` side by side, walks them `frames` frames at 60 Hz toward random
/// goals ahead and records them. `before_frame(f, crowd)` may change the crowd.
template <class BeforeFrame>
Walk recordWalk(const std::vector<std::pair<loco::CreatureDesc, loco::GaitDesc>>& creatures,
                uint64_t seed, int frames, const std::string& path, const ExportSettings& settings,
                BeforeFrame before_frame,
                const std::vector<std::shared_ptr<const RigBinding>>& rigs = {}) {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    loco::CrowdSettings cs;
    cs.seed = seed;
    loco::Crowd crowd(ground, cs);
    Rng rng(seed);
    Recorder rec(settings);
    rec.start(path);
    Walk w;
    float x = 0.0f;
    for (size_t i = 0; i < creatures.size(); ++i) {
        const auto& [c, g] = creatures[i];
        auto id = crowd.spawn(c, g, {vec3(x, 0.0f, 0.0f), rng.uniform(-0.5f, 0.5f), vec3(0, 1, 0)});
        INFO((id.ok() ? std::string() : id.error()));
        REQUIRE(id.ok());
        crowd.setGoal(*id, vec3(x + rng.uniform(-2.0f, 2.0f), 0.0f, rng.uniform(3.0f, 6.0f)));
        if (i < rigs.size() && rigs[i]) rec.bindRig(*id, rigs[i]);
        w.ids.push_back(*id);
        w.names.push_back(c.name + "_" + std::to_string(*id));
        x += 1.5f;
    }
    auto sample = [&](double t) {
        rec.recordFrame(crowd, t, &ground);
        w.times_s.push_back(t);
        std::vector<PoseSample> frame;
        for (loco::CreatureId id : w.ids) {
            PoseSample s;
            if (crowd.contains(id)) {
                const loco::PoseView p = crowd.pose(id);
                for (const auto& b : p.body) s.body_ws.push_back(b.position_ws);
                for (size_t l = 0; l < p.leg_count; ++l) {
                    const loco::LegPoseView leg = p.leg(l);
                    s.legs_ws.emplace_back(leg.joints_ws.begin(), leg.joints_ws.end());
                    s.stance.push_back(leg.in_stance);
                }
            }
            frame.push_back(std::move(s));
        }
        w.poses.push_back(std::move(frame));
    };
    sample(0.0);
    for (int f = 1; f <= frames; ++f) {
        before_frame(f, crowd);
        crowd.step(1.0f / 60.0f);
        sample(f / 60.0);
    }
    auto st = rec.stop();
    INFO((st.ok() ? std::string() : st.error()));
    REQUIRE(st.ok());
    w.stats = *st;
    return w;
}

}  // namespace tarsus::gltf::test
