#pragma once
// Terrains for the world tests: every kind, and a small one of a kind.

#include <catch2/catch.hpp>

#include <utility>

#include "tarsus/world/terrain.h"

namespace tarsus::world::test {

inline constexpr TerrainKind kAllKinds[] = {
    TerrainKind::kFlat,     TerrainKind::kHills, TerrainKind::kRamp,      TerrainKind::kStairs,
    TerrainKind::kBoulders, TerrainKind::kGaps,  TerrainKind::kPlayground};

/// A terrain of `kind` (24 m square, 48 cells a side unless told).
inline Terrain makeTerrain(TerrainKind kind, uint64_t seed, float size = 24.0f, int cells = 48) {
    TerrainSettings s = defaultTerrainSettings(kind);
    s.seed = seed;
    s.size_m = size;
    s.cells = cells;
    auto t = Terrain::generate(s);
    REQUIRE(t.ok());
    return std::move(t).value();
}

}  // namespace tarsus::world::test
