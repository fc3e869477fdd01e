#pragma once
// A shipped creature (assets/creatures/NAME.json) with its default gait, loaded through
// tarsus::scene, and a flat Embree world, for the locomotion tests that walk real creatures.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <memory>
#include <string>

#include "tarsus/scene/assets.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/locomotion/gait_desc.h"
#include "tarsus/locomotion/morphology.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

namespace tarsus::loco::test {

struct Shipped {
    CreatureDesc creature;
    GaitDesc gait;
};

// The assets the shipped-creature tests load: TARSUS_ASSETS when set (as tarsus-sim
// reads it, so that an edited copy of the assets can be swept with a built test binary),
// else the source tree's.
inline std::string shippedAssetsDir() {
    const char* env = std::getenv("TARSUS_ASSETS");
    return env && *env ? std::string(env) : std::string(TARSUS_SOURCE_DIR) + "/assets";
}

inline Shipped loadShipped(const std::string& name) {
    const std::string assets = shippedAssetsDir();
    auto c = scene::loadCreature(assets + "/creatures/" + name + ".json");
    INFO(name << ": " << (c.ok() ? std::string() : c.error()));
    REQUIRE(c.ok());
    auto g = scene::loadGaitRef(c->default_gait, assets, assets);
    INFO(c->default_gait << ": " << (g.ok() ? std::string() : g.error()));
    REQUIRE(g.ok());
    return {*c, *g};
}

// A flat terrain of size_m x size_m in an uncommitted World (add obstacles, then commit).
inline std::unique_ptr<world::World> flatWorld(float size_m) {
    world::TerrainSettings ts;
    ts.kind = world::TerrainKind::kFlat;
    ts.size_m = size_m;
    ts.cells = 8;
    auto terrain = world::Terrain::generate(ts);
    REQUIRE(terrain.ok());
    auto w = std::make_unique<world::World>();
    REQUIRE(w->setTerrain(terrain->mesh()).ok());
    return w;
}

}  // namespace tarsus::loco::test
