#include "tarsus/core/atomic_file.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "tarsus/core/rng.h"

using namespace tarsus;
namespace fs = std::filesystem;

namespace {
fs::path tempDir() {
    auto dir = fs::temp_directory_path() /
               ("tarsus-core-test-" + std::to_string(Rng(uint64_t(::getpid())).nextU64()));
    fs::create_directories(dir);
    return dir;
}
}  // namespace

TEST_CASE("writeFileAtomic and readFile", "[core][file]") {
    const fs::path dir = tempDir();
    SECTION("round trip of random contents, overwriting") {
        const std::string path = (dir / "a.json").string();
        for (uint64_t seed = 1; seed <= 30; ++seed) {
            Rng rng(seed);
            std::string s(rng.below(5000), '\0');
            for (char& c : s) c = char(rng.below(256));
            REQUIRE(writeFileAtomic(path, s).ok());
            auto back = readFile(path);
            REQUIRE(back.ok());
            REQUIRE(*back == s);
        }
        // No temporary files are left behind.
        int n = 0;
        for (auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
        REQUIRE(n == 1);
    }
    SECTION("a failed save leaves the old file intact") {
        const std::string path = (dir / "keep.json").string();
        REQUIRE(writeFileAtomic(path, "old").ok());
        // Saving into a missing folder fails, and names the path.
        const std::string bad = (dir / "missing" / "x.json").string();
        Status st = writeFileAtomic(bad, "new");
        REQUIRE_FALSE(st.ok());
        REQUIRE(st.error().find(bad) != std::string::npos);
        // Saving over a directory fails and leaves the directory.
        fs::create_directories(dir / "adir");
        REQUIRE_FALSE(writeFileAtomic((dir / "adir").string(), "x").ok());
        REQUIRE(fs::is_directory(dir / "adir"));
        REQUIRE(*readFile(path) == "old");
    }
    SECTION("read errors name the file") {
        auto r = readFile((dir / "nope.json").string());
        REQUIRE_FALSE(r.ok());
        REQUIRE(r.error().find("nope.json") != std::string::npos);
        auto d = readFile(dir.string());
        REQUIRE_FALSE(d.ok());
        REQUIRE(d.error().find("directory") != std::string::npos);
        REQUIRE(writeFileAtomic((dir / "big").string(), std::string(100, 'x')).ok());
        auto big = readFile((dir / "big").string(), 10);
        REQUIRE_FALSE(big.ok());
        REQUIRE(big.error().find("too large") != std::string::npos);
    }
    fs::remove_all(dir);
}
