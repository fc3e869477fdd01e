#pragma once
// A shipped creature (assets/creatures/NAME.json) with its default gait, loaded through
// tarsus::io, for the locomotion tests that walk real creatures.

#include <catch2/catch.hpp>

#include <string>

#include "tarsus/io/assets.h"
#include "tarsus/io/creature_file.h"
#include "tarsus/locomotion/gait_desc.h"
#include "tarsus/locomotion/morphology.h"

namespace tarsus::loco::test {

struct Shipped {
    CreatureDesc creature;
    GaitDesc gait;
};

inline Shipped loadShipped(const std::string& name) {
    const std::string assets = std::string(TARSUS_SOURCE_DIR) + "/assets";
    auto c = io::loadCreature(assets + "/creatures/" + name + ".json");
    INFO(name << ": " << (c.ok() ? std::string() : c.error()));
    REQUIRE(c.ok());
    auto g = io::loadGaitRef(c->default_gait, assets, assets);
    INFO(c->default_gait << ": " << (g.ok() ? std::string() : g.error()));
    REQUIRE(g.ok());
    return {*c, *g};
}

}  // namespace tarsus::loco::test
