#include "tarsus/scene/gait_file.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "random_desc.h"
#include "tarsus/core/atomic_file.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::scene;
using tarsus::scene::test::contains;
using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {
const char* kTripod = R"({"name": "tripod", "pattern": "tripod", "duty_factor_slow": 0.6,
                          "duty_factor_fast": 0.5, "stride_scale": 0.9})";
}

TEST_CASE("parseGait reads the file form", "[io][gait]") {
    SECTION("given fields are read, the others take the defaults") {
        auto g = parseGait(kTripod, "tripod.json");
        REQUIRE(g.ok());
        REQUIRE(g->pattern == loco::GaitPattern::kTripod);
        REQUIRE(g->duty_factor_slow == 0.6f);
        REQUIRE(g->stride_scale == 0.9f);
        REQUIRE(g->tempo_max_hz == loco::GaitDesc{}.tempo_max_hz);
    }
    SECTION("explicit offsets") {
        auto g = parseGait(R"({"pattern": "explicit", "phase_offsets": [0, 0.5, 0.25, 0.75]})",
                           "gaits/mine.json");
        REQUIRE(g.ok());
        REQUIRE(g->name == "mine");
        REQUIRE(g->phase_offsets == std::vector<float>{0.0f, 0.5f, 0.25f, 0.75f});
        REQUIRE(loco::validateGait(*g, 4).ok());
        REQUIRE_FALSE(loco::validateGait(*g, 6).ok());
    }
    SECTION("offsets with a named pattern are dropped with a warning; unknown keys warned") {
        Warnings w;
        auto g =
            parseGait(R"({"pattern": "wave", "phase_offsets": [0.5], "tempo": 3})", "w.json", &w);
        REQUIRE(g.ok());
        REQUIRE(w.size() == 2);
        REQUIRE(w[0] == "w.json: tempo: unknown key, ignored");
        REQUIRE(contains(w[1], "w.json: phase_offsets: used only by the \"explicit\" pattern"));
        // Dropped, so that a save and a load give the same gait and no warning again.
        REQUIRE(g->phase_offsets.empty());
        Warnings again;
        auto g2 = parseGait(gaitToJson(*g), "w.json", &again);
        REQUIRE(g2.ok());
        REQUIRE(again.empty());
    }
}

TEST_CASE("gaitToJson and parseGait round trip", "[io][gait][property]") {
    SECTION("load(save(x)) == x for random valid gaits") {
        for (uint64_t seed = 1; seed <= 500; ++seed) {
            const loco::GaitDesc g = scene::test::randomGait(seed);
            Status valid = loco::validateGait(g);
            CAPTURE(seed, valid.ok() ? std::string() : valid.error());
            REQUIRE(valid.ok());
            const std::string text = gaitToJson(g);
            Warnings w;
            auto back = parseGait(text, "g.json", &w);
            CAPTURE(back.ok() ? std::string() : back.error());
            REQUIRE(back.ok());
            REQUIRE(w.empty());
            REQUIRE(sameGait(*back, g));
            REQUIRE(gaitToJson(*back) == text);
        }
    }
    SECTION("through a file, and a refused save keeps the old one") {
        const fs::path dir = scene::test::scratchDir("gait");
        const std::string path = (dir / "g.json").string();
        const loco::GaitDesc g = scene::test::randomGait(7);
        REQUIRE(saveGait(g, path).ok());
        REQUIRE(sameGait(*loadGait(path), g));
        loco::GaitDesc bad = g;
        bad.duty_factor_slow = 1.5f;
        Status s = saveGait(bad, path);
        REQUIRE_FALSE(s.ok());
        REQUIRE(contains(s.error(), "g.json: duty_factor_slow: must be in (0, 1), got 1.5"));
        REQUIRE(sameGait(*loadGait(path), g));
        fs::remove_all(dir);
    }
}

TEST_CASE("parseGait rejects bad input with one-line errors", "[io][gait][errors]") {
    struct Case {
        const char* what;
        std::string text;
        std::string part;
    };
    const std::vector<Case> cases = {
        {"empty file", "", "trot.json: expected a JSON object, got an empty file"},
        {"malformed JSON", R"({"pattern": "tripod")", "trot.json: invalid JSON (line 1"},
        {"wrong root type", "\"tripod\"", "trot.json: must be an object, got string \"tripod\""},
        {"missing pattern", R"({"name": "x"})", "trot.json: pattern: required field missing"},
        {"unknown pattern name", R"({"pattern": "trot"})",
         "trot.json: pattern: must be \"tripod\", \"tetrapod\", \"ripple\", \"wave\", "
         "\"metachronal\" or \"explicit\", got string \"trot\""},
        {"pattern of the wrong type", R"({"pattern": 3})",
         "trot.json: pattern: must be a string, got 3"},
        {"NaN string", R"({"pattern": "wave", "stride_scale": "NaN"})",
         "trot.json: stride_scale: must be a number, got string \"NaN\""},
        {"infinite number", R"({"pattern": "wave", "tempo_max_hz": -1e999})",
         "trot.json: tempo_max_hz: must be a finite number, got -1e999"},
        {"duty factor out of range", R"({"pattern": "wave", "duty_factor_slow": 1.5})",
         "trot.json: duty_factor_slow: must be in (0, 1), got 1.5"},
        {"zero stride", R"({"pattern": "wave", "stride_scale": 0})",
         "trot.json: stride_scale: must be in (0, 4], got 0"},
        {"explicit without offsets", R"({"pattern": "explicit"})",
         "trot.json: phase_offsets: an explicit gait needs one offset per leg, got none"},
        {"offset out of range", R"({"pattern": "explicit", "phase_offsets": [0, 1.2]})",
         "trot.json: phase_offsets[1]: must be in [0, 1), got 1.2"},
        {"offset of the wrong type", R"({"pattern": "explicit", "phase_offsets": [0, null]})",
         "trot.json: phase_offsets[1]: must be a number, got null"},
        {"tempo range reversed", R"({"pattern": "wave", "tempo_min_hz": 5, "tempo_max_hz": 2})",
         "trot.json: tempo_min_hz: must be <= tempo_max_hz (2), got 5"},
    };
    for (const Case& c : cases) {
        SECTION(c.what) {
            auto r = parseGait(c.text, "trot.json");
            REQUIRE_FALSE(r.ok());
            CAPTURE(r.error());
            REQUIRE(r.error().find('\n') == std::string::npos);
            REQUIRE(contains(r.error(), c.part));
        }
    }
    SECTION("a directory") {
        const fs::path dir = scene::test::scratchDir("gait-dir");
        auto r = loadGait(dir.string());
        REQUIRE_FALSE(r.ok());
        REQUIRE(contains(r.error(), "is a directory"));
        fs::remove_all(dir);
    }
}
