// World::boxClear, the broad phase of the clearance tests: what it calls clear holds no
// geometry (the rays agree), on every terrain kind, with static, moving and far obstacles,
// slivers, cell edges and sheared poses; and it is not vacuous.

#include "tarsus/world/world.h"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "tarsus/core/rng.h"
#include "terrain_util.h"

using namespace tarsus;
using namespace tarsus::world;
using test::kAllKinds;
using test::makeTerrain;

namespace {

// No ray inside a box the world calls clear hits anything: a grid of vertical rays through
// its whole height, its diagonals, and random segments inside it.
int checkClearBoxIsEmpty(const World& w, const vec3& lo, const vec3& hi, Rng& rng) {
    int failures = 0;
    for (int i = 0; i <= 4; ++i)
        for (int k = 0; k <= 4; ++k) {
            const vec3 top(glm::mix(lo.x, hi.x, float(i) / 4.0f), hi.y,
                           glm::mix(lo.z, hi.z, float(k) / 4.0f));
            if (!w.segmentClear(top, vec3(top.x, lo.y, top.z), 0.0f)) ++failures;
        }
    if (!w.segmentClear(lo, hi, 0.0f)) ++failures;
    if (!w.segmentClear(vec3(lo.x, lo.y, hi.z), vec3(hi.x, hi.y, lo.z), 0.0f)) ++failures;
    for (int j = 0; j < 4; ++j) {
        const vec3 a(rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y), rng.uniform(lo.z, hi.z));
        const vec3 b(rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y), rng.uniform(lo.z, hi.z));
        if (!w.segmentClear(a, b, 0.0f)) ++failures;
    }
    return failures;
}

}  // namespace

TEST_CASE(
    "World::boxClear: a clear box holds no geometry, and boxes through the ground are "
    "never clear",
    "[world][clearance][property]") {
    for (TerrainKind kind : kAllKinds) {
        for (uint64_t seed = 1; seed <= 3; ++seed) {
            CAPTURE(int(kind), seed);
            const Terrain t = makeTerrain(kind, seed);
            World w;
            REQUIRE(w.setTerrain(t.mesh()).ok());
            w.commit();
            Rng rng(seed * 31 + uint64_t(kind));
            const float h = 0.5f * t.settings().size_m;
            int clear = 0, failures = 0;
            for (int i = 0; i < 400; ++i) {
                // A box of 1 to 30 cm whose bottom lies from 5 cm below to 40 cm above the
                // ground under its centre (away from the terrain's border).
                const vec3 size(rng.uniform(0.01f, 0.3f), rng.uniform(0.01f, 0.3f),
                                rng.uniform(0.01f, 0.3f));
                const float x = rng.uniform(-h + 0.5f, h - 0.5f),
                            z = rng.uniform(-h + 0.5f, h - 0.5f);
                const float ground = t.heightAt(x, z);
                const vec3 lo(x - 0.5f * size.x, ground + rng.uniform(-0.05f, 0.4f),
                              z - 0.5f * size.z);
                const vec3 hi = lo + size;
                const bool c = w.boxClear(lo, hi);
                if (lo.y < ground && hi.y > ground) CHECK_FALSE(c);
                if (!c) continue;
                ++clear;
                failures += checkClearBoxIsEmpty(w, lo, hi, rng);
            }
            CHECK(failures == 0);
            // Not vacuous: most boxes well above the ground are found clear.
            CHECK(clear > 100);
        }
    }
}

TEST_CASE(
    "World::boxClear sees static and moving obstacles, obstacles beyond the terrain, and "
    "a replaced terrain",
    "[world][clearance][dynamic]") {
    const Terrain flat = makeTerrain(TerrainKind::kFlat, 1);  // 24 m square at y = 0
    World w;
    REQUIRE(w.setTerrain(flat.mesh()).ok());
    ObstacleDesc crate;
    crate.half_extents_m = vec3(0.5f);
    crate.pose_ws = glm::translate(mat4(1.0f), vec3(2, 0.5f, 0));
    REQUIRE(w.addObstacle(crate).ok());
    ObstacleDesc far_ball;  // beyond the terrain's edge
    far_ball.shape = ObstacleShape::kSphere;
    far_ball.radius_m = 0.5f;
    far_ball.pose_ws = glm::translate(mat4(1.0f), vec3(40, 2, 0));
    REQUIRE(w.addObstacle(far_ball).ok());
    ObstacleDesc mover;
    mover.shape = ObstacleShape::kSphere;
    mover.radius_m = 0.3f;
    mover.pose_ws = glm::translate(mat4(1.0f), vec3(-3, 1, 0));
    mover.motion.kind = MotionKind::kUser;
    const auto mover_id = w.addObstacle(mover);
    REQUIRE(mover_id.ok());
    w.commit();
    const auto around = [](const vec3& c, float r) { return std::pair(c - vec3(r), c + vec3(r)); };
    const auto clear = [&](std::pair<vec3, vec3> b) { return w.boxClear(b.first, b.second); };

    CHECK(clear(around(vec3(0, 1, 0), 0.1f)));            // open air above flat ground
    CHECK_FALSE(clear(around(vec3(2, 1.05f, 0), 0.1f)));  // the crate's top
    CHECK(clear(around(vec3(2, 1.2f, 0), 0.1f)));         // just above it
    CHECK_FALSE(clear(around(vec3(40, 2.4f, 0), 0.2f)));  // the ball beyond the terrain
    CHECK(clear(around(vec3(40, 4, 0), 0.2f)));
    CHECK_FALSE(clear(around(vec3(-3, 1.25f, 0), 0.1f)));  // the mover's bounding sphere
    // Moved away: clear once committed.
    REQUIRE(w.setTransform(*mover_id, glm::translate(mat4(1.0f), vec3(-3, 5, 0))).ok());
    w.commit();
    CHECK(clear(around(vec3(-3, 1.25f, 0), 0.1f)));
    CHECK_FALSE(clear(around(vec3(-3, 5, 0), 0.1f)));

    // A higher terrain replaces the flat one: the static obstacles stay, the ground moves up.
    TriangleMesh raised = flat.mesh();
    for (vec3& p : raised.positions) p.y += 1.0f;
    REQUIRE(w.setTerrain(raised).ok());
    w.commit();
    CHECK_FALSE(clear(around(vec3(0, 1, 0), 0.1f)));
    CHECK(clear(around(vec3(0, 1.3f, 0), 0.1f)));
    CHECK_FALSE(clear(around(vec3(2, 1.05f, 0), 0.1f)));
    CHECK_FALSE(clear(around(vec3(40, 2.4f, 0), 0.2f)));
    // Boxes that are not finite are never clear.
    CHECK_FALSE(w.boxClear(vec3(0, 5, 0), vec3(std::nanf(""), 6, 1)));
}

TEST_CASE("World::boxClear without a terrain: only the obstacles count", "[world][clearance]") {
    World w;
    CHECK(w.boxClear(vec3(-1), vec3(1)));
    ObstacleDesc crate;
    crate.half_extents_m = vec3(0.5f);
    REQUIRE(w.addObstacle(crate).ok());
    w.commit();
    CHECK_FALSE(w.boxClear(vec3(-0.1f), vec3(0.1f)));
    CHECK(w.boxClear(vec3(1, -0.1f, -0.1f), vec3(1.2f, 0.1f, 0.1f)));
}

TEST_CASE(
    "World::boxClear on many large overlapping triangles: the grid stops building and "
    "every box goes to the rays",
    "[world][clearance]") {
    // 3,000 triangles each spanning the whole 100 m square at heights 0 to 3 m: filling
    // the cells under every one of them would update three billion cells.
    TriangleMesh m;
    Rng rng(5);
    for (int i = 0; i < 3000; ++i) {
        const auto base = uint32_t(m.positions.size());
        const float y = rng.uniform(0.0f, 3.0f);
        m.positions.push_back(vec3(-50, y, -50));
        m.positions.push_back(vec3(50, y, -50));
        m.positions.push_back(vec3(0, y, 50));
        m.triangles.push_back({base, base + 1, base + 2});
    }
    World w;
    REQUIRE(w.setTerrain(m).ok());
    w.commit();
    // Far above every triangle, yet not vouched for: the grid gave up.
    CHECK_FALSE(w.boxClear(vec3(-1, 10, -1), vec3(1, 11, 1)));
    CHECK(w.segmentClear(vec3(-1, 10, 0), vec3(1, 10, 0), 0.1f));
    // A modest terrain in the same world builds its grid again.
    REQUIRE(w.setTerrain(makeTerrain(TerrainKind::kFlat, 1).mesh()).ok());
    w.commit();
    CHECK(w.boxClear(vec3(-0.1f, 1, -0.1f), vec3(0.1f, 1.2f, 0.1f)));
}

TEST_CASE("World::boxClear: slivers, faces on a cell's edge and sheared movers are seen",
          "[world][clearance]") {
    SECTION("a sliver triangle's plane from float edges is not its own: its top bounds it") {
        // Triangles 2 to 8 m long with their third corner 0.01 to 10 mm off the first
        // edge, any slope, over a floor far below; a millimetre box just under any point of
        // one is never clear.
        Rng rng(11);
        TriangleMesh m;
        m.positions = {vec3(-40, -10, -40), vec3(40, -10, -40), vec3(-40, -10, 40),
                       vec3(40, -10, 40)};
        m.triangles = {{0, 2, 1}, {1, 2, 3}};
        std::vector<std::array<vec3, 3>> slivers;
        for (int i = 0; i < 300; ++i) {
            const vec3 a(rng.uniform(-30, 30), rng.uniform(0, 2), rng.uniform(-30, 30));
            const float angle = rng.uniform(0.0f, 6.2832f), length = rng.uniform(2.0f, 8.0f);
            const vec3 b =
                a + vec3(length * std::cos(angle), rng.uniform(-2, 2), length * std::sin(angle));
            const vec3 off = glm::normalize(glm::cross(b - a, rng.unitVector()));
            const vec3 c = a + (b - a) * rng.uniform(0.3f, 1.0f) +
                           off * std::pow(10.0f, rng.uniform(-5.0f, -2.0f));
            const auto base = uint32_t(m.positions.size());
            m.positions.insert(m.positions.end(), {a, b, c});
            m.triangles.push_back({base, base + 1, base + 2});
            slivers.push_back({a, b, c});
        }
        World w;
        REQUIRE(w.setTerrain(m).ok());
        w.commit();
        int called_clear = 0;
        for (const auto& t : slivers)
            for (int s = 0; s < 40; ++s) {
                float u = rng.uniform(), v = rng.uniform();
                if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
                const vec3 p = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                called_clear += w.boxClear(p - vec3(1e-3f, 0.0f, 1e-3f), p + vec3(1e-3f));
            }
        CHECK(called_clear == 0);
    }
    SECTION("a face on the float just below a cell's edge") {
        // On a 97.3 m square the grid's cells are 9.597 cm wide; the face at x = X lies at
        // 15.99999905 cells, whose floor is 15.
        const float size = 97.3f, X = 1.535515547f;
        TriangleMesh floor;
        floor.positions = {vec3(0, 0, 0), vec3(size, 0, 0), vec3(0, 0, size), vec3(size, 0, size)};
        floor.triangles = {{0, 2, 1}, {1, 2, 3}};
        World w;
        REQUIRE(w.setTerrain(floor).ok());
        ObstacleDesc o;
        o.shape = ObstacleShape::kMesh;
        const float xl = X - 0.05f;
        o.mesh.positions = {vec3(xl, 0, 1), vec3(X, 0, 1), vec3(xl, 0.4f, 1), vec3(X, 0.4f, 1),
                            vec3(xl, 0, 2), vec3(X, 0, 2), vec3(xl, 0.4f, 2), vec3(X, 0.4f, 2)};
        o.mesh.triangles = {{1, 3, 7}, {1, 7, 5}, {0, 2, 6}, {0, 6, 4}, {2, 3, 7}, {2, 7, 6}};
        REQUIRE(w.addObstacle(o).ok());
        w.commit();
        const vec3 lo(X, 0.1f, 1.2f), hi(X + 0.3f, 0.3f, 1.8f);
        REQUIRE_FALSE(w.segmentClear(vec3(X + 0.3f, 0.2f, 1.5f), vec3(X, 0.2f, 1.5f), 0.0f));
        CHECK_FALSE(w.boxClear(lo, hi));
        CHECK(w.boxClear(lo + vec3(0.01f, 0, 0), hi));  // a centimetre off the face: clear
    }
    SECTION("a mover under a sheared pose") {
        // Columns (1,0,0), (1,1,0), (1,0,1): the corner (1,1,1) of a unit box goes to
        // (3,6,1), beyond the bounding sphere its longest column scales.
        auto w = std::make_unique<World>();
        REQUIRE(w->setTerrain(makeTerrain(TerrainKind::kFlat, 1).mesh()).ok());
        ObstacleDesc d;
        d.half_extents_m = vec3(1.0f);
        d.motion.kind = MotionKind::kUser;
        const auto id = w->addObstacle(d);
        REQUIRE(id.ok());
        mat4 shear(1.0f);
        shear[1] = vec4(1, 1, 0, 0);
        shear[2] = vec4(1, 0, 1, 0);
        shear[3] = vec4(0, 5, 0, 1);
        REQUIRE(w->setTransform(*id, shear).ok());
        w->commit();
        const vec3 lo(2.6f, 5.7f, 0.7f), hi(2.9f, 5.95f, 0.95f);
        Ray inside;  // across the box toward -x, into the sheared box's slanted face
        inside.origin_ws = vec3(2.89f, 5.9f, 0.9f);
        inside.direction_ws = vec3(-1, 0, 0);
        inside.t_max_m = 0.25f;
        REQUIRE(w->raycast(inside).hit);
        CHECK_FALSE(w->boxClear(lo, hi));
    }
}
