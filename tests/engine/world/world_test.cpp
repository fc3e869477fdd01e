#include "tarsus/world/world.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <thread>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <glm/gtc/matrix_transform.hpp>

#include "tarsus/core/hash.h"
#include "tarsus/core/rng.h"
#include "tarsus/world/analytic_ground.h"
#include "tarsus/world/mesh_io.h"
#include "tarsus/world/terrain.h"
#include "terrain_util.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::world;

namespace {

using test::kAllKinds;
using test::makeTerrain;

Ray downRay(float x, float z, float from_y = 20.0f) {
    Ray r;
    r.origin_ws = vec3(x, from_y, z);
    r.direction_ws = vec3(0, -1, 0);
    r.t_max_m = 100.0f;
    return r;
}

// Down-rays at random points (away from vertical walls, where the exact side is a
// matter of rounding) hit at the terrain's height within 1e-4.
void checkDownRays(const World& w, const Terrain& t, uint64_t seed, int count) {
    Rng rng(seed);
    const float h = 0.5f * t.settings().size_m - 1e-3f;
    int checked = 0;
    for (int i = 0; i < count; ++i) {
        const float x = rng.uniform(-h, h), z = rng.uniform(-h, h);
        bool near_wall = false;
        const auto& k = t.profile();
        for (size_t j = 0; j + 1 < k.size(); ++j)
            near_wall |= k[j].x == k[j + 1].x && std::abs(x - k[j].x) < 1e-3f;
        if (near_wall) continue;
        const RayHit hit = w.raycast(downRay(x, z));
        REQUIRE(hit.hit);
        CHECK(hit.geometry_id == World::kTerrainId);
        CHECK(hit.point_ws.y == Approx(t.heightAt(x, z)).margin(1e-4));
        CHECK(hit.distance_m == Approx(20.0f - t.heightAt(x, z)).margin(1e-4));
        CHECK(hit.normal_ws.y > 0.0f);  // faces the ray's origin, above
        CHECK(glm::length(hit.normal_ws) == Approx(1.0f));
        ++checked;
    }
    CHECK(checked > count / 2);
}

}  // namespace

TEST_CASE("World::raycast down-rays agree with Terrain::heightAt", "[world][raycast][property]") {
    for (TerrainKind kind : kAllKinds) {
        SECTION(std::string("generated ") + std::string(terrainKindName(kind))) {
            for (uint64_t seed = 1; seed <= 4; ++seed) {
                const Terrain t = makeTerrain(kind, seed);
                World w;
                REQUIRE(w.setTerrain(t.mesh()).ok());
                w.commit();
                checkDownRays(w, t, seed * 31, 300);
            }
        }
    }
    SECTION("exported to OBJ and PLY, then loaded") {
        test::TempDir dir;
        for (TerrainKind kind : kAllKinds) {
            const Terrain t = makeTerrain(kind, 9);
            for (const char* ext : {".obj", ".ply"}) {
                const std::string path = dir.file(std::string(terrainKindName(kind)) + ext);
                REQUIRE(saveMesh(t.mesh(), path).ok());
                auto loaded = loadMesh(path);
                REQUIRE(loaded.ok());
                World w;
                REQUIRE(w.setTerrain(loaded->mesh).ok());
                w.commit();
                checkDownRays(w, t, 77, 200);
            }
        }
    }
    SECTION("a z-up export loaded with --up z matches too") {
        test::TempDir dir;
        const Terrain t = makeTerrain(TerrainKind::kHills, 3);
        TriangleMesh zup = t.mesh();
        // World (x, y, z) -> file (x, -z, y): the inverse of the loader's z-up rotation.
        for (vec3& p : zup.positions) p = vec3(p.x, -p.z, p.y);
        const std::string path = dir.file("zup.ply");
        REQUIRE(saveMesh(zup, path).ok());
        MeshLoadSettings s;
        s.up = UpAxis::kZ;
        auto loaded = loadMesh(path, s);
        REQUIRE(loaded.ok());
        World w;
        REQUIRE(w.setTerrain(loaded->mesh).ok());
        w.commit();
        checkDownRays(w, t, 5, 200);
    }
}

TEST_CASE("World::raycast hits obstacles with their tag, id and normal", "[world][obstacles]") {
    // Static obstacles are baked in the static BVH, kUser ones live in the refit movers:
    // both paths must give the same answers.
    const MotionKind kind = GENERATE(MotionKind::kStatic, MotionKind::kUser);
    const Terrain flat = makeTerrain(TerrainKind::kFlat, 1);
    World w;
    REQUIRE(w.setTerrain(flat.mesh()).ok());
    ObstacleDesc box;
    box.half_extents_m = vec3(1.0f, 0.5f, 1.0f);
    box.pose_ws = glm::translate(mat4(1.0f), vec3(0, 0.5f, 0));
    box.tag = SurfaceTag::kWalkable;
    box.motion.kind = kind;
    const auto box_id = w.addObstacle(box);
    ObstacleDesc sphere;
    sphere.shape = ObstacleShape::kSphere;
    sphere.radius_m = 0.75f;
    sphere.pose_ws = glm::translate(mat4(1.0f), vec3(5, 1, 0));
    sphere.tag = SurfaceTag::kForbidden;
    sphere.motion.kind = kind;
    const auto sphere_id = w.addObstacle(sphere);
    ObstacleDesc capsule;
    capsule.shape = ObstacleShape::kCapsule;
    capsule.radius_m = 0.3f;
    capsule.half_height_m = 1.0f;
    capsule.pose_ws = glm::translate(mat4(1.0f), vec3(-5, 2, 0));
    capsule.tag = SurfaceTag::kForbidden;
    capsule.motion.kind = kind;
    const auto capsule_id = w.addObstacle(capsule);
    ObstacleDesc tilted = box;  // rotated 45 degrees about z
    tilted.pose_ws = glm::rotate(glm::translate(mat4(1.0f), vec3(0, 1, 6)), kPi / 4, vec3(0, 0, 1));
    tilted.motion.kind = kind;
    const auto tilted_id = w.addObstacle(tilted);
    REQUIRE(box_id.ok());
    REQUIRE(sphere_id.ok());
    REQUIRE(capsule_id.ok());
    REQUIRE(tilted_id.ok());
    w.commit();

    SECTION("box top") {
        const RayHit h = w.raycast(downRay(0.3f, -0.2f));
        REQUIRE(h.hit);
        CHECK(h.geometry_id == *box_id);
        CHECK(h.tag == SurfaceTag::kWalkable);
        CHECK(h.point_ws.y == Approx(1.0f).margin(1e-5));
        CHECK(h.normal_ws.y == Approx(1.0f).margin(1e-5));
    }
    SECTION("sphere: exact distance, forbidden, radial normal") {
        const RayHit h = w.raycast(downRay(5.0f, 0.0f));
        REQUIRE(h.hit);
        CHECK(h.geometry_id == *sphere_id);
        CHECK(h.tag == SurfaceTag::kForbidden);
        CHECK(h.point_ws.y == Approx(1.75f).margin(1e-4));
        Ray side;
        side.origin_ws = vec3(0.0f, 1.0f, 0.3f);
        side.origin_ws.x = 10.0f;
        side.direction_ws = vec3(-1, 0, 0);
        const RayHit hs = w.raycast(side);
        REQUIRE(hs.hit);
        CHECK(hs.geometry_id == *sphere_id);
        const vec3 radial = glm::normalize(hs.point_ws - vec3(5, 1, 0));
        CHECK(glm::dot(hs.normal_ws, radial) == Approx(1.0f).margin(1e-3));
    }
    SECTION("capsule: top cap and side") {
        const RayHit h = w.raycast(downRay(-5.0f, 0.0f));
        REQUIRE(h.hit);
        CHECK(h.geometry_id == *capsule_id);
        CHECK(h.point_ws.y == Approx(3.3f).margin(1e-3));
        Ray side;
        side.origin_ws = vec3(-5.0f, 1.5f, 5.0f);
        side.direction_ws = vec3(0, 0, -1);
        const RayHit hs = w.raycast(side);
        REQUIRE(hs.hit);
        CHECK(hs.geometry_id == *capsule_id);
        CHECK(hs.point_ws.z == Approx(0.3f).margin(1e-3));
        CHECK(hs.normal_ws.z == Approx(1.0f).margin(1e-3));
        // Bottom cap, from below the ground plane's level is hidden by the terrain: from the side.
        Ray low;
        low.origin_ws = vec3(-5.0f, 0.75f, 5.0f);
        low.direction_ws = vec3(0, 0, -1);
        const RayHit hl = w.raycast(low);
        REQUIRE(hl.hit);
        CHECK(hl.geometry_id == *capsule_id);
        CHECK(hl.point_ws.z == Approx(std::sqrt(0.09f - 0.0625f)).margin(1e-3));
    }
    SECTION("rotated box: world-space normal") {
        const RayHit h = w.raycast(downRay(0.2f, 6.0f));
        REQUIRE(h.hit);
        CHECK(h.geometry_id == *tilted_id);
        CHECK(std::abs(h.normal_ws.x) == Approx(std::sqrt(0.5f)).margin(1e-4));
        CHECK(h.normal_ws.y == Approx(std::sqrt(0.5f)).margin(1e-4));
    }
    SECTION("miss, t_max and invalid rays") {
        Ray up = downRay(20.0f, 20.0f);  // outside the terrain's footprint
        CHECK_FALSE(w.raycast(up).hit);
        Ray shortr = downRay(0.0f, 0.0f);
        shortr.t_max_m = 5.0f;
        CHECK_FALSE(w.raycast(shortr).hit);
        Ray nan = downRay(std::nanf(""), 0.0f);
        CHECK_FALSE(w.raycast(nan).hit);
        Ray zero = downRay(0.0f, 0.0f);
        zero.direction_ws = vec3(0.0f);
        CHECK_FALSE(w.raycast(zero).hit);
    }
    SECTION("groundBelow along an arbitrary up vector: a wall") {
        const RayHit h = w.groundBelow(vec3(3.0f, 0.5f, 0.0f), vec3(1, 0, 0), 0.0f, 10.0f);
        REQUIRE(h.hit);  // looking along -x from x = 3: the box's +x face at x = 1
        CHECK(h.geometry_id == *box_id);
        CHECK(h.point_ws.x == Approx(1.0f).margin(1e-5));
        CHECK(h.normal_ws.x == Approx(1.0f).margin(1e-5));
    }
    SECTION("per-triangle terrain tags") {
        TriangleMesh m = flat.mesh();
        m.setTag(SurfaceTag::kForbidden);
        World w2;
        REQUIRE(w2.setTerrain(m).ok());
        w2.commit();
        const RayHit h = w2.raycast(downRay(3.0f, 3.0f));
        REQUIRE(h.hit);
        CHECK(h.tag == SurfaceTag::kForbidden);
        CHECK_FALSE(w2.geometryMoves(World::kTerrainId));
    }
}

TEST_CASE("World obstacles move within the frame they are committed", "[world][dynamic]") {
    const Terrain flat = makeTerrain(TerrainKind::kFlat, 1);
    World w;
    REQUIRE(w.setTerrain(flat.mesh()).ok());
    ObstacleDesc plat;
    plat.half_extents_m = vec3(1.0f, 0.25f, 1.0f);
    plat.pose_ws = glm::translate(mat4(1.0f), vec3(0, 1, 0));
    plat.motion.kind = MotionKind::kBackAndForth;
    plat.motion.amplitude_ws = vec3(3, 0, 0);
    plat.motion.period_s = 4.0f;
    const auto id = w.addObstacle(plat);
    REQUIRE(id.ok());
    ObstacleDesc still = plat;
    still.motion = Motion{};
    still.pose_ws = glm::translate(mat4(1.0f), vec3(0, 1, 8));
    const auto still_id = w.addObstacle(still);
    REQUIRE(still_id.ok());
    w.update(0.0f);
    w.commit();

    SECTION("back-and-forth: the platform leaves and the ground appears") {
        REQUIRE(w.raycast(downRay(0, 0)).geometry_id == *id);
        w.update(1.0f);  // quarter period: at +3 m
        w.commit();
        const RayHit there = w.raycast(downRay(3, 0));
        CHECK(there.geometry_id == *id);
        CHECK(there.point_ws.y == Approx(1.25f).margin(1e-5));
        const RayHit gone = w.raycast(downRay(0, 0));
        CHECK(gone.geometry_id == World::kTerrainId);
        CHECK(gone.point_ws.y == Approx(0.0f).margin(1e-5));
        CHECK(w.geometryTransform(*id)[3].x == Approx(3.0f).margin(1e-5));
    }
    SECTION("a foot planted on the platform is carried") {
        const RayHit plant = w.raycast(downRay(0.4f, -0.3f));
        REQUIRE(plant.geometry_id == *id);
        REQUIRE(w.geometryMoves(*id));
        CHECK_FALSE(w.geometryMoves(*still_id));
        CHECK_FALSE(w.geometryMoves(World::kTerrainId));
        const vec3 foot_ls =
            vec3(glm::inverse(w.geometryTransform(*id)) * vec4(plant.point_ws, 1.0f));
        Rng rng(3);
        for (int i = 0; i < 20; ++i) {
            w.update(rng.uniform(0.0f, 10.0f));
            w.commit();
            const vec3 foot_ws = vec3(w.geometryTransform(*id) * vec4(foot_ls, 1.0f));
            const RayHit h = w.raycast(downRay(foot_ws.x, foot_ws.z));
            CHECK(h.geometry_id == *id);
            CHECK(h.point_ws.y == Approx(foot_ws.y).margin(1e-5));
        }
    }
    SECTION("setTransform by hand, then rotation and path motions") {
        const Status refused =
            w.setTransform(*still_id, glm::translate(mat4(1.0f), vec3(0, 2, -6)));
        REQUIRE_FALSE(refused.ok());
        CHECK(refused.error().find("kUser") != std::string::npos);
        ObstacleDesc hand = still;
        hand.motion.kind = MotionKind::kUser;
        hand.pose_ws = glm::translate(mat4(1.0f), vec3(0, 1, -10));
        const auto hand_id = w.addObstacle(hand);
        REQUIRE(hand_id.ok());
        CHECK(w.geometryMoves(*hand_id));
        w.commit();
        CHECK(w.raycast(downRay(0, -10)).geometry_id == *hand_id);
        REQUIRE(w.setTransform(*hand_id, glm::translate(mat4(1.0f), vec3(0, 2, -6))).ok());
        w.commit();
        CHECK(w.raycast(downRay(0, -6)).point_ws.y == Approx(2.25f).margin(1e-5));
        CHECK(w.raycast(downRay(0, -10)).geometry_id == World::kTerrainId);
        CHECK(w.raycast(downRay(0, 8)).geometry_id == *still_id);

        ObstacleDesc bar;  // a long bar spinning about y
        bar.half_extents_m = vec3(3.0f, 0.1f, 0.2f);
        bar.pose_ws = glm::translate(mat4(1.0f), vec3(-8, 1, -8));
        bar.motion.kind = MotionKind::kRotation;
        bar.motion.axis_ws = vec3(0, 1, 0);
        bar.motion.angular_speed_rad_s = kPi / 2;  // a quarter turn per second
        const auto bar_id = w.addObstacle(bar);
        ObstacleDesc cart;
        cart.half_extents_m = vec3(0.5f);
        cart.motion.kind = MotionKind::kPath;
        cart.motion.path_ws = {vec3(8, 1, -8), vec3(8, 1, 0), vec3(0, 1, 0)};
        cart.motion.speed_m_s = 2.0f;
        cart.motion.loop = false;
        const auto cart_id = w.addObstacle(cart);
        REQUIRE(bar_id.ok());
        REQUIRE(cart_id.ok());
        w.update(0.0f);
        w.commit();
        CHECK(w.raycast(downRay(-10.5f, -8)).geometry_id == *bar_id);
        CHECK(w.raycast(downRay(-8, -10.5f)).geometry_id == World::kTerrainId);
        CHECK(w.raycast(downRay(8, -8)).geometry_id == *cart_id);
        w.update(1.0f);
        w.commit();
        CHECK(w.raycast(downRay(-10.5f, -8)).geometry_id == World::kTerrainId);
        CHECK(w.raycast(downRay(-8, -10.5f)).geometry_id == *bar_id);
        CHECK(w.raycast(downRay(8, -6)).geometry_id == *cart_id);  // 2 m along the path
        w.update(6.0f);  // 12 m: 8 m down the first leg, 4 m along the second
        w.commit();
        CHECK(w.raycast(downRay(4, 0)).geometry_id == *cart_id);
        w.update(13.0f);  // 26 m: the end is at 16 m, so 10 m back, i.e. 6 m from the start
        w.commit();
        CHECK(w.raycast(downRay(8, -2)).geometry_id == *cart_id);
        CHECK(w.raycast(downRay(4, 0)).geometry_id == World::kTerrainId);
    }
    SECTION("bad obstacles and ids are refused with a message") {
        ObstacleDesc d;
        d.shape = ObstacleShape::kSphere;
        d.radius_m = 0.0f;
        auto r = w.addObstacle(d);
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().find("radius_m") != std::string::npos);
        d.shape = ObstacleShape::kMesh;
        d.mesh.positions = {vec3(0), vec3(1, 0, 0)};
        d.mesh.triangles = {{0, 1, 5}};
        auto m = w.addObstacle(d);
        REQUIRE_FALSE(m.ok());
        CHECK(m.error().find("uses vertex 5 of 2") != std::string::npos);
        ObstacleDesc p;
        p.motion.kind = MotionKind::kPath;
        auto pr = w.addObstacle(p);
        REQUIRE_FALSE(pr.ok());
        CHECK(pr.error().find("path") != std::string::npos);
        CHECK_FALSE(w.setTransform(999, mat4(1.0f)).ok());
        CHECK_FALSE(w.setTransform(World::kTerrainId, mat4(1.0f)).ok());
        CHECK_FALSE(w.setTransform(*id, mat4(0.0f)).ok());
        TriangleMesh empty;
        CHECK_FALSE(w.setTerrain(empty).ok());
        TriangleMesh nan_mesh = flat.mesh();
        nan_mesh.positions[3].y = std::nanf("");
        const Status st = w.setTerrain(nan_mesh);
        REQUIRE_FALSE(st.ok());
        CHECK(st.error().find("vertex 3 is not finite") != std::string::npos);
        CHECK(w.raycast(downRay(5, 5)).geometry_id == World::kTerrainId);  // the old terrain stays
    }
    SECTION("a world without terrain misses; setTerrain replaces the terrain") {
        World empty_world;
        CHECK_FALSE(empty_world.hasTerrain());
        CHECK_FALSE(empty_world.raycast(downRay(0, 0)).hit);
        const Terrain stairs = makeTerrain(TerrainKind::kStairs, 1);
        REQUIRE(empty_world.setTerrain(flat.mesh()).ok());
        REQUIRE(empty_world.setTerrain(stairs.mesh()).ok());
        empty_world.commit();
        CHECK(empty_world.raycast(downRay(11, 0)).point_ws.y ==
              Approx(stairs.heightAt(11, 0)).margin(1e-4));
        CHECK(stairs.heightAt(11, 0) > 1.0f);
    }
}

TEST_CASE("World::raycastBatch equals raycast", "[world][batch][property]") {
    const Terrain t = makeTerrain(TerrainKind::kPlayground, 4, 32.0f, 64);
    World w;
    REQUIRE(w.setTerrain(t.mesh()).ok());
    ObstacleDesc box;
    box.pose_ws = glm::translate(mat4(1.0f), vec3(1, 3, 1));
    REQUIRE(w.addObstacle(box).ok());
    w.commit();
    for (uint64_t seed = 1; seed <= 50; ++seed) {
        Rng rng(seed);
        const size_t n = 1 + rng.below(40);  // exercises the 16, 8 and 4 packets and tails
        std::vector<Ray> rays(n);
        const vec3 center(rng.uniform(-14, 14), 6.0f, rng.uniform(-14, 14));
        for (Ray& r : rays) {
            r.origin_ws = center + vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
            r.direction_ws =
                glm::normalize(vec3(rng.uniform(-0.3f, 0.3f), -1.0f, rng.uniform(-0.3f, 0.3f)));
            r.t_max_m = rng.uniform(2.0f, 20.0f);
        }
        if (n > 3) rays[2].origin_ws.x = std::nanf("");  // an invalid lane misses alone
        std::vector<RayHit> batch(n);
        w.raycastBatch(rays, batch);
        for (size_t i = 0; i < n; ++i) {
            const RayHit one = w.raycast(rays[i]);
            REQUIRE(batch[i].hit == one.hit);
            if (!one.hit) continue;
            CHECK(batch[i].geometry_id == one.geometry_id);
            CHECK(batch[i].tag == one.tag);
            CHECK(batch[i].distance_m == Approx(one.distance_m).margin(1e-5));
            CHECK(glm::dot(batch[i].normal_ws, one.normal_ws) == Approx(1.0f).margin(1e-5));
        }
    }
}

TEST_CASE("World::segmentClearance", "[world][clearance]") {
    const Terrain flat = makeTerrain(TerrainKind::kFlat, 1);
    World w;
    REQUIRE(w.setTerrain(flat.mesh()).ok());
    ObstacleDesc crate;
    crate.half_extents_m = vec3(0.5f);
    crate.pose_ws = glm::translate(mat4(1.0f), vec3(0, 0.5f, 0));
    crate.tag = SurfaceTag::kForbidden;
    const auto id = w.addObstacle(crate);
    REQUIRE(id.ok());
    w.commit();
    SECTION("clear above the crate") {
        const Clearance c = w.segmentClearance(vec3(-2, 1.5f, 0), vec3(2, 1.5f, 0), 0.1f);
        CHECK(c.clear);
        CHECK(c.geometry_id == kNoGeometry);
    }
    SECTION("blocked through the crate, at the right fraction") {
        const Clearance c = w.segmentClearance(vec3(-2, 0.5f, 0), vec3(2, 0.5f, 0), 0.05f);
        REQUIRE_FALSE(c.clear);
        CHECK(c.geometry_id == *id);
        CHECK(c.tag == SurfaceTag::kForbidden);
        CHECK(c.hit_fraction == Approx(1.5f / 4.0f).margin(1e-4));
    }
    SECTION("the radius matters: a near miss is blocked by a fat capsule") {
        CHECK(w.segmentClearance(vec3(-2, 1.2f, 0), vec3(2, 1.2f, 0), 0.1f).clear);
        CHECK_FALSE(w.segmentClearance(vec3(-2, 1.2f, 0), vec3(2, 1.2f, 0), 0.3f).clear);
    }
    SECTION("the ground blocks a segment dipping into it; polylines") {
        const Clearance c = w.segmentClearance(vec3(3, 1, 0), vec3(5, -1, 0), 0.0f);
        REQUIRE_FALSE(c.clear);
        CHECK(c.geometry_id == World::kTerrainId);
        CHECK(c.hit_fraction == Approx(0.5f).margin(1e-4));
        const vec3 arc[] = {vec3(-2, 0.2f, 0), vec3(-1, 1.5f, 0), vec3(1, 1.5f, 0),
                            vec3(2, 0.2f, 0)};
        CHECK(w.polylineClearance(arc, 0.1f).clear);
        const vec3 low[] = {vec3(-2, 0.2f, 0), vec3(-1, 0.4f, 0), vec3(1, 0.4f, 0),
                            vec3(2, 0.2f, 0)};
        const Clearance lc = w.polylineClearance(low, 0.1f);
        CHECK_FALSE(lc.clear);
        CHECK(lc.geometry_id == *id);
    }
    SECTION("with no radius the capsule is its axis: one ray, the same answer as a raycast") {
        Rng rng(17);
        int blocked = 0;
        for (int i = 0; i < 200; ++i) {
            const vec3 a(rng.uniform(-2, 2), rng.uniform(0.1f, 1.5f), rng.uniform(-2, 2));
            const vec3 b(rng.uniform(-2, 2), rng.uniform(-0.5f, 1.5f), rng.uniform(-2, 2));
            Ray rays[kCapsuleRays];
            REQUIRE(capsuleRays(a, b, 0.0f, rays) == 1);
            REQUIRE(capsuleRays(a, b, 0.01f, rays) == kCapsuleRays);
            Ray axis;
            axis.origin_ws = a;
            axis.direction_ws = glm::normalize(b - a);
            axis.t_max_m = glm::length(b - a);
            const RayHit h = w.raycast(axis);
            const Clearance c = w.segmentClearance(a, b, 0.0f);
            INFO("segment " << i);
            CHECK(c.clear == !h.hit);
            if (h.hit) {
                ++blocked;
                // (Where the crate stands on the ground both are hit at once: the
                // packet and the single ray may name either, at the same distance.)
                CHECK(c.hit_fraction == Approx(h.distance_m / axis.t_max_m).margin(1e-5));
            }
        }
        CHECK(blocked > 20);
        CHECK(blocked < 180);
    }
    SECTION("segmentClear (occlusion rays) answers as segmentClearance does") {
        // Over a crate, a sphere and a moving capsule on the ground, random segments and
        // radii, half of them blocked: the occlusion packet stops at the first hit, but
        // whether anything is hit is the same question.
        ObstacleDesc ball;
        ball.shape = ObstacleShape::kSphere;
        ball.radius_m = 0.4f;
        ball.pose_ws = glm::translate(mat4(1.0f), vec3(1.5f, 0.6f, 1.0f));
        REQUIRE(w.addObstacle(ball).ok());
        ObstacleDesc post;
        post.shape = ObstacleShape::kCapsule;
        post.radius_m = 0.15f;
        post.half_height_m = 0.5f;
        post.pose_ws = glm::translate(mat4(1.0f), vec3(-1.2f, 0.6f, -1.0f));
        post.motion.kind = MotionKind::kBackAndForth;
        post.motion.amplitude_ws = vec3(0.3f, 0.0f, 0.3f);
        post.motion.period_s = 2.0f;
        REQUIRE(w.addObstacle(post).ok());
        w.commit();
        for (uint64_t seed = 1; seed <= 10; ++seed) {
            Rng rng(seed);
            w.update(rng.uniform(0.0f, 2.0f));
            int blocked = 0;
            for (int i = 0; i < 200; ++i) {
                const vec3 a(rng.uniform(-2.5f, 2.5f), rng.uniform(-0.2f, 1.5f),
                             rng.uniform(-2.5f, 2.5f));
                const vec3 b = a + rng.unitVector() * rng.uniform(0.0f, 2.0f);
                const float radius = i % 4 == 0 ? 0.0f : rng.uniform(0.0f, 0.3f);
                const bool clear = w.segmentClearance(a, b, radius).clear;
                INFO("seed " << seed << " segment " << i);
                CHECK(w.segmentClear(a, b, radius) == clear);
                blocked += !clear;
            }
            CHECK(blocked > 30);
            CHECK(blocked < 170);
        }
        const World empty;
        CHECK(empty.segmentClear(vec3(0), vec3(1), 0.1f));
    }
    SECTION("zero-length segment is clear, not NaN") {
        const Clearance c = w.segmentClearance(vec3(3, 1, 0), vec3(3, 1, 0), 0.1f);
        CHECK(c.clear);
        CHECK(std::isfinite(c.hit_fraction));
    }
}

TEST_CASE("World queries are thread-safe: 2 threads give the answers of 1",
          "[world][threads][determinism]") {
#if defined(__SANITIZE_ADDRESS__)
    // ASan+UBSan CI runs 3-10x slower: 100k queries per thread keep this under ~20 s.
    constexpr uint32_t kPerThread = 100'000;
#else
    constexpr uint32_t kPerThread = 1'000'000;  // the 2 threads x 1M queries
#endif
    const Terrain t = makeTerrain(TerrainKind::kPlayground, 2, 64.0f, 128);
    World w;
    REQUIRE(w.setTerrain(t.mesh()).ok());
    for (int i = 0; i < 20; ++i) {
        ObstacleDesc d;
        d.shape = ObstacleShape(i % 3);
        d.pose_ws =
            glm::translate(mat4(1.0f), vec3(float(i * 3 - 30), 2.0f, float((i * 7) % 20 - 10)));
        d.tag = i % 2 ? SurfaceTag::kForbidden : SurfaceTag::kWalkable;
        REQUIRE(w.addObstacle(d).ok());
    }
    w.commit();
    // Query i depends only on i: a mix of down-rays and clearance tests.
    auto run = [&w](uint32_t begin, uint32_t end) {
        Hasher h;
        for (uint32_t i = begin; i < end; ++i) {
            Rng rng(i);
            const vec3 p(rng.uniform(-32, 32), rng.uniform(1, 4), rng.uniform(-32, 32));
            if (i % 64 == 6) {  // a packet of 8 clustered rays
                Ray rays[8];
                RayHit hits[8];
                for (Ray& r : rays) {
                    r.origin_ws =
                        p + vec3(rng.uniform(-0.5f, 0.5f), 0.0f, rng.uniform(-0.5f, 0.5f));
                    r.t_max_m = 10.0f;
                }
                w.raycastBatch(rays, hits);
                for (const RayHit& r : hits) {
                    h.value(r.hit);
                    h.value(r.point_ws);
                    h.value(r.geometry_id);
                }
            } else if (i % 8 == 7) {
                const Clearance c = w.segmentClearance(
                    p, p + vec3(rng.uniform(-1, 1), -1.0f, rng.uniform(-1, 1)), 0.05f);
                h.value(c.clear);
                h.value(c.hit_fraction);
                h.value(c.geometry_id);
            } else {
                const RayHit r = w.groundBelow(p, vec3(0, 1, 0), 1.0f, 10.0f);
                h.value(r.hit);
                h.value(r.point_ws);
                h.value(r.normal_ws);
                h.value(r.geometry_id);
                h.value(r.tag);
            }
        }
        return h.digest();
    };
    // The single-thread reference, computed once for both sections (Catch re-runs the
    // test case body per section; the world is rebuilt identically).
    static const uint64_t ref0 = run(0, kPerThread), ref1 = run(kPerThread, 2 * kPerThread);
    SECTION("std::thread") {
        uint64_t got0 = 0, got1 = 0;
        std::thread a([&] { got0 = run(0, kPerThread); });
        std::thread b([&] { got1 = run(kPerThread, 2 * kPerThread); });
        a.join();
        b.join();
        CHECK(got0 == ref0);
        CHECK(got1 == ref1);
    }
    SECTION("tbb task_arena of 2") {
        constexpr uint32_t kChunks = 2;
        uint64_t got[kChunks] = {};
        tbb::task_arena arena(2);
        arena.execute([&] {
            tbb::parallel_for(uint32_t(0), kChunks, [&](uint32_t c) {
                got[c] = run(c * kPerThread, (c + 1) * kPerThread);
            });
        });
        CHECK(got[0] == ref0);
        CHECK(got[1] == ref1);
    }
}

TEST_CASE("World and AnalyticGround agree on rays in any direction", "[world][raycast][property]") {
    // The same ramp and stairs, as an Embree mesh and as the exact analytic profile.
    TerrainSettings rs = defaultTerrainSettings(TerrainKind::kRamp);
    rs.size_m = 24.0f;
    rs.cells = 48;
    rs.ramp_height_m = 1.5f;
    TerrainSettings ss = defaultTerrainSettings(TerrainKind::kStairs);
    ss.size_m = 24.0f;
    ss.cells = 48;
    ss.stair_run_m = 0.5f;
    ss.stair_rise_m = 0.2f;
    auto ramp = Terrain::generate(rs);
    auto stairs = Terrain::generate(ss);
    REQUIRE(ramp.ok());
    REQUIRE(stairs.ok());
    const float run = rs.ramp_height_m / std::tan(glm::radians(rs.ramp_slope_deg));
    const AnalyticGround ramp_a =
        AnalyticGround::ramp(-0.5f * run, glm::radians(rs.ramp_slope_deg), rs.ramp_height_m);
    const AnalyticGround stairs_a =
        AnalyticGround::stairs(-0.5f * float(ss.stair_count) * ss.stair_run_m, ss.stair_run_m,
                               ss.stair_rise_m, ss.stair_count);
    const std::pair<const Terrain*, const AnalyticGround*> cases[] = {{&*ramp, &ramp_a},
                                                                      {&*stairs, &stairs_a}};
    for (const auto& [terrain, analytic] : cases) {
        World w;
        REQUIRE(w.setTerrain(terrain->mesh()).ok());
        w.commit();
        int hits = 0;
        for (uint64_t seed = 1; seed <= 2000; ++seed) {
            Rng rng(seed);
            Ray r;
            // Inside the footprint and short enough to stay in it (|x|,|z| <= 4 + 6 < 12).
            const float x = rng.uniform(-4, 4), z = rng.uniform(-4, 4);
            r.origin_ws = vec3(x, analytic->heightAt(vec3(x, 0, z)) + rng.uniform(0.05f, 2.0f), z);
            vec3 d = rng.unitVector();
            d.y = -std::abs(d.y) - 0.1f;
            r.direction_ws = glm::normalize(d);
            r.t_max_m = 6.0f;
            const RayHit e = w.raycast(r), a = analytic->raycast(r);
            INFO("seed " << seed << " origin " << r.origin_ws.x << " " << r.origin_ws.y << " "
                         << r.origin_ws.z << " dir " << r.direction_ws.x << " " << r.direction_ws.y
                         << " " << r.direction_ws.z << " embree t " << e.distance_m << " y "
                         << e.point_ws.y << " analytic t " << a.distance_m);
            REQUIRE(e.hit == a.hit);
            if (!a.hit) continue;
            ++hits;
            CHECK(e.distance_m == Approx(a.distance_m).margin(1e-4));
            // A ray through a crease (a knot) may see either face: compare normals elsewhere.
            bool crease = false;
            for (const vec2& k : terrain->profile()) crease |= std::abs(a.point_ws.x - k.x) < 1e-3f;
            if (!crease) CHECK(glm::dot(e.normal_ws, a.normal_ws) == Approx(1.0f).margin(1e-4));
        }
        CHECK(hits > 1000);
    }
}

TEST_CASE("World::movingHazards: every moving obstacle, with its motion", "[world][dynamic]") {
    // The velocity of a point fixed on an obstacle, as reported (linear + angular x (p - c)),
    // against the point's own motion between two nearby times, for random obstacles of
    // every motion kind; static obstacles are not listed.
    Rng rng(41);
    for (int seed = 0; seed < 40; ++seed) {
        World w;
        REQUIRE(w.setTerrain(makeTerrain(TerrainKind::kFlat, 1).mesh()).ok());
        ObstacleDesc still;
        still.pose_ws = glm::translate(mat4(1.0f), vec3(5, 1, 5));
        REQUIRE(w.addObstacle(still).ok());
        ObstacleDesc d;
        const int shape = int(rng.uniform(0.0f, 3.0f));
        d.shape = shape == 0   ? ObstacleShape::kBox
                  : shape == 1 ? ObstacleShape::kSphere
                               : ObstacleShape::kCapsule;
        d.half_extents_m =
            vec3(rng.uniform(0.05f, 0.5f), rng.uniform(0.05f, 0.5f), rng.uniform(0.05f, 0.5f));
        d.radius_m = rng.uniform(0.05f, 0.4f);
        d.half_height_m = rng.uniform(0.0f, 0.4f);
        d.pose_ws = glm::translate(mat4(1.0f), vec3(rng.uniform(-3, 3), 1, rng.uniform(-3, 3)));
        const int kind = seed % 3;
        if (kind == 0) {
            d.motion.kind = MotionKind::kBackAndForth;
            d.motion.amplitude_ws = vec3(rng.uniform(-2, 2), 0.0f, rng.uniform(-2, 2));
            d.motion.period_s = rng.uniform(1.0f, 8.0f);
        } else if (kind == 1) {
            d.motion.kind = MotionKind::kRotation;
            d.motion.axis_ws = glm::normalize(vec3(rng.uniform(-0.3f, 0.3f), 1.0f, 0.0f));
            d.motion.angular_speed_rad_s = rng.uniform(-2.0f, 2.0f);
        } else {
            d.motion.kind = MotionKind::kUser;
        }
        const auto id = w.addObstacle(d);
        REQUIRE(id.ok());
        // A point inside the obstacle, in its local frame.
        const float inner =
            d.shape == ObstacleShape::kBox
                ? std::min({d.half_extents_m.x, d.half_extents_m.y, d.half_extents_m.z})
                : d.radius_m;
        const vec3 p_ls =
            glm::normalize(vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) +
                           vec3(1e-3f)) *
            rng.uniform(0.0f, inner);
        const float t = rng.uniform(0.0f, 10.0f), dt = 1.0f / 60.0f;
        auto pointAt = [&](float when) {
            w.update(when);
            w.commit();
            return vec3(w.geometryTransform(*id) * vec4(p_ls, 1.0f));
        };
        // The point's own velocity at t: a central difference of scripted motions; a
        // hand-moved obstacle moves between two updates along a random velocity.
        vec3 expected(0.0f);
        if (kind == 2) {
            const vec3 user_v(rng.uniform(-1, 1), 0.0f, rng.uniform(-1, 1));
            const vec3 before = pointAt(t - dt);
            REQUIRE(w.setTransform(*id, glm::translate(mat4(1.0f), user_v * dt) * d.pose_ws).ok());
            expected = (pointAt(t) - before) / dt;
            CHECK(glm::length(expected - user_v) < 1e-3f);
        } else {
            expected = (pointAt(t + dt) - pointAt(t - dt)) / (2.0f * dt);
            (void)pointAt(t);
        }
        const std::span<const MovingHazard> hz = w.movingHazards();
        INFO("seed " << seed << ", motion kind " << kind << ", shape " << shape);
        REQUIRE(hz.size() == 1);
        CHECK(hz[0].geometry_id == *id);
        const vec3 now = vec3(w.geometryTransform(*id) * vec4(p_ls, 1.0f));
        // The bounding sphere holds the point.
        CHECK(glm::length(now - hz[0].center_ws) <= hz[0].radius_m + 1e-4f);
        const vec3 v = hz[0].pointVelocity(now);
        CHECK(glm::length(v - expected) <= 0.01f * glm::length(expected) + 2e-3f);
        if (kind == 1)
            CHECK(glm::length(hz[0].angular_velocity_ws -
                              d.motion.axis_ws * d.motion.angular_speed_rad_s) < 1e-2f);
    }
}

TEST_CASE("World::movingHazards: a static world has none", "[world][dynamic]") {
    World w;
    REQUIRE(w.setTerrain(makeTerrain(TerrainKind::kFlat, 1).mesh()).ok());
    ObstacleDesc still;
    REQUIRE(w.addObstacle(still).ok());
    w.update(1.0f);
    w.commit();
    CHECK(w.movingHazards().empty());
}
