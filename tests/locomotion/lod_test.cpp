#include "tarsus/locomotion/lod.h"

#include <catch2/catch.hpp>

using namespace tarsus::loco;

TEST_CASE("selectLod", "[locomotion][lod]") {
    LodSettings s;
    s.enabled = true;
    SECTION("disabled is always full") {
        LodSettings off;
        CHECK(selectLod(off, LodLevel::kCoarse, 500.0f) == LodLevel::kFull);
    }
    SECTION("levels by distance") {
        CHECK(selectLod(s, LodLevel::kFull, 5.0f) == LodLevel::kFull);
        CHECK(selectLod(s, LodLevel::kFull, 30.0f) == LodLevel::kReduced);
        CHECK(selectLod(s, LodLevel::kFull, 80.0f) == LodLevel::kCoarse);
        CHECK(selectLod(s, LodLevel::kFull, 500.0f) == LodLevel::kOffscreen);
        CHECK(selectLod(s, LodLevel::kOffscreen, 5.0f) == LodLevel::kFull);
    }
    SECTION("hysteresis around a threshold") {
        LodLevel l = LodLevel::kFull;
        l = selectLod(s, l, s.full_m + 0.5f * s.hysteresis_m);
        CHECK(l == LodLevel::kFull);
        l = selectLod(s, l, s.full_m + 1.5f * s.hysteresis_m);
        CHECK(l == LodLevel::kReduced);
        l = selectLod(s, l, s.full_m - 0.5f * s.hysteresis_m);
        CHECK(l == LodLevel::kReduced);
        l = selectLod(s, l, s.full_m - 1.5f * s.hysteresis_m);
        CHECK(l == LodLevel::kFull);
    }
    SECTION("names") {
        CHECK(std::string(lodName(LodLevel::kCoarse)) == "coarse");
        CHECK(std::string(lodName(LodLevel::kOffscreen)) == "offscreen");
    }
}
