#include "tarsus/scene/creature_file.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "random_desc.h"
#include "tarsus/core/atomic_file.h"
#include "tarsus/core/rng.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::scene;
using tarsus::scene::test::contains;
using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

// A small valid creature in the file form: two pairs given once and mirrored.
const char* kBase = R"({
  "name": "tester",
  "default_gait": "tripod",
  "body": {
    "standing_height": 0.1,
    "parts": [{"center": [0, 0, 0], "radii": [0.1, 0.05, 0.15]}]
  },
  "limits": {"max_speed_mps": 0.5, "max_slope_deg": 30},
  "legs": [
    {"name": "R1", "mirror": true, "hip": [0.1, 0, 0.1], "rest_foot": [0.3, -0.1, 0.2],
     "segments": [
       {"length": 0.15, "joint": {"kind": "cone", "cone_x_deg": 40, "cone_y_deg": 40}},
       {"length": 0.2, "joint": {"kind": "hinge", "min_deg": -90, "max_deg": 20}}]},
    {"name": "R2", "mirror": true, "hip": [0.1, 0, -0.1], "rest_foot": [0.3, -0.1, -0.2],
     "segments": [{"length": 0.15}, {"length": 0.2}]}
  ]
})";

Json base() { return Json::parse(kBase); }

std::string loadError(const std::string& text, const std::string& label = "spider.json") {
    auto r = parseCreature(text, label);
    return r.ok() ? std::string("(loaded)") : r.error();
}

}  // namespace

TEST_CASE("parseCreature reads the file form", "[io][creature]") {
    SECTION("mirrored pairs expand to the given leg followed by its mirror image") {
        Warnings w;
        auto c = parseCreature(kBase, "tester.json", &w);
        REQUIRE(c.ok());
        REQUIRE(w.empty());
        REQUIRE(c->legs.size() == 4);
        REQUIRE(c->legs[0].name == "R1");
        REQUIRE(c->legs[1].name == "L1");
        REQUIRE(c->legs[3].name == "L2");
        REQUIRE(c->legs[1].side == loco::Side::kLeft);
        REQUIRE(c->legs[1].hip_bs.x == -c->legs[0].hip_bs.x);
        REQUIRE(c->legs[1].rest_foot_bs.z == c->legs[0].rest_foot_bs.z);
        REQUIRE(sameLeg(c->legs[1], loco::mirrorLeg(c->legs[0], "L1")));
    }
    SECTION("angles are degrees in the file and radians in the struct") {
        auto c = parseCreature(kBase, "tester.json");
        REQUIRE(c.ok());
        const loco::JointDesc& knee = c->legs[0].segments[1].joint;
        REQUIRE(knee.kind == loco::JointKind::kHinge);
        REQUIRE(knee.min_rad == Approx(-kPi / 2));
        REQUIRE(knee.max_rad == Approx(20.0 * kPi / 180.0));
        REQUIRE(c->limits.max_slope_rad == Approx(kPi / 6));
        REQUIRE(c->legs[0].segments[0].joint.kind == loco::JointKind::kCone);
    }
    SECTION("absent optional fields take the struct defaults; a missing name the file stem") {
        Json j = base();
        j.erase("name");
        j.erase("limits");
        auto c = parseCreature(j.dump(), "some/dir/beetle2.json");
        REQUIRE(c.ok());
        REQUIRE(c->name == "beetle2");
        REQUIRE(c->limits.max_speed_mps == loco::MotionLimits{}.max_speed_mps);
        REQUIRE(c->legs[2].segments[0].radius_m == loco::SegmentDesc{}.radius_m);
    }
    SECTION("an explicit mirror name and a side inferred from the hip") {
        Json j = base();
        j["legs"][0]["mirror"] = "port_front";
        j["legs"][1]["hip"] = {-0.1, 0, -0.1};
        j["legs"][1]["rest_foot"] = {-0.3, -0.1, -0.2};
        j["legs"][1]["name"] = "L2";
        auto c = parseCreature(j.dump(), "t.json");
        REQUIRE(c.ok());
        REQUIRE(c->legs[1].name == "port_front");
        REQUIRE(c->legs[2].side == loco::Side::kLeft);
        REQUIRE(c->legs[3].name == "R2");
        REQUIRE(c->legs[3].side == loco::Side::kRight);
    }
    SECTION("unknown keys load with a warning naming each of them") {
        Json j = base();
        j["colour"] = "red";
        j["legs"][1]["segments"][0]["lenght"] = 2;
        Warnings w;
        auto c = parseCreature(j.dump(), "t.json", &w);
        REQUIRE(c.ok());
        REQUIRE(w.size() == 2);
        CAPTURE(w);
        REQUIRE(std::count(w.begin(), w.end(), "t.json: colour: unknown key, ignored") == 1);
        REQUIRE(std::count(w.begin(), w.end(),
                           "t.json: legs[1].segments[0].lenght: unknown key, ignored") == 1);
    }
    SECTION("a direction that is not unit length is normalised, with a warning") {
        Json j = base();
        j["legs"][0]["bend_hint"] = {0, 2, 0};
        Warnings w;
        auto c = parseCreature(j.dump(), "t.json", &w);
        REQUIRE(c.ok());
        REQUIRE(c->legs[0].bend_hint_bs == vec3(0, 1, 0));
        REQUIRE(w.size() == 1);
        REQUIRE(contains(w[0], "legs[0].bend_hint: not unit length"));
    }
    SECTION("colours are #rrggbb or #rrggbbaa, stored 0xAABBGGRR") {
        Json j = base();
        j["body"]["color"] = "#102030";
        REQUIRE(parseCreature(j.dump(), "t.json")->body.color_rgba == 0xFF302010u);
        j["body"]["color"] = "#10203040";
        REQUIRE(parseCreature(j.dump(), "t.json")->body.color_rgba == 0x40302010u);
    }
}

TEST_CASE("creatureToJson and parseCreature round trip", "[io][creature][property]") {
    SECTION("load(save(x)) == x for random valid descriptions, mirrored pairs kept compact") {
        for (uint64_t seed = 1; seed <= 300; ++seed) {
            int pairs = 0;
            const loco::CreatureDesc c = scene::test::randomCreature(seed, &pairs);
            Status valid = loco::validateCreature(c);
            CAPTURE(seed, valid.ok() ? std::string() : valid.error());
            REQUIRE(valid.ok());
            const std::string text = creatureToJson(c);
            Warnings w;
            auto back = parseCreature(text, "random.json", &w);
            CAPTURE(back.ok() ? std::string() : back.error());
            REQUIRE(back.ok());
            REQUIRE(w.empty());
            REQUIRE(sameCreature(*back, c));
            // Each exact mirror pair is written once.
            const Json j = Json::parse(text);
            int mirrors = 0;
            for (const Json& leg : j["legs"]) mirrors += leg.contains("mirror");
            REQUIRE(mirrors == pairs);
            REQUIRE(j["legs"].size() == c.legs.size() - size_t(pairs));
            // A second save is byte-identical (the text is a fixed point).
            REQUIRE(creatureToJson(*back) == text);
        }
    }
    SECTION("saving to disk and loading back, over an existing file") {
        const fs::path dir = scene::test::scratchDir("creature-rt");
        const std::string path = (dir / "c.json").string();
        for (uint64_t seed = 1000; seed < 1030; ++seed) {
            const loco::CreatureDesc c = scene::test::randomCreature(seed);
            REQUIRE(saveCreature(c, path).ok());
            auto back = loadCreature(path);
            REQUIRE(back.ok());
            REQUIRE(sameCreature(*back, c));
        }
        int files = 0;
        for (auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
        REQUIRE(files == 1);  // no temporary files left behind
        fs::remove_all(dir);
    }
    SECTION("a leg changed after mirroring is written out in full") {
        loco::CreatureDesc c = *parseCreature(kBase, "t.json");
        c.legs[1].rest_foot_bs.z += 0.01f;
        const Json j = Json::parse(creatureToJson(c));
        REQUIRE(j["legs"].size() == 3);
        REQUIRE_FALSE(j["legs"][0].contains("mirror"));
        REQUIRE(sameCreature(*parseCreature(creatureToJson(c), "t.json"), c));
    }
}

TEST_CASE("parseCreature rejects bad input with one-line errors", "[io][creature][errors]") {
    // Every case: the message names the file, the JSON path and the expectation.
    struct Case {
        const char* what;
        std::string text;
        std::vector<std::string> parts;
    };
    auto with = [](auto&& edit) {
        Json j = base();
        edit(j);
        return j.dump(2);
    };
    std::vector<Case> cases = {
        {"empty file", "", {"spider.json: ", "empty file"}},
        {"blank file", "  \n\t ", {"spider.json: ", "empty file"}},
        {"malformed JSON",
         R"({"name": "x", "legs": [1, 2,)",
         {"spider.json: ", "invalid JSON", "line 1"}},
        {"syntax error on a later line",
         "{\n  \"name\": \"x\"\n  \"legs\": []\n}",
         {"spider.json: ", "invalid JSON (line 3", "expected '}'"}},
        {"trailing garbage", std::string(kBase) + "x", {"spider.json: ", "invalid JSON"}},
        {"binary garbage", "\xff\xfe\x00\x01", {"spider.json: ", "invalid JSON"}},
        {"a root that is not an object",
         "[1, 2]",
         {"spider.json: must be an object, got an array of 2"}},
        {"wrong type",
         with([](Json& j) { j["legs"] = 3; }),
         {"spider.json: legs: must be an array, got 3"}},
        {"wrong type for a vector",
         with([](Json& j) {
             j["legs"][1]["hip"] = {1, 2};
         }),
         {"spider.json: legs[1].hip: must be an array of 3 numbers [x, y, z], got an array of 2"}},
        {"missing required field",
         with([](Json& j) { j.erase("body"); }),
         {"spider.json: body: required field missing"}},
        {"missing segment length",
         with([](Json& j) { j["legs"][1]["segments"][1].erase("length"); }),
         {"spider.json: legs[1].segments[1].length: required field missing"}},
        {"NaN as a string",
         with([](Json& j) { j["legs"][1]["segments"][1]["length"] = "NaN"; }),
         {"spider.json: legs[1].segments[1].length: must be a number, got string \"NaN\""}},
        {"a number too large for a double",
         std::string(R"({"legs": [{"name": "R1", "segments": [{"length": 1e999}]}]})"),
         {"spider.json: legs[0].segments[0].length: must be a finite number, got 1e999"}},
        {"a number too large for a float",
         with([](Json& j) { j["legs"][0]["hip"][2] = 1e300; }),
         {"spider.json: legs[0].hip[2]: must fit a 32-bit float"}},
        {"negative length",
         with([](Json& j) { j["legs"][1]["segments"][1]["length"] = -2; }),
         {"spider.json: legs[1].segments[1].length: must be > 0, got -2"}},
        {"zero length",
         with([](Json& j) { j["legs"][0]["segments"][0]["length"] = 0; }),
         {"spider.json: legs[0].segments[0].length: must be > 0, got 0"}},
        {"zero radius",
         with([](Json& j) { j["body"]["parts"][0]["radii"][1] = 0; }),
         {"spider.json: body.parts[0].radii[1]: must be > 0, got 0"}},
        {"unknown joint kind",
         with([](Json& j) { j["legs"][0]["segments"][0]["joint"]["kind"] = "ball"; }),
         {"spider.json: legs[0].segments[0].joint.kind: must be \"hinge\", \"cone\" or \"free\", "
          "got string \"ball\""}},
        {"unknown side",
         with([](Json& j) { j["legs"][0]["side"] = "port"; }),
         {"spider.json: legs[0].side: must be \"right\", \"left\" or \"center\""}},
        {"hinge range reversed",
         with([](Json& j) { j["legs"][0]["segments"][1]["joint"]["min_deg"] = 30; }),
         {"spider.json: legs[0].segments[1].joint.min_deg: must be <= max_deg (20), got 30"}},
        {"hinge angle out of range",
         with([](Json& j) { j["legs"][0]["segments"][1]["joint"]["max_deg"] = 270; }),
         {"spider.json: legs[0].segments[1].joint.max_deg: must be in [-180, 180] degrees, got "
          "270"}},
        {"too many segments",
         with([](Json& j) {
             for (int i = 0; i < 5; ++i) j["legs"][0]["segments"].push_back({{"length", 0.01}});
         }),
         {"spider.json: legs[0].segments: must hold 2 to 6 segments, got 7"}},
        {"too few segments",
         with([](Json& j) { j["legs"][0]["segments"].erase(1); }),
         {"spider.json: legs[0].segments: must have at least 2 elements, got 1"}},
        {"body segment out of range",
         with([](Json& j) { j["legs"][1]["body_segment"] = 3; }),
         {"spider.json: legs[1].body_segment: must be < body.segment_count (1), got 3"}},
        {"a fractional count",
         with([](Json& j) { j["body"]["segment_count"] = 2.5; }),
         {"spider.json: body.segment_count: must be an integer in [1, 256], got 2.5"}},
        {"bad colour",
         with([](Json& j) { j["body"]["color"] = "red"; }),
         {"spider.json: body.color: must be a colour \"#rrggbb\" or \"#rrggbbaa\", got string "
          "\"red\""}},
        {"bad mirror value",
         with([](Json& j) { j["legs"][0]["mirror"] = 1; }),
         {"spider.json: legs[0].mirror: must be true, false or the mirrored leg's name, got 1"}},
        {"zero direction",
         with([](Json& j) {
             j["legs"][0]["bend_hint"] = {0, 0, 0};
         }),
         {"spider.json: legs[0].bend_hint: must be a non-zero direction"}},
        {"duplicate key",
         R"({"name": "a", "body": {"standing_height": 1, "standing_height": 2}})",
         {"spider.json: body.standing_height: duplicate key"}},
        {"nesting too deep",
         std::string(200, '[') + std::string(200, ']'),
         {"spider.json: ", "nested deeper than 64 levels"}},
        {"wrong format version",
         with([](Json& j) { j["format_version"] = 7; }),
         {"spider.json: format_version: must be 1"}},
        // Semantic checks come from loco::validateCreature, with the file's paths.
        {"rest foot out of reach",
         with([](Json& j) {
             j["legs"][1]["rest_foot"] = {2, -0.1, 0};
         }),
         {"spider.json: legs[1].rest_foot: must be within 95% of the leg's reach"}},
        {"semantic error in a mirrored leg",
         with([](Json& j) { j["legs"][1]["mirror"] = "R1"; }),
         {"spider.json: legs[1].name: must be unique", "(in the mirrored leg \"R1\")"}},
        {"rest foot above the hip",
         with([](Json& j) {
             j["legs"][0]["rest_foot"] = {0.3, 0.05, 0.1};
         }),
         {"spider.json: legs[0].rest_foot.y: must be below the hip"}},
    };
    for (const Case& c : cases) {
        SECTION(c.what) {
            const std::string e = loadError(c.text);
            CAPTURE(e);
            REQUIRE(e != "(loaded)");
            REQUIRE(e.find('\n') == std::string::npos);
            for (const std::string& p : c.parts) {
                CAPTURE(p);
                REQUIRE(contains(e, p));
            }
        }
    }
}

TEST_CASE("loadCreature reports file system problems", "[io][creature][errors]") {
    const fs::path dir = scene::test::scratchDir("creature-fs");
    SECTION("a missing file") {
        auto r = loadCreature((dir / "nope.json").string());
        REQUIRE_FALSE(r.ok());
        REQUIRE(contains(r.error(), "nope.json: cannot open"));
    }
    SECTION("a directory") {
        fs::create_directories(dir / "spider.json");
        auto r = loadCreature((dir / "spider.json").string());
        REQUIRE_FALSE(r.ok());
        REQUIRE(contains(r.error(), "spider.json: is a directory"));
    }
    SECTION("a huge file is refused before parsing") {
        const fs::path p = dir / "huge.json";
        {
            std::ofstream f(p, std::ios::binary);
            std::string chunk(1 << 20, ' ');
            for (size_t i = 0; i <= kMaxJsonFileBytes >> 20; ++i) f << chunk;
        }
        auto r = loadCreature(p.string());
        REQUIRE_FALSE(r.ok());
        REQUIRE(contains(r.error(), "huge.json: file too large"));
    }
    fs::remove_all(dir);
}

TEST_CASE("saveCreature never loses the old file", "[io][creature][save]") {
    const fs::path dir = scene::test::scratchDir("creature-save");
    const std::string path = (dir / "keep.json").string();
    const loco::CreatureDesc good = *parseCreature(kBase, "t.json");
    REQUIRE(saveCreature(good, path).ok());
    const std::string before = *readFile(path);
    SECTION("an invalid description is refused and the file is untouched") {
        loco::CreatureDesc bad = good;
        bad.legs[2].segments[0].length_m = -1.0f;
        Status s = saveCreature(bad, path);
        REQUIRE_FALSE(s.ok());
        CAPTURE(s.error());
        // R2 no longer mirrors into L2, so it is the file's second leg entry.
        REQUIRE(contains(s.error(), "keep.json: legs[1].segments[0].length: must be > 0, got -1"));
        REQUIRE(*readFile(path) == before);
    }
    SECTION("a NaN is refused and the file is untouched") {
        loco::CreatureDesc bad = good;
        bad.body.standing_height_m = std::nanf("");
        Status s = saveCreature(bad, path);
        REQUIRE_FALSE(s.ok());
        REQUIRE(contains(s.error(), "body.standing_height: must be a number, got null"));
        REQUIRE(*readFile(path) == before);
    }
    SECTION("a folder that does not exist") {
        Status s = saveCreature(good, (dir / "missing" / "c.json").string());
        REQUIRE_FALSE(s.ok());
        REQUIRE(*readFile(path) == before);
    }
    fs::remove_all(dir);
}

TEST_CASE("parseCreature survives random corruption", "[io][creature][property]") {
    SECTION("mutated files load or fail with a one-line error naming the file") {
        const std::string text = creatureToJson(*parseCreature(kBase, "t.json"));
        int failures = 0;
        for (uint64_t seed = 1; seed <= 2000; ++seed) {
            Rng rng(seed);
            std::string s = text;
            const uint32_t edits = 1 + rng.below(4);
            for (uint32_t e = 0; e < edits && !s.empty(); ++e) {
                const uint32_t at = rng.below(uint32_t(s.size()));
                switch (rng.below(4)) {
                    case 0: s.erase(at, 1 + rng.below(8)); break;
                    case 1: s.insert(at, 1, char(rng.below(256))); break;
                    case 2: s[at] = "{}[],:\"-0e9.nt"[rng.below(14)]; break;
                    default: s.insert(at, "1e999"); break;
                }
            }
            Warnings w;
            auto r = parseCreature(s, "fuzz.json", &w);
            if (!r.ok()) {
                ++failures;
                CAPTURE(seed, r.error());
                REQUIRE(r.error().rfind("fuzz.json: ", 0) == 0);
                REQUIRE(r.error().find('\n') == std::string::npos);
            }
        }
        REQUIRE(failures > 1000);  // the mutations really do break files
    }
}
