// Every shipped creature and gait loads, validates and is physically sensible: rest
// stances reachable, feet on the ground under the body, the roster the README lists.

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <set>

#include "tarsus/core/atomic_file.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::scene;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> jsonFiles(const std::string& folder) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(scene::test::sourcePath(folder)))
        if (e.path().extension() == ".json") out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

loco::CreatureDesc shipped(const std::string& name) {
    auto c = loadCreature(scene::test::sourcePath("assets/creatures/" + name + ".json"));
    INFO(name);
    REQUIRE(c.ok());
    return *c;
}

}  // namespace

TEST_CASE("loadCreature on every shipped creature", "[io][assets]") {
    const std::vector<std::string> files = jsonFiles("assets/creatures");
    REQUIRE(files.size() >= 8);
    for (const std::string& file : files) {
        SECTION(fs::path(file).stem().string()) {
            Warnings w;
            auto c = loadCreature(file, &w);
            CAPTURE(file, c.ok() ? std::string() : c.error(), w);
            REQUIRE(c.ok());
            REQUIRE(w.empty());
            REQUIRE(c->name == fs::path(file).stem().string());
            REQUIRE(loco::validateCreature(*c).ok());
            // The file is in the canonical form a save writes, so that a save from the
            // demo changes only what the user changed.
            REQUIRE(creatureToJson(*c) == *readFile(file));
            // Its default gait is shipped.
            REQUIRE(fs::exists(scene::test::sourcePath("assets/gaits/" + c->default_gait + ".json")));
            const float h = c->body.standing_height_m;
            for (const loco::LegDesc& leg : c->legs) {
                CAPTURE(leg.name);
                const float reach = loco::legReach(leg);
                const float rest = glm::length(leg.rest_foot_bs - leg.hip_bs);
                // Reachable rest stance, with room to step.
                REQUIRE(rest <= 0.9f * reach);
                REQUIRE(rest >= 0.3f * reach);
                // On flat ground the rest feet stand on the ground under the body.
                REQUIRE(leg.rest_foot_bs.y == Approx(-h).margin(1e-4f * reach));
                REQUIRE(leg.hip_bs.y > leg.rest_foot_bs.y);
                // Feet land outward of their hips.
                if (leg.side != loco::Side::kCenter)
                    REQUIRE((leg.rest_foot_bs.x - leg.hip_bs.x) * float(leg.side) > 0.0f);
                // Joint limits: a coxa cone or yaw hinge, then hinges.
                const loco::JointDesc& coxa = leg.segments[0].joint;
                const bool yaw_hinge =
                    coxa.kind == loco::JointKind::kHinge && std::abs(coxa.axis_lf.y) > 0.99f;
                REQUIRE((coxa.kind == loco::JointKind::kCone || yaw_hinge));
                for (size_t k = 1; k < leg.segments.size(); ++k) {
                    const loco::JointDesc& j = leg.segments[k].joint;
                    REQUIRE(j.kind == loco::JointKind::kHinge);
                    REQUIRE(j.min_rad < 0.0f);
                    REQUIRE(j.max_rad > 0.0f);
                }
                // Feet do not overlap their neighbours' foot circles at rest.
                for (const loco::LegDesc& other : c->legs) {
                    if (&other == &leg || other.body_segment != leg.body_segment) continue;
                    const float d = glm::length(other.rest_foot_bs - leg.rest_foot_bs);
                    REQUIRE(d > leg.foot_radius_m + other.foot_radius_m);
                }
            }
            // The body clears flat ground.
            for (const loco::BodyPartDesc& p : c->body.parts)
                REQUIRE(p.center_bs.y - p.radii_m.y > -h);
        }
    }
}

TEST_CASE("the shipped roster has every creature the README lists", "[io][assets]") {
    auto segmentsOf = [](const loco::CreatureDesc& c, size_t n) {
        return std::all_of(c.legs.begin(), c.legs.end(),
                           [n](const loco::LegDesc& l) { return l.segments.size() == n; });
    };
    SECTION("spider: 8 legs of 4 segments") {
        const auto c = shipped("spider");
        REQUIRE(c.legs.size() == 8);
        REQUIRE(segmentsOf(c, 4));
    }
    SECTION("ant: 6 legs of 3 segments") {
        const auto c = shipped("ant");
        REQUIRE(c.legs.size() == 6);
        REQUIRE(segmentsOf(c, 3));
    }
    SECTION("beetle: 6 legs") { REQUIRE(shipped("beetle").legs.size() == 6); }
    SECTION("crab: 8 legs, walking sideways") {
        const auto c = shipped("crab");
        REQUIRE(c.legs.size() == 8);
        REQUIRE(c.limits.preferred_direction_bs == vec3(1, 0, 0));
    }
    SECTION("centipede: 30 legs or more along a segmented body") {
        const auto c = shipped("centipede");
        REQUIRE(c.legs.size() >= 30);
        REQUIRE(c.body.segment_count >= 15);
        REQUIRE(c.body.segment_spacing_m > 0.0f);
        std::set<uint32_t> segments;
        for (const auto& leg : c.legs) segments.insert(leg.body_segment);
        REQUIRE(segments.size() >= 15);
        std::set<uint32_t> drawn;
        for (const auto& p : c.body.parts) drawn.insert(p.body_segment);
        REQUIRE(drawn.size() == c.body.segment_count);
    }
    SECTION("harvestman: very long, thin legs") {
        const auto c = shipped("harvestman");
        float body_length = 0.0f;
        for (const auto& p : c.body.parts) body_length = std::max(body_length, 2 * p.radii_m.z);
        for (const auto& leg : c.legs) {
            REQUIRE(loco::legReach(leg) > 6.0f * body_length);
            for (const auto& s : leg.segments) REQUIRE(s.radius_m < 0.05f * loco::legReach(leg));
        }
    }
    SECTION("robot5: five legs arranged around the body, one of them central") {
        const auto c = shipped("robot5");
        REQUIRE(c.legs.size() == 5);
        REQUIRE(std::count_if(c.legs.begin(), c.legs.end(), [](const loco::LegDesc& l) {
                    return l.side == loco::Side::kCenter;
                }) == 1);
        // Radial: every hip at the same distance from the body's centre.
        const float r0 = glm::length(vec2(c.legs[0].hip_bs.x, c.legs[0].hip_bs.z));
        for (const auto& leg : c.legs)
            REQUIRE(glm::length(vec2(leg.hip_bs.x, leg.hip_bs.z)) == Approx(r0).epsilon(0.01));
    }
    SECTION("mite: tiny, legs about 2 mm") {
        for (const auto& leg : shipped("mite").legs) {
            REQUIRE(loco::legReach(leg) > 0.0015f);
            REQUIRE(loco::legReach(leg) < 0.003f);
        }
    }
}

TEST_CASE("loadGait on every shipped gait", "[io][assets]") {
    const std::vector<std::string> files = jsonFiles("assets/gaits");
    std::set<std::string> patterns;
    for (const std::string& file : files) {
        SECTION(fs::path(file).stem().string()) {
            Warnings w;
            auto g = loadGait(file, &w);
            CAPTURE(file, g.ok() ? std::string() : g.error(), w);
            REQUIRE(g.ok());
            REQUIRE(w.empty());
            REQUIRE(g->name == fs::path(file).stem().string());
            REQUIRE(gaitToJson(*g) == *readFile(file));
        }
        auto g = loadGait(file);
        if (g.ok()) patterns.insert(loco::gaitPatternName(g->pattern));
    }
    SECTION("every pattern has a file") {
        for (const char* p : {"tripod", "tetrapod", "ripple", "wave", "metachronal", "explicit"})
            REQUIRE(patterns.count(p) == 1);
    }
    SECTION("the explicit example fits the five-legged robot") {
        auto g = loadGait(scene::test::sourcePath("assets/gaits/pentapod.json"));
        REQUIRE(g.ok());
        REQUIRE(loco::validateGait(*g, shipped("robot5").legs.size()).ok());
    }
}
