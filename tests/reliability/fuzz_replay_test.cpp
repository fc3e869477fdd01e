// Replays the fuzzers' seed corpus (tests/fuzz/corpus/<target>/) and every saved
// reproducer of a past finding (tests/fuzz/regressions/<target>/) through the loaders,
// with the same checks the fuzz targets make (tests/fuzz/oracles.h). This runs in the
// normal build, without libFuzzer; under `make sanitize` it also catches the memory
// errors the reproducers once caused.

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "oracles.h"
#include "tarsus/core/log.h"

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> inputs(const std::string& kind, const std::string& target) {
    std::vector<fs::path> files;
    const fs::path dir = fs::path(TARSUS_SOURCE_DIR) / "tests" / "fuzz" / kind / target;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename().string().front() != '.')
            files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

std::string readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string check(const std::string& target, const std::string& bytes) {
    using namespace tarsus::fuzz;
    if (target == "fuzz-mesh")
        return checkMeshInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    if (target == "fuzz-creature") return checkCreatureText(bytes, "fuzz/creature.json");
    if (target == "fuzz-gait") return checkGaitText(bytes, "fuzz/gait.json");
    return checkSceneText(bytes, "fuzz/scene.json");
}

}  // namespace

TEST_CASE("fuzz corpus and reproducers replayed through the loaders", "[reliability][fuzz]") {
    tarsus::setLogLevel(tarsus::LogLevel::kOff);
    for (const char* target : {"fuzz-mesh", "fuzz-creature", "fuzz-gait", "fuzz-scene"}) {
        SECTION(target) {
            const auto seeds = inputs("corpus", target);
            // The seed corpus is part of the tree: an empty one means a broken checkout.
            REQUIRE(seeds.size() >= 3);
            std::vector<fs::path> all = seeds;
            const auto repro = inputs("regressions", target);
            all.insert(all.end(), repro.begin(), repro.end());
            for (const fs::path& p : all) {
                INFO(p.string());
                CHECK(check(target, readBytes(p)) == "");
            }
        }
    }
}

TEST_CASE("the seed corpus holds inputs the loaders accept", "[reliability][fuzz]") {
    // Seeds that all fail to parse would leave the fuzzers exploring error paths only.
    tarsus::setLogLevel(tarsus::LogLevel::kOff);
    int accepted = 0;
    for (const fs::path& p : inputs("corpus", "fuzz-creature"))
        accepted += tarsus::scene::parseCreature(readBytes(p), p.string()).ok();
    CHECK(accepted >= 8);
    accepted = 0;
    for (const fs::path& p : inputs("corpus", "fuzz-gait"))
        accepted += tarsus::scene::parseGait(readBytes(p), p.string()).ok();
    CHECK(accepted >= 6);
    accepted = 0;
    for (const fs::path& p : inputs("corpus", "fuzz-scene"))
        accepted += tarsus::scene::parseScene(readBytes(p), p.string()).ok();
    CHECK(accepted >= 4);
}

TEST_CASE("control characters in keys and strings keep messages on one line",
          "[reliability][fuzz]") {
    // The fuzzers found keys written "a\rb" splitting messages over two lines; names and
    // paths are echoed in messages too, so the loaders refuse control characters in
    // strings and show such keys escaped.
    tarsus::setLogLevel(tarsus::LogLevel::kOff);
    using tarsus::fuzz::checkMessageLine;
    SECTION("an unknown key with a newline: one-line warning") {
        tarsus::scene::Warnings w;
        const auto g = tarsus::scene::parseGait(R"({"pattern": "tripod", "a\nb": 1})", "g.json", &w);
        REQUIRE(g.ok());
        REQUIRE(w.size() == 1);
        CHECK(checkMessageLine(w[0], "g.json") == "");
        CHECK(w[0].find("a\\nb") != std::string::npos);
    }
    SECTION("a syntax error after a key with a carriage return: one line") {
        const auto g = tarsus::scene::parseGait(R"({"pat\rtern" "tripod"})", "g.json");
        REQUIRE(!g.ok());
        CHECK(checkMessageLine(g.error(), "g.json") == "");
    }
    SECTION("a name with a newline is refused, naming the field") {
        const auto g = tarsus::scene::parseGait(R"({"pattern": "tripod", "name": "a\nb"})", "g.json");
        REQUIRE(!g.ok());
        CHECK(checkMessageLine(g.error(), "g.json") == "");
        CHECK(g.error().find("name: must not contain control characters") != std::string::npos);
    }
    SECTION("a scene's mesh path with a tab is refused, naming the field") {
        const auto s = tarsus::scene::parseScene(R"({"terrain": {"mesh": "a\tb.obj"}})", "s.json");
        REQUIRE(!s.ok());
        CHECK(checkMessageLine(s.error(), "s.json") == "");
        CHECK(s.error().find("terrain.mesh") != std::string::npos);
    }
    SECTION("a mirrored leg name with a newline is refused") {
        std::ifstream in(std::string(TARSUS_SOURCE_DIR) + "/assets/creatures/spider.json");
        std::stringstream ss;
        ss << in.rdbuf();
        std::string text = ss.str();
        const size_t at = text.find("\"mirror\": true");
        REQUIRE(at != std::string::npos);
        text.replace(at, 14, "\"mirror\": \"L\\n1\"");
        const auto c = tarsus::scene::parseCreature(text, "c.json");
        REQUIRE(!c.ok());
        CHECK(checkMessageLine(c.error(), "c.json") == "");
        CHECK(c.error().find("legs[0].mirror") != std::string::npos);
    }
}
