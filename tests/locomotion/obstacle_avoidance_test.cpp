// Obstacle avoidance and leg clearance around obstacles, with shipped creatures
// (assets/creatures, loaded through tarsus::scene) in an Embree World: a flat terrain and
// forbidden boxes and posts.
//
// Bars: the body routes around an obstacle too tall to step over and reaches its goal;
// its body never overlaps the obstacle; no foot stands on it; joint penetration (the
// crowd's own metric: every leg joint probed along up, obstacles included) stays within
// the 5 mm bar; stance slide within 0.1 mm; the same pose hash with 1 and 2
// threads.

#include <tbb/global_control.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "no_broad_phase.h"
#include "shipped.h"
#include "tarsus/core/rng.h"
#include "tarsus/locomotion/controller.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/scene/assets.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {

constexpr float kDt = 1.0f / 60.0f;

using test::flatWorld;
using test::loadShipped;
using test::Shipped;

// An obstacle's footprint in the ground plane (y up): a box or a post (disc).
struct Footprint {
    bool post = false;
    vec2 center{0.0f};
    vec2 half{0.0f};  // box half sizes (x, z)
    float radius = 0.0f;
    float top = 0.0f;
    // Planar distance from p to the footprint (negative inside for posts, 0 inside boxes).
    float distance(const vec3& p) const {
        const vec2 q(p.x - center.x, p.z - center.y);
        if (post) return glm::length(q) - radius;
        const vec2 d = glm::max(glm::abs(q) - half, vec2(0.0f));
        return glm::length(d);
    }
};

uint32_t addFootprint(world::World& w, const Footprint& f) {
    world::ObstacleDesc d;
    d.tag = world::SurfaceTag::kForbidden;
    if (f.post) {
        d.shape = world::ObstacleShape::kCapsule;
        d.radius_m = f.radius;
        d.half_height_m = 0.5f * f.top;
        d.pose_ws = glm::translate(mat4(1.0f), vec3(f.center.x, 0.5f * f.top, f.center.y));
    } else {
        d.shape = world::ObstacleShape::kBox;
        d.half_extents_m = vec3(f.half.x, 0.5f * f.top, f.half.y);
        d.pose_ws = glm::translate(mat4(1.0f), vec3(f.center.x, 0.5f * f.top, f.center.y));
    }
    auto id = w.addObstacle(d);
    REQUIRE(id.ok());
    return *id;
}

// A low crate before the goals and a tall post beside the way.
void addCrateAndPost(world::World& w) {
    Footprint crate;
    crate.half = vec2(0.25f, 0.25f);
    crate.top = 0.3f;
    crate.center = vec2(-0.2f, 0.0f);
    Footprint post;
    post.post = true;
    post.radius = 0.08f;
    post.top = 0.7f;
    post.center = vec2(0.5f, 1.0f);
    addFootprint(w, crate);
    addFootprint(w, post);
}

// `count` creatures of the three kinds in turn, spawned along z = -2 and sent to z = 2.5,
// at random x in [-1, 1].
void spawnAcross(Crowd& crowd, const Shipped (&kinds)[3], int count, uint64_t seed) {
    Rng rng(seed);
    for (int k = 0; k < count; ++k) {
        const Shipped& sc = kinds[k % 3];
        auto id = crowd.spawn(sc.creature, sc.gait,
                              SpawnDesc{vec3(rng.uniform(-1, 1), 0, -2.0f), 0.0f, vec3(0, 1, 0)});
        REQUIRE(id.ok());
        crowd.setGoal(*id, vec3(rng.uniform(-1, 1), 0, 2.5f));
    }
}

float bodyHalfWidth(const CreatureDesc& c) {
    float r = 0.0f;
    for (const BodyPartDesc& p : c.body.parts)
        if (p.body_segment == 0) r = std::max(r, std::max(p.radii_m.x, p.radii_m.z));
    return r;
}

}  // namespace

TEST_CASE("updateAvoidance routes around a tall obstacle", "[locomotion][avoidance]") {
    // Random seeds: creature, obstacle shape and size, how far off the straight line it
    // sits (always across it), the start heading.
    const char* kNames[] = {"spider", "ant", "beetle", "robot5", "harvestman", "crab"};
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        const std::string name = kNames[(seed - 1) % 6];
        const Shipped sc = loadShipped(name);
        const CreatureDesc& c = sc.creature;
        Rng rng(seed * 104729u + 7u);
        const float span = legSpan(c);
        const float reach_height = c.body.standing_height_m + 2.0f * span;
        const float d = 14.0f * span;
        Footprint f;
        f.post = (seed % 3) == 0;
        f.top = 3.0f * reach_height;  // far too tall to step onto or over
        if (f.post) {
            f.radius = rng.uniform(0.3f, 0.8f) * span;
        } else {
            f.half = vec2(rng.uniform(0.4f, 1.2f), rng.uniform(0.3f, 0.8f)) * span;
        }
        const float across = f.post ? f.radius : f.half.x;
        f.center = vec2(rng.uniform(-0.4f, 0.4f) * across, 0.0f);
        auto w = flatWorld(4.0f * d);
        addFootprint(*w, f);
        w->commit();
        CrowdSettings cs;
        cs.seed = seed;
        Crowd crowd(*w, cs);
        const vec3 start(0.0f, 0.0f, -0.5f * d), goal(0.0f, 0.0f, 0.5f * d);
        // Facing about its walking direction toward the goal (+z): a crab turning a
        // quarter turn on the spot first slides its feet by itself (0.45 mm for seed 6
        // with no obstacle at all), which is not what this test is about.
        const vec3 pd = c.limits.preferred_direction_bs;
        const float heading = -std::atan2(pd.x, pd.z) + rng.uniform(-0.3f, 0.3f);
        auto id = crowd.spawn(c, sc.gait, SpawnDesc{start, heading, vec3(0, 1, 0)});
        REQUIRE(id.ok());
        crowd.setGoal(*id, goal);
        const float half_width = bodyHalfWidth(c);
        const int frames = int((3.0f * d / c.limits.max_speed_mps + 6.0f) / kDt);
        float closest = 1e30f;
        int on_obstacle = 0;
        for (int k = 0; k < frames; ++k) {
            crowd.step(kDt);
            const PoseView p = crowd.pose(*id);
            closest = std::min(closest, f.distance(p.body[0].position_ws));
            for (size_t i = 0; i < p.leg_count; ++i) {
                const LegPoseView l = p.leg(i);
                if (l.in_stance && l.target_ws.y > 0.5f * f.top) ++on_obstacle;
            }
        }
        const Metrics m = crowd.metrics();
        const vec3 end = crowd.position(*id);
        const float left = glm::length(vec2(end.x - goal.x, end.z - goal.z));
        INFO(name << ", seed " << seed << (f.post ? ": post r " : ": box half ")
                  << (f.post ? f.radius : f.half.x) << " at x " << f.center.x << "; closest body "
                  << closest << " m (body half-width " << half_width << "), left to goal " << left
                  << " m of " << d << ", penetration " << m.penetration_mm_max << " mm, slide "
                  << m.stance_slide_mm_max << " mm, ik p99 " << m.ik_error_mm_p99
                  << " mm, failures " << m.footstep_failures);
        CHECK(left <= 0.5f * span);
        CHECK(closest >= half_width);
        CHECK(on_obstacle == 0);
        CHECK(m.penetration_mm_max <= 5.0);
        CHECK(m.stance_slide_mm_max <= 0.1);
        CHECK(m.ik_error_mm_p99 <= 1.0);
        CHECK(m.nan_count == 0);
    }
}

TEST_CASE("updateAvoidance leaves clear and climbable ground alone", "[locomotion][avoidance]") {
    // With nothing in the way, or only a walkable step it can climb, the creature walks
    // the straight line: the avoidance angle stays 0 and no point is kept.
    const Shipped sc = loadShipped("spider");
    const CreatureDesc& c = sc.creature;
    const float span = legSpan(c);
    for (int low = 0; low < 2; ++low) {
        auto w = flatWorld(40.0f * span);
        if (low) {
            world::ObstacleDesc d;
            d.half_extents_m = vec3(4.0f * span, 0.25f * c.body.standing_height_m, 2.0f * span);
            d.pose_ws = glm::translate(mat4(1.0f), vec3(0.0f, d.half_extents_m.y, 0.0f));
            REQUIRE(w->addObstacle(d).ok());
        }
        w->commit();
        Crowd crowd(*w, CrowdSettings{});
        auto id = crowd.spawn(c, sc.gait, SpawnDesc{vec3(0, 0, -6.0f * span), 0.0f, vec3(0, 1, 0)});
        REQUIRE(id.ok());
        crowd.setGoal(*id, vec3(0, 0, 6.0f * span));
        float max_x = 0.0f;
        for (int k = 0; k < 600; ++k) {
            crowd.step(kDt);
            max_x = std::max(max_x, std::abs(crowd.position(*id).x));
        }
        INFO((low ? "low walkable step" : "clear ground") << ": largest lateral drift " << max_x);
        CHECK(max_x < 0.02f * span);
    }
}

TEST_CASE("updateAvoidance uses the creature's own up", "[locomotion][avoidance]") {
    // The same obstacle set-up, rotated so that up is a random direction, on an analytic
    // plane with a box: the creature passes it on the side and reaches the goal.
    Rng rng(17);
    for (int seed = 0; seed < 10; ++seed) {
        const vec3 up = seed == 0 ? vec3(0, 1, 0) : rng.unitVector();
        ControllerState s;
        s.up_ws = up;
        s.ref_forward_ws = referenceForward(up);
        s.mode = DriveMode::kGoal;
        const vec3 fwd = s.ref_forward_ws;
        const vec3 side = glm::cross(up, fwd);
        s.goal_ws = fwd * 6.0f;
        // A wall segment across the line at 3 m: a thin tall box along `side` made of
        // points (an analytic ground in a rotated frame is not available: a ray-level
        // stand-in that answers like a box).
        struct Wall final : world::GroundQuery {
            vec3 up, fwd, side;
            world::RayHit raycast(const world::Ray& r) const override {
                world::RayHit h;
                // Plane fwd . p = 3, |side . p| < 0.4, 0 <= up . p < 2.
                const float dn = glm::dot(r.direction_ws, fwd);
                if (std::abs(dn) < 1e-6f) return h;
                const float t = (3.0f - glm::dot(r.origin_ws, fwd)) / dn;
                if (t < 0.0f || t > r.t_max_m) return h;
                const vec3 p = r.origin_ws + r.direction_ws * t;
                if (std::abs(glm::dot(p, side)) > 0.4f || glm::dot(p, up) < 0.0f ||
                    glm::dot(p, up) > 2.0f)
                    return h;
                h.hit = true;
                h.point_ws = p;
                h.normal_ws = dn > 0.0f ? -fwd : fwd;
                h.distance_m = t;
                h.tag = world::SurfaceTag::kForbidden;
                h.geometry_id = 1;
                return h;
            }
            world::Clearance segmentClearance(const vec3&, const vec3&, float) const override {
                return {};
            }
        } wall;
        wall.up = up;
        wall.fwd = fwd;
        wall.side = side;
        ControllerLimits lim;
        lim.max_speed_mps = 0.5f;
        AvoidanceSettings as;
        as.radius_m = 0.3f;
        as.probe_height_m = 0.05f;
        as.climb_m = 0.2f;
        as.lookahead_m = 1.2f;
        AvoidanceState av;
        float closest = 1e30f;
        for (int f = 0; f < 60 * 40 && s.mode == DriveMode::kGoal; ++f) {
            updateAvoidance(wall, as, {}, s.root_ws, kDt, s, av);
            updateController(lim, {}, vec3(0.0f), kDt, s);
            // Planar distance to the wall segment.
            const float a = glm::dot(s.root_ws, fwd) - 3.0f;
            const float b = std::max(0.0f, std::abs(glm::dot(s.root_ws, side)) - 0.4f);
            closest = std::min(closest, std::sqrt(a * a + b * b));
            REQUIRE(std::abs(glm::dot(s.root_ws, up)) < 1e-3f);
        }
        INFO("up " << up.x << " " << up.y << " " << up.z << ": closest " << closest);
        CHECK(s.mode == DriveMode::kStand);
        CHECK(glm::length(s.root_ws - s.goal_ws) < 0.2f);
        // The clearance holds to the remembered points, a quarter of the corridor apart
        // at most across it: a corner can be cut by about that much.
        CHECK(closest > 0.6f * as.radius_m);
    }
}

TEST_CASE("Avoidance is deterministic across thread counts",
          "[locomotion][avoidance][determinism]") {
    auto w = flatWorld(20.0f);
    addCrateAndPost(*w);
    w->commit();
    const Shipped kinds[] = {loadShipped("spider"), loadShipped("ant"), loadShipped("robot5")};
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        CrowdSettings s;
        s.seed = 3;
        s.block_size = 2;
        Crowd crowd(*w, s);
        spawnAcross(crowd, kinds, 9, 9);
        for (int f = 0; f < 240; ++f) crowd.step(kDt);
        return crowd.poseHash();
    };
    CHECK(run(1) == run(2));
}

TEST_CASE("Leg joints clear an obstacle's edge", "[locomotion][avoidance][clearance]") {
    // Driven by velocity (no avoidance), a creature walks along a low forbidden kerb whose
    // inner face runs under its legs on one side: those feet must land beside it or beyond
    // it, and the knees pass over its top edge. Over random seeds (creature, kerb height
    // and distance, heading noise), no joint goes into the kerb by more than the
    // 5 mm bar, and no foot stands on it.
    const char* kNames[] = {"spider", "ant", "beetle", "robot5", "harvestman", "crab"};
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        const std::string name = kNames[(seed - 1) % 6];
        const Shipped sc = loadShipped(name);
        const CreatureDesc& c = sc.creature;
        Rng rng(seed * 7907u + 3u);
        const float span = legSpan(c);
        float lateral = 0.0f;
        for (const LegDesc& l : c.legs) lateral = std::max(lateral, std::abs(l.rest_foot_bs.x));
        Footprint f;
        // Even seeds: a wall far taller than the creature (the knees beside its face).
        f.top = seed % 2 == 0 ? 3.0f * (c.body.standing_height_m + span)
                              : rng.uniform(0.3f, 0.8f) * c.body.standing_height_m;
        const float inner = rng.uniform(0.5f, 0.8f) * lateral;
        f.half = vec2(0.5f * span, 20.0f * span);
        f.center = vec2(inner + f.half.x, 0.0f);
        auto w = flatWorld(60.0f * span);
        addFootprint(*w, f);
        w->commit();
        CrowdSettings cs;
        cs.seed = seed;
        Crowd crowd(*w, cs);
        const vec3 pd = c.limits.preferred_direction_bs;
        const float heading = -std::atan2(pd.x, pd.z) + rng.uniform(-0.05f, 0.05f);
        auto id =
            crowd.spawn(c, sc.gait, SpawnDesc{vec3(0, 0, -8.0f * span), heading, vec3(0, 1, 0)});
        REQUIRE(id.ok());
        crowd.setDesiredVelocity(*id, vec3(0, 0, 0.5f * c.limits.max_speed_mps), heading);
        // (Spawning plants the rest feet on whatever is under them, the kerb included:
        // only footholds the planner chose count.)
        int on_kerb = 0;
        std::vector<bool> stepped(crowd.pose(*id).leg_count, false);
        const int frames =
            int(std::min(10.0f, 12.0f * span / (0.5f * c.limits.max_speed_mps)) / kDt);
        for (int k = 0; k < frames; ++k) {
            crowd.step(kDt);
            const PoseView p = crowd.pose(*id);
            for (size_t i = 0; i < p.leg_count; ++i) {
                const LegPoseView l = p.leg(i);
                if (!l.in_stance) stepped[i] = true;
                if (stepped[i] && l.in_stance && f.distance(l.target_ws) <= 0.0f &&
                    l.target_ws.y > 0.5f * f.top)
                    ++on_kerb;
            }
        }
        const Metrics m = crowd.metrics();
        INFO(name << ", seed " << seed << ": kerb " << f.top << " m high, inner face at x " << inner
                  << " (widest rest foot " << lateral << "); penetration " << m.penetration_mm_max
                  << " mm, slide " << m.stance_slide_mm_max << " mm, ik p99 " << m.ik_error_mm_p99
                  << " mm, failures " << m.footstep_failures << ", steps " << m.steps_taken);
        CHECK(m.steps_taken > 0);
        CHECK(on_kerb == 0);
        CHECK(m.penetration_mm_max <= 5.0);
        CHECK(m.nan_count == 0);
    }
}

// Driven by velocity past a tall crate's corner (no avoidance), a foot planted past the
// corner must not leave its knee through the crate. Before the footstep planner's knee
// test, robot5 seed 5 kept a knee 241.7 mm inside it for 6 s: the ground-aware lift tried
// the crate's faces and failed, and the early step kept failing. The planner now refuses
// footprints where the crate rises between the hip and the foot higher than the knees
// can bend over.
TEST_CASE("Leg joints clear a crate's corner", "[locomotion]") {
    const char* kNames[] = {"robot5", "harvestman", "spider", "crab"};
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        const std::string name = kNames[(seed - 1) % 4];
        const Shipped sc = loadShipped(name);
        const CreatureDesc& c = sc.creature;
        Rng rng(seed * 31u + 5u);
        float lateral = 0.0f;
        for (const LegDesc& l : c.legs) lateral = std::max(lateral, std::abs(l.rest_foot_bs.x));
        Footprint f;
        f.top = 0.3f;
        f.half = vec2(0.25f, 0.25f);
        const float inner = rng.uniform(0.4f, 0.8f) * lateral;
        f.center = vec2(inner + f.half.x, 0.0f);
        auto w = flatWorld(20.0f);
        addFootprint(*w, f);
        w->commit();
        CrowdSettings cs;
        cs.seed = seed;
        Crowd crowd(*w, cs);
        const vec3 pd = c.limits.preferred_direction_bs;
        const float heading = -std::atan2(pd.x, pd.z);
        auto id = crowd.spawn(c, sc.gait, SpawnDesc{vec3(0, 0, -2.0f), heading, vec3(0, 1, 0)});
        REQUIRE(id.ok());
        crowd.setDesiredVelocity(*id, vec3(0, 0, 0.5f * c.limits.max_speed_mps), heading);
        for (int k = 0; k < int(4.0f / (0.5f * c.limits.max_speed_mps) / kDt); ++k) crowd.step(kDt);
        const Metrics m = crowd.metrics();
        INFO(name << ", seed " << seed << ": inner " << inner << " penetration "
                  << m.penetration_mm_max << " mm, failures " << m.footstep_failures);
        CHECK(m.penetration_mm_max <= 5.0);
    }
}

TEST_CASE("A crowd walks the same with the ground's broad phase and without it",
          "[locomotion][avoidance][clearance]") {
    // Obstacles to route around and step over (feelers, arcs, shins and knee lines all
    // meet them), a moving one, three kinds of creature.
    auto w = flatWorld(20.0f);
    addCrateAndPost(*w);
    Footprint kerb;
    kerb.half = vec2(1.5f, 0.05f);
    kerb.top = 0.04f;
    kerb.center = vec2(0.0f, 1.6f);
    addFootprint(*w, kerb);
    world::ObstacleDesc ball;
    ball.shape = world::ObstacleShape::kSphere;
    ball.radius_m = 0.1f;
    ball.pose_ws = glm::translate(mat4(1.0f), vec3(-1.0f, 0.1f, 0.8f));
    ball.motion.kind = world::MotionKind::kBackAndForth;
    ball.motion.amplitude_ws = vec3(0.6f, 0.0f, 0.0f);
    REQUIRE(w->addObstacle(ball).ok());
    w->commit();
    const test::NoBroadPhase traced(*w);
    const Shipped kinds[] = {loadShipped("spider"), loadShipped("ant"), loadShipped("crab")};
    for (uint64_t seed = 1; seed <= 3; ++seed) {
        CAPTURE(seed);
        auto run = [&](const world::GroundQuery& g, uint64_t* rays, Metrics* metrics) {
            CrowdSettings s;
            s.seed = seed;
            Crowd crowd(g, s);
            spawnAcross(crowd, kinds, 6, seed * 5);
            for (int f = 0; f < 180; ++f) {
                w->update(float(f) * kDt);
                w->commit();
                crowd.step(kDt);
            }
            *rays = crowd.totalStageTimes().rays;
            *metrics = crowd.metrics();
            return crowd.poseHash();
        };
        uint64_t with = 0, without = 0;
        Metrics m_with, m_without;
        const uint64_t h_with = run(*w, &with, &m_with);
        const uint64_t h_without = run(traced, &without, &m_without);
        CHECK(h_with == h_without);
        CHECK(with < without);
        // The penetration probes too (none is cast above a joint with nothing over it).
        CHECK(m_with.penetration_mm_max == m_without.penetration_mm_max);
        CHECK(m_with.penetration_vertical_mm_max == m_without.penetration_vertical_mm_max);
    }
}
