#include "tarsus/world/terrain.h"

#include <catch2/catch.hpp>

#include <cmath>

#include "tarsus/core/hash.h"
#include "tarsus/core/rng.h"
#include "tarsus/world/analytic_ground.h"
#include "terrain_util.h"

using namespace tarsus;
using namespace tarsus::world;

namespace {

using test::kAllKinds;

TerrainSettings small(TerrainKind kind, uint64_t seed) {
    TerrainSettings s = defaultTerrainSettings(kind);
    s.seed = seed;
    s.size_m = 24.0f;
    s.cells = 48;
    return s;
}

uint64_t meshHash(const TriangleMesh& m) {
    Hasher h;
    h.bytes(m.positions.data(), m.positions.size() * sizeof(vec3));
    h.bytes(m.triangles.data(), m.triangles.size() * sizeof(m.triangles[0]));
    return h.digest();
}

}  // namespace

TEST_CASE("Terrain::generate builds every kind", "[world][terrain]") {
    for (TerrainKind kind : kAllKinds) {
        SECTION(std::string(terrainKindName(kind))) {
            auto t = Terrain::generate(small(kind, 7));
            REQUIRE(t.ok());
            const TriangleMesh& m = t->mesh();
            CHECK(m.triangleCount() >= 2u * 48u * 48u);
            CHECK(m.normals.size() == m.positions.size());
            const Bounds b = m.bounds();
            CHECK(b.min_ws.x == Approx(-12.0f));
            CHECK(b.max_ws.x == Approx(12.0f));
            CHECK(b.min_ws.z == Approx(-12.0f));
            CHECK(b.max_ws.z == Approx(12.0f));
            for (const vec3& p : m.positions) REQUIRE(isFinite(p));
            for (const auto& tri : m.triangles)
                for (uint32_t i : tri) REQUIRE(i < m.positions.size());
            CHECK(parseTerrainKind(terrainKindName(kind)) == kind);
        }
    }
    SECTION("unknown kind name") { CHECK_FALSE(parseTerrainKind("volcano").has_value()); }
}

TEST_CASE("Terrain::generate is deterministic per seed", "[world][terrain][determinism]") {
    for (TerrainKind kind : kAllKinds) {
        SECTION(std::string(terrainKindName(kind))) {
            auto a = Terrain::generate(small(kind, 11));
            auto b = Terrain::generate(small(kind, 11));
            REQUIRE(a.ok());
            REQUIRE(b.ok());
            CHECK(meshHash(a->mesh()) == meshHash(b->mesh()));
            if (kind == TerrainKind::kHills || kind == TerrainKind::kBoulders ||
                kind == TerrainKind::kGaps || kind == TerrainKind::kPlayground) {
                auto c = Terrain::generate(small(kind, 12));
                REQUIRE(c.ok());
                CHECK(meshHash(a->mesh()) != meshHash(c->mesh()));
            }
        }
    }
}

TEST_CASE("Terrain::heightAt is the exact mesh height of the analytic profiles",
          "[world][terrain][property]") {
    SECTION("flat is zero everywhere") {
        auto t = Terrain::generate(small(TerrainKind::kFlat, 1));
        REQUIRE(t.ok());
        Rng rng(1);
        for (int i = 0; i < 500; ++i)
            CHECK(t->heightAt(rng.uniform(-12, 12), rng.uniform(-12, 12)) == 0.0f);
        CHECK(t->exact());
    }
    SECTION("ramp and stairs agree with AnalyticGround") {
        for (uint64_t seed = 1; seed <= 20; ++seed) {
            Rng rng(seed);
            TerrainSettings rs = small(TerrainKind::kRamp, seed);
            rs.ramp_slope_deg = rng.uniform(5.0f, 60.0f);
            rs.ramp_height_m = rng.uniform(0.5f, 3.0f);
            auto ramp = Terrain::generate(rs);
            REQUIRE(ramp.ok());
            const float run = rs.ramp_height_m / std::tan(glm::radians(rs.ramp_slope_deg));
            const AnalyticGround ra = AnalyticGround::ramp(
                -0.5f * run, glm::radians(rs.ramp_slope_deg), rs.ramp_height_m);

            TerrainSettings ss = small(TerrainKind::kStairs, seed);
            ss.stair_count = 1 + int(rng.below(12));
            ss.stair_run_m = rng.uniform(0.2f, 1.5f);
            ss.stair_rise_m = rng.uniform(0.05f, 0.4f);
            auto stairs = Terrain::generate(ss);
            REQUIRE(stairs.ok());
            const float x0 = -0.5f * float(ss.stair_count) * ss.stair_run_m;
            const AnalyticGround sa =
                AnalyticGround::stairs(x0, ss.stair_run_m, ss.stair_rise_m, ss.stair_count);
            for (int i = 0; i < 200; ++i) {
                const float x = rng.uniform(-12, 12), z = rng.uniform(-12, 12);
                CHECK(ramp->heightAt(x, z) == Approx(ra.heightAt(vec3(x, 0, z))).margin(1e-5));
                // Away from the risers, where a float rounding of x may pick either side.
                bool near_wall = false;
                for (int k = 0; k < ss.stair_count; ++k)
                    near_wall |= std::abs(x - (x0 + float(k) * ss.stair_run_m)) < 1e-4f;
                if (!near_wall)
                    CHECK(stairs->heightAt(x, z) ==
                          Approx(sa.heightAt(vec3(x, 0, z))).margin(1e-5));
            }
        }
    }
    SECTION("gaps follow their own profile: deep floors between walls") {
        for (uint64_t seed = 1; seed <= 20; ++seed) {
            auto t = Terrain::generate(small(TerrainKind::kGaps, seed));
            REQUIRE(t.ok());
            const auto& k = t->profile();
            REQUIRE(k.size() == 4u * 4u);
            const AnalyticGround a(k, vec3(0, 1, 0), vec3(1, 0, 0));
            Rng rng(seed);
            for (int i = 0; i < 200; ++i) {
                const float x = rng.uniform(-12, 12), z = rng.uniform(-12, 12);
                CHECK(t->heightAt(x, z) == Approx(a.heightAt(vec3(x, 0, z))).margin(1e-5));
            }
            for (size_t g = 0; g < k.size(); g += 4) {
                const float mid = 0.5f * (k[g].x + k[g + 2].x);
                CHECK(t->heightAt(mid, 0.0f) == Approx(-3.0f));
            }
        }
    }
    SECTION("hills and boulders: the mesh interpolates the smooth field at its vertices") {
        for (TerrainKind kind :
             {TerrainKind::kHills, TerrainKind::kBoulders, TerrainKind::kPlayground}) {
            auto t = Terrain::generate(small(kind, 5));
            REQUIRE(t.ok());
            CHECK_FALSE(t->exact());
            float spread = 0.0f;
            const auto& k = t->profile();
            for (const vec3& p : t->mesh().positions) {
                bool on_wall = false;  // the lower vertex of a wall: heightAt gives the upper one
                for (size_t j = 0; j + 1 < k.size(); ++j)
                    on_wall |= k[j].x == k[j + 1].x && k[j].x == p.x;
                if (on_wall) continue;
                CHECK(t->heightAt(p.x, p.z) == Approx(p.y).margin(1e-5));
                if (std::abs(p.x) < 11.9f && std::abs(p.z) < 11.9f)
                    CHECK(t->smoothHeightAt(p.x, p.z) == Approx(p.y).margin(1e-5));
                spread = std::max(spread, std::abs(p.y));
            }
            CHECK(spread > 0.1f);  // the field is not flat
        }
    }
}

TEST_CASE("Terrain::generate refuses bad settings", "[world][terrain]") {
    auto expectError = [](TerrainSettings s, const char* field) {
        auto t = Terrain::generate(s);
        REQUIRE_FALSE(t.ok());
        INFO(t.error());
        CHECK(t.error().find(field) != std::string::npos);
        CHECK(t.error().find('\n') == std::string::npos);
    };
    TerrainSettings s;
    SECTION("cells") {
        s.cells = 0;
        expectError(s, "cells");
        s.cells = 100000;
        expectError(s, "cells");
    }
    SECTION("size") {
        s.size_m = std::nanf("");
        expectError(s, "size_m");
        s.size_m = -1.0f;
        expectError(s, "size_m");
    }
    SECTION("slope and ranges") {
        s.ramp_slope_deg = 90.0f;
        expectError(s, "ramp_slope_deg");
        s = TerrainSettings{};
        s.boulder_radius_max_m = 0.1f;  // below the minimum
        expectError(s, "boulder_radius_max_m");
        s = TerrainSettings{};
        s.hills_octaves = 0;
        expectError(s, "hills_octaves");
    }
}
