// Rigs: a user's model in another convention (tests/gltf/test_rig.h) mapped, derived,
// walked, exported with its own mesh and read back by assimp: its feet must stay on
// tarsus's feet. And bad rigs and maps: one line naming the file and the bone.

#include <catch2/catch.hpp>

#include <fstream>

#include "readers.h"
#include "tarsus/gltf/rig.h"
#include "tarsus/locomotion/morphology.h"
#include "test_rig.h"
#include "walk.h"

namespace {

using namespace tarsus;
using namespace tarsus::gltf;
using namespace tarsus::gltf::test;

std::string writeTestRig(const std::string& path, const TestRigOptions& opt = {}) {
    const std::string bytes = testRigGlb(opt);
    REQUIRE(!bytes.empty());
    REQUIRE(writeFileAtomic(path, bytes).ok());
    return path;
}

std::shared_ptr<const RigBinding> bindTestRig(const std::string& rig_path) {
    auto rig = Rig::load(rig_path);
    INFO((rig.ok() ? std::string() : rig.error()));
    REQUIRE(rig.ok());
    auto map = parseRigMap(testRigMapJson(), "rigspider.map.json");
    INFO((map.ok() ? std::string() : map.error()));
    REQUIRE(map.ok());
    auto b = RigBinding::bind(*rig, *map, "rigspider.map.json");
    INFO((b.ok() ? std::string() : b.error()));
    REQUIRE(b.ok());
    return *b;
}

std::string bindError(const std::string& rig_path, const std::string& map_json) {
    auto rig = Rig::load(rig_path);
    if (!rig.ok()) return rig.error();
    auto map = parseRigMap(map_json, "m.json");
    if (!map.ok()) return map.error();
    auto b = RigBinding::bind(*rig, *map, "m.json");
    return b.ok() ? std::string() : b.error();
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
    const size_t at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("RigBinding derives a creature from a rig in another convention", "[gltf][rig]") {
    const std::string path = writeTestRig(outDir() + "/rigspider.glb");
    const auto b = bindTestRig(path);
    const loco::CreatureDesc& c = b->creature();
    SECTION("a valid creature with the rig's own lengths and stance") {
        CHECK(loco::validateCreature(c).ok());
        CHECK(c.name == "rigspider");
        REQUIRE(c.legs.size() == 8);
        CHECK(c.body.standing_height_m == Approx(0.08f).epsilon(1e-4));
        for (const loco::LegDesc& l : c.legs) {
            REQUIRE(l.segments.size() == 3);
            CHECK(l.segments[0].length_m == Approx(0.03f).epsilon(1e-4));
            CHECK(l.rest_foot_bs.y == Approx(-0.08f).epsilon(1e-4));
            // Scene +x is the rig's left (its front faces -z): hips there are left legs.
            CHECK((l.side == loco::Side::kLeft) == (l.hip_bs.x < 0.0f));
            CHECK(glm::length(l.rest_foot_bs - l.hip_bs) < 0.95f * loco::legReach(l));
        }
        CHECK(c.legs[0].side == loco::Side::kLeft);      // armature +x, the A legs
        CHECK(c.legs[0].hip_bs.z > c.legs[6].hip_bs.z);  // front legs in front
    }
    SECTION("the auto-map finds the same legs and reports what it skipped") {
        auto rig = Rig::load(path);
        REQUIRE(rig.ok());
        std::vector<std::string> report;
        auto m = autoMapRig(*rig, &report);
        INFO((m.ok() ? std::string() : m.error()));
        REQUIRE(m.ok());
        CHECK(m->body == "Pelvis");
        REQUIRE(m->legs.size() == 8);
        std::string text;
        for (const auto& l : report) text += l + "\n";
        INFO(text);
        for (const RigLegMap& l : m->legs) {
            REQUIRE(l.bones.size() == 3);
            const std::string id = l.bones[0].substr(5);
            CHECK(l.bones[1] == "femur_" + id);
            CHECK(l.bones[2] == "tibia_" + id);
            CHECK(l.foot == "toe_" + id);
        }
        CHECK(text.find("not a leg: 'Head'") != std::string::npos);
        // Its front is found from the head: scene -z, so the A legs (scene +x) are left.
        CHECK(m->forward.z == Approx(-1.0f).margin(1e-4));
        for (const RigLegMap& l : m->legs) CHECK((l.name[0] == 'L') == (l.bones[0][5] == 'A'));
        CHECK(m->legs[0].bones[0].substr(6) == "1");  // numbered from the front
        CHECK(text.find("coxa_twist_A1") != std::string::npos);
        // The auto-map, saved, is a map file that loads back.
        auto again = parseRigMap(rigMapToJson(*m), "auto.json");
        INFO((again.ok() ? std::string() : again.error()));
        REQUIRE(again.ok());
        CHECK(again->legs.size() == 8);
    }
}

TEST_CASE("A rig walked by tarsus keeps its feet on tarsus's feet, read back by assimp",
          "[gltf][rig]") {
    const std::string rig_path = writeTestRig(outDir() + "/rigspider.glb");
    const auto b = bindTestRig(rig_path);
    const loco::GaitDesc gait = shippedGait(b->creature().default_gait);
    for (uint64_t seed = 1; seed <= 3; ++seed) {
        SECTION("seed " + std::to_string(seed)) {
            const std::string out = outDir() + "/rig-walk-" + std::to_string(seed) + ".glb";
            const Walk w = recordWalk({{b->creature(), gait}, {b->creature(), gait}}, seed, 150,
                                      out, {}, [](int, loco::Crowd&) {}, {b, b});
            const Validation v = khronosValidate(out);
            INFO(v.text);
            CHECK(v.errors == 0);
            CHECK(v.warnings == 0);
            CHECK(v.skins);
            CHECK(v.animations == 1);
            const AssimpFile af(out);
            // The rig's nodes (armature, 51 bones, mesh node) per creature.
            CHECK(w.stats.nodes == 2 * 53);
            CHECK(af.bone_count == w.stats.joints);
            CHECK(w.stats.joints == 2 * 51);
            // Twist and roll bones are not driven: no channel, they follow their parent.
            CHECK(af.channels.count(w.names[0] + "/coxa_twist_A1") == 0);
            CHECK(af.channels.count(w.names[0] + "/tibia_roll_B3") == 0);
            CHECK(af.channels.count(w.names[0] + "/femur_B3") == 1);
            float worst = 0.0f, slide = 0.0f;
            size_t stance_samples = 0;
            for (size_t c = 0; c < w.ids.size(); ++c) {
                const loco::CreatureDesc& d = b->creature();
                for (size_t l = 0; l < d.legs.size(); ++l) {
                    const std::string id =
                        std::string(l % 2 == 0 ? "A" : "B") + std::to_string(l / 2 + 1);
                    const std::string pre = w.names[c] + "/";
                    vec3 planted(0.0f);
                    bool was_stance = false;
                    for (size_t f = 0; f < w.times_s.size(); ++f) {
                        const PoseSample& s = w.poses[f][c];
                        const auto& j = s.legs_ws[l];
                        const double t = w.times_s[f];
                        const vec3 toe = af.position(pre + "toe_" + id, t);
                        worst = std::max(worst, glm::length(toe - j[3]));
                        worst =
                            std::max(worst, glm::length(af.position(pre + "coxa_" + id, t) - j[0]));
                        worst = std::max(worst,
                                         glm::length(af.position(pre + "femur_" + id, t) - j[1]));
                        worst = std::max(worst,
                                         glm::length(af.position(pre + "tibia_" + id, t) - j[2]));
                        // Slide of the exported foot while tarsus has it planted.
                        if (s.stance[l]) {
                            if (!was_stance) planted = toe;
                            slide = std::max(slide, glm::length(toe - planted));
                            ++stance_samples;
                        }
                        was_stance = s.stance[l];
                    }
                }
            }
            INFO("worst joint " << worst * 1e3f << " mm, planted slide " << slide * 1e3f
                                << " mm over " << stance_samples << " stance samples");
            CHECK(stance_samples > 1000);
            CHECK(worst < 0.05e-3f);
            CHECK(slide <= 0.1e-3f);
        }
    }
}

TEST_CASE("Bad rigs and maps are refused in one line naming the file and the bone",
          "[gltf][rig][errors]") {
    const std::string good = writeTestRig(outDir() + "/rig-good.glb");
    const std::string map = testRigMapJson();
    auto oneLine = [](const std::string& e) {
        return !e.empty() && e.find('\n') == std::string::npos;
    };
    SECTION("a missing bone") {
        const std::string e = bindError(good, replaced(map, "\"femur_A2\"", "\"femur_Z9\""));
        INFO(e);
        CHECK(oneLine(e));
        CHECK(e.find("m.json: legs[2].bones[1]: no node 'femur_Z9' in rig-good.glb") !=
              std::string::npos);
    }
    SECTION("a chain that is not a chain") {
        const std::string e =
            bindError(good, replaced(map, "[\"coxa_B1\", \"femur_B1\", \"tibia_B1\"]",
                                     "[\"coxa_B1\", \"tibia_B1\", \"femur_B1\"]"));
        INFO(e);
        CHECK(oneLine(e));
        CHECK(e.find("legs[1].bones[2]: 'femur_B1' is not below 'tibia_B1'") != std::string::npos);
    }
    SECTION("a bone of another leg, and the body in a leg") {
        std::string e = bindError(good, replaced(map, "\"tibia_A1\"", "\"tibia_B1\""));
        INFO(e);
        CHECK(oneLine(e));
        CHECK(e.find("'tibia_B1'") != std::string::npos);
        e = bindError(good, replaced(map, "\"coxa_A1\"", "\"Pelvis\""));
        CHECK(e.find("'Pelvis'") != std::string::npos);
    }
    SECTION("a zero-length bone") {
        TestRigOptions o;
        o.zero_femur = true;
        const std::string p = writeTestRig(outDir() + "/rig-zero.glb", o);
        const std::string e = bindError(p, map);
        INFO(e);
        CHECK(oneLine(e));
        CHECK(e.find("bone 'coxa_A1' has zero length") != std::string::npos);
    }
    SECTION("no skin") {
        TestRigOptions o;
        o.skin = false;
        const std::string p = writeTestRig(outDir() + "/rig-noskin.glb", o);
        const std::string e = bindError(p, map);
        INFO(e);
        CHECK(oneLine(e));
        CHECK(e.find("rig-noskin.glb: no skin") != std::string::npos);
    }
    SECTION("maps with wrong types, missing fields, bad values") {
        for (const auto& [json, want] : std::vector<std::pair<std::string, std::string>>{
                 {"", "m.json: not valid JSON"},
                 {"[1]", "m.json: expected a JSON object"},
                 {"{\"legs\": []}", "m.json: body: missing"},
                 {"{\"body\": 3, \"legs\": []}", "m.json: body: expected a string"},
                 {"{\"body\": \"Pelvis\"}", "m.json: legs: expected a non-empty array"},
                 {"{\"body\": \"Pelvis\", \"legs\": [{\"bones\": [\"a\"]}]}",
                  "legs[0].bones: expected an array of 2 to 6"},
                 {"{\"body\": \"Pelvis\", \"legs\": [{\"bones\": [\"a\", 2]}]}",
                  "legs[0].bones[1]: expected a bone name"},
                 {"{\"body\": \"Pelvis\", \"legs\": [{\"bones\": [\"a\", \"b\"], \"feet\": 1}]}",
                  "legs[0].feet: unknown key"},
                 {"{\"body\": \"Pelvis\", \"up\": [0, 0, 0], \"legs\": [{\"bones\": [\"a\", "
                  "\"b\"]}]}",
                  "up: must be a finite, non-zero vector"},
                 {"{\"body\": \"Pelvis\", \"forward\": [0, 2, 0], \"legs\": [{\"bones\": [\"a\", "
                  "\"b\"]}]}",
                  "forward: must not be parallel to up"},
                 {"{\"body\": \"Pelvis\", \"hinge_range_deg\": 500, \"legs\": [{\"bones\": [\"a\", "
                  "\"b\"]}]}",
                  "hinge_range_deg: must be in"},
             }) {
            auto m = parseRigMap(json, "m.json");
            INFO(json);
            REQUIRE(!m.ok());
            CHECK(oneLine(m.error()));
            CHECK(m.error().find(want) != std::string::npos);
        }
    }
    SECTION("files that are not glTF, truncated or corrupted: refused, never read out of bounds") {
        const std::string bytes = testRigGlb();
        Rng rng(7);
        for (int i = 0; i < 60; ++i) {
            std::string b = bytes;
            const int kind = i % 3;
            if (kind == 0)
                b.resize(rng.below(uint32_t(b.size())));
            else if (kind == 1)
                for (int k = 0; k < 20; ++k)
                    b[rng.below(uint32_t(b.size()))] = char(rng.below(256));
            else
                b = std::string(size_t(rng.below(200)), char(rng.below(256)));
            const std::string p = outDir() + "/rig-bad.glb";
            REQUIRE(writeFileAtomic(p, b).ok());
            auto rig = Rig::load(p);
            if (rig.ok()) {
                auto m = parseRigMap(map, "m.json");
                REQUIRE(m.ok());
                auto bound = RigBinding::bind(*rig, *m, "m.json");
                if (!bound.ok()) CHECK(oneLine(bound.error()));
            } else {
                INFO(rig.error());
                CHECK(oneLine(rig.error()));
                CHECK(rig.error().find("rig-bad.glb") != std::string::npos);
            }
        }
    }
}
