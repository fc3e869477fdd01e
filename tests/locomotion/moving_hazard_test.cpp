// Moving obstacles and planted feet (world::GroundQuery::movingHazards): a roller running
// across a standing creature's feet, a platform faster than the creature walks, and an
// overhang above a foot, with shipped creatures in an Embree World.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "shipped.h"
#include "tarsus/core/rng.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/locomotion/morphology.h"
#include "tarsus/locomotion/planner.h"
#include "tarsus/world/analytic_ground.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

using namespace tarsus;
using namespace tarsus::loco;
using test::flatWorld;
using test::loadShipped;
using test::Shipped;

namespace {

constexpr float kDt = 1.0f / 60.0f;

// The same world with its moving obstacles hidden from the creatures: what they did
// before they could see them coming.
class HazardBlind final : public world::GroundQuery {
public:
    explicit HazardBlind(const world::GroundQuery& g) : g_(g) {}
    world::RayHit raycast(const world::Ray& r) const override { return g_.raycast(r); }
    void raycastBatch(std::span<const world::Ray> r, std::span<world::RayHit> o) const override {
        g_.raycastBatch(r, o);
    }
    world::Clearance segmentClearance(const vec3& a, const vec3& b, float r) const override {
        return g_.segmentClearance(a, b, r);
    }
    mat4 geometryTransform(uint32_t id) const override { return g_.geometryTransform(id); }
    bool geometryMoves(uint32_t id) const override { return g_.geometryMoves(id); }

private:
    const world::GroundQuery& g_;
};

// Distance from p to the segment a-b.
float segmentDistance(const vec3& p, const vec3& a, const vec3& b) {
    const vec3 d = b - a;
    const float t = std::clamp(glm::dot(p - a, d) / std::max(1e-12f, glm::dot(d, d)), 0.0f, 1.0f);
    return glm::length(p - (a + d * t));
}

struct RollerRun {
    float deepest_mm = 0.0f;  // deepest point of a leg's bones inside the roller
    Metrics metrics;
    int feet_in_path = 0;  // planted feet the roller's path crosses at the start
};

// A forbidden sphere rolling back and forth along x through the creature's stance (which
// stands still), its path across some of the feet.
RollerRun rollAcross(const Shipped& sc, uint64_t seed, bool blind) {
    const CreatureDesc& c = sc.creature;
    Rng rng(seed * 977u + 3u);
    auto w = flatWorld(20.0f);
    const float r = std::max(0.01f, 0.35f * c.body.standing_height_m);
    world::ObstacleDesc roller;
    roller.shape = world::ObstacleShape::kSphere;
    roller.radius_m = r;
    roller.tag = world::SurfaceTag::kForbidden;
    float lateral = 0.0f;
    for (const LegDesc& l : c.legs) lateral = std::max(lateral, std::abs(l.rest_foot_bs.x));
    // Along x (across the body of a creature facing +z) through a random leg's rest foot.
    const LegDesc& aim = c.legs[size_t(rng.uniform(0.0f, float(c.legs.size()) - 0.01f))];
    const float z = aim.rest_foot_bs.z + rng.uniform(-0.5f, 0.5f) * aim.foot_radius_m;
    const float amplitude = 2.5f * lateral + 4.0f * r;
    roller.pose_ws = glm::translate(mat4(1.0f), vec3(0.0f, r, z));
    roller.motion.kind = world::MotionKind::kBackAndForth;
    roller.motion.amplitude_ws = vec3(amplitude, 0.0f, 0.0f);
    // Peak speed: about two leg reaches a second, and never below 0.2 m/s.
    const float peak = std::max(0.2f, 2.0f * legSpan(c));
    roller.motion.period_s = kTwoPi * amplitude / peak;
    REQUIRE(w->addObstacle(roller).ok());
    w->update(0.0f);
    w->commit();
    HazardBlind hidden(*w);
    const world::GroundQuery& seen = blind ? static_cast<const world::GroundQuery&>(hidden) : *w;
    CrowdSettings cs;
    cs.seed = seed;
    Crowd crowd(seen, cs);
    auto id = crowd.spawn(c, sc.gait, SpawnDesc{vec3(0.0f), 0.0f, vec3(0, 1, 0)});
    REQUIRE(id.ok());
    RollerRun run;
    {
        const PoseView p = crowd.pose(*id);
        for (size_t i = 0; i < p.leg_count; ++i)
            run.feet_in_path += std::abs(p.leg(i).target_ws.z - z) < r + c.legs[i].foot_radius_m;
    }
    const int frames = int(2.0f * roller.motion.period_s / kDt);
    for (int f = 1; f <= frames; ++f) {
        w->update(float(f) * kDt);
        w->commit();
        crowd.step(kDt);
        const vec3 centre = vec3(w->geometryTransform(1)[3]);
        const PoseView p = crowd.pose(*id);
        for (size_t i = 0; i < p.leg_count; ++i) {
            const std::span<const vec3> j = p.leg(i).joints_ws;
            for (size_t k = 0; k + 1 < j.size(); ++k) {
                const float dd = (r - segmentDistance(centre, j[k], j[k + 1])) * 1e3f;
                run.deepest_mm = std::max(run.deepest_mm, dd);
            }
        }
    }
    run.metrics = crowd.metrics();
    return run;
}

}  // namespace

TEST_CASE("Planted feet lift out of a roller's way", "[locomotion][hazard]") {
    // Shipped creatures standing still while a roller (0.7 standing heights across, about
    // two leg spans a second at its fastest) runs back and forth through their stance, on
    // a line through a random foot, over 3 seeds each; the same run with the roller's
    // motion hidden from the creature is the baseline. Seeing it coming, feet lift a swing
    // ahead and step out of its path: every run goes no deeper than 0.8 of the blind one
    // (or 5 mm), and all together less than 0.4 of it. What is left is legs caught while
    // lifting: a swing is not yet tested against where the roller will be.
    float seen_sum = 0.0f, blind_sum = 0.0f;
    int cases = 0, crossed = 0;
    for (const char* name : {"spider", "robot5", "crab", "harvestman", "ant"}) {
        const Shipped sc = loadShipped(name);
        for (uint64_t seed = 1; seed <= 3; ++seed) {
            const RollerRun seen = rollAcross(sc, seed, false);
            const RollerRun blind = rollAcross(sc, seed, true);
            INFO(name << ", seed " << seed << ": deepest " << seen.deepest_mm
                      << " mm into the roller (blind: " << blind.deepest_mm
                      << " mm), feet in its path " << seen.feet_in_path << ", steps "
                      << seen.metrics.steps_taken);
            ++cases;
            crossed += seen.feet_in_path > 0;
            seen_sum += seen.deepest_mm;
            blind_sum += blind.deepest_mm;
            CHECK(seen.deepest_mm <= std::max(5.0f, 0.8f * blind.deepest_mm));
            CHECK(seen.metrics.nan_count == 0);
            CHECK(seen.metrics.ik_error_mm_p99 <= 1.0);
            CHECK(seen.metrics.steps_taken > 0);
        }
    }
    INFO(crossed << " of " << cases << " runs had feet in the roller's path; deepest, summed: "
                 << seen_sum << " mm seeing it, " << blind_sum << " mm blind");
    CHECK(crossed == cases);
    CHECK(blind_sum > 5.0f * float(cases));
    CHECK(seen_sum <= 0.4f * blind_sum);
}

TEST_CASE("hazardRunsOver: a point a moving box will reach within the horizon",
          "[locomotion][hazard][planner]") {
    // A box sliding along x toward (or away from) a point on the ground, at random speeds
    // and gaps: reported exactly when its near face reaches the point (plus the foot's
    // radius) within the horizon; away from the box, or too slow, never.
    Rng rng(5);
    int reported = 0, cleared = 0;
    for (int k = 0; k < 400; ++k) {
        world::AnalyticGround g = world::AnalyticGround::plane();
        const float half = rng.uniform(0.05f, 0.3f);
        const float gap = rng.uniform(0.02f, 1.0f);  // from the box's near face to the point
        const vec3 p(0.0f, 0.0f, rng.uniform(-0.5f * half, 0.5f * half));
        const float x0 = -gap - half;  // the box centre, on -x
        const uint32_t id = g.addBox(vec3(x0 - half, 0.0f, -half), vec3(x0 + half, 0.1f, half),
                                     world::SurfaceTag::kForbidden);
        world::MovingHazard h;
        h.geometry_id = id;
        h.tag = world::SurfaceTag::kForbidden;
        h.center_ws = vec3(x0, 0.05f, 0.0f);
        h.radius_m = glm::length(vec3(half, 0.05f, half));
        const float speed = rng.uniform(-1.0f, 2.0f);  // negative: moving away
        h.velocity_ws = vec3(speed, 0.0f, 0.0f);
        const float horizon = rng.uniform(0.05f, 1.0f), radius = 0.01f;
        const float reach = speed * horizon + radius;  // how far its face gets, foot included
        // Stay clear of the boundary (a ray's length against a float comparison).
        if (std::abs(reach - gap) < 0.01f) continue;
        const bool expected = speed > 0.0f && reach > gap;
        uint32_t rays = 0;
        const bool got = hazardRunsOver(g, std::span<const world::MovingHazard>(&h, 1), p,
                                        vec3(0, 1, 0), radius, horizon, world::kNoGeometry, &rays);
        INFO("case " << k << ": gap " << gap << ", speed " << speed << ", horizon " << horizon);
        CHECK(got == expected);
        // The platform a foot stands on is never a threat to it.
        CHECK_FALSE(hazardRunsOver(g, std::span<const world::MovingHazard>(&h, 1), p, vec3(0, 1, 0),
                                   radius, horizon, id, nullptr));
        (expected ? reported : cleared) += 1;
        // Far hazards cost no ray.
        if (glm::length(p - h.center_ws) - h.radius_m > std::abs(speed) * horizon + radius + 1e-3f)
            CHECK(rays == 0);
    }
    CHECK(reported > 50);
    CHECK(cleared > 50);
}

TEST_CASE("hazardRunsOver: a point already inside a moving box, not one under it",
          "[locomotion][hazard]") {
    // A slab sliding along the ground that has already run over a foot (its trailing face
    // farther than the horizon) is a threat; the same slab raised clear over the foot,
    // moving along, is not.
    Rng rng(77);
    int inside = 0, under = 0;
    for (int k = 0; k < 300; ++k) {
        world::AnalyticGround g = world::AnalyticGround::plane();
        const float half = rng.uniform(0.3f, 1.0f), thick = rng.uniform(0.01f, 0.05f);
        const bool raised = k % 2 == 1;
        const float bottom = raised ? rng.uniform(0.02f, 0.1f) : 0.0f;
        const uint32_t id = g.addBox(vec3(-half, bottom, -half), vec3(half, bottom + thick, half),
                                     world::SurfaceTag::kWalkable);
        world::MovingHazard h;
        h.geometry_id = id;
        h.tag = world::SurfaceTag::kWalkable;
        h.center_ws = vec3(0.0f, bottom + 0.5f * thick, 0.0f);
        h.radius_m = glm::length(vec3(half, 0.5f * thick, half));
        // Moving along x at 0.1..1.5 m/s either way; the point well inside the footprint,
        // so that no face comes within the short horizon.
        const float speed =
            rng.uniform(0.1f, 1.5f) * (rng.uniform(0.0f, 1.0f) < 0.5f ? -1.0f : 1.0f);
        h.velocity_ws = vec3(speed, 0.0f, 0.0f);
        const float horizon = rng.uniform(0.02f, 0.1f), radius = 0.004f;
        const vec3 p(rng.uniform(-0.5f, 0.5f) * half, 0.0f, rng.uniform(-0.5f, 0.5f) * half);
        if (half - std::abs(p.x) < std::abs(speed) * horizon + radius + 0.01f) continue;
        const bool got =
            hazardRunsOver(g, std::span<const world::MovingHazard>(&h, 1), p, vec3(0, 1, 0), radius,
                           horizon, world::kNoGeometry, nullptr);
        INFO("case " << k << (raised ? ": slab raised " : ": slab on the ground ") << bottom
                     << " m, speed " << speed << ", horizon " << horizon);
        CHECK(got == !raised);
        (raised ? under : inside) += 1;
    }
    CHECK(inside > 50);
    CHECK(under > 50);
}

TEST_CASE("A foot under an overhang is neither lifted onto it nor counted as buried",
          "[locomotion][hazard]") {
    // A static ball hanging just above a spider's foot, clear of it: the ground-aware legs
    // must not push the leg's joints up onto the ball (it is not ground under them), and
    // the penetration metric must not count the ball's top as ground above the foot.
    const Shipped sc = loadShipped("spider");
    const CreatureDesc& c = sc.creature;
    Rng rng(9);
    for (int seed = 1; seed <= 6; ++seed) {
        auto w = flatWorld(10.0f);
        CrowdSettings cs;
        cs.seed = uint64_t(seed);
        // The ball is placed over foot 0 once the spider stands (spawning with it there
        // would plant the foot on the ball's top).
        w->commit();
        Crowd crowd(*w, cs);
        auto id = crowd.spawn(c, sc.gait, SpawnDesc{vec3(0.0f), 0.0f, vec3(0, 1, 0)});
        REQUIRE(id.ok());
        const vec3 foot = crowd.pose(*id).leg(0).target_ws;
        const float ball = rng.uniform(0.015f, 0.03f);
        const float clearance = rng.uniform(0.004f, 0.01f);
        world::ObstacleDesc d;
        d.shape = world::ObstacleShape::kSphere;
        d.radius_m = ball;
        d.tag = world::SurfaceTag::kForbidden;
        // Over the foot, offset outward so that the leg does not run through it.
        const vec3 out = glm::normalize(vec3(foot.x, 0.0f, foot.z));
        d.pose_ws =
            glm::translate(mat4(1.0f), foot + out * (0.5f * ball) +
                                           vec3(0, c.legs[0].foot_radius_m + clearance + ball, 0));
        REQUIRE(w->addObstacle(d).ok());
        w->commit();
        float lowest_above = 1e9f;
        for (int f = 0; f < 120; ++f) {
            crowd.step(kDt);
            const PoseView p = crowd.pose(*id);
            const vec3 centre = vec3(d.pose_ws[3]);
            for (const vec3& j : p.leg(0).joints_ws)
                lowest_above = std::min(lowest_above, glm::length(j - centre) - ball);
        }
        const Metrics m = crowd.metrics();
        INFO("seed " << seed << ": ball " << ball << " m, " << clearance
                     << " m over the foot; penetration " << m.penetration_mm_max
                     << " mm, closest joint " << lowest_above * 1e3f << " mm from the ball");
        CHECK(m.penetration_mm_max <= 1.0);
        CHECK(lowest_above > -0.002f);
    }
}

TEST_CASE("A foot whose foothold is carried off over forbidden ground is held up",
          "[locomotion][hazard]") {
    // A spider stands with one foot on a small walkable pad and the others on a thin
    // forbidden slab. The pad then slides away, faster than the leg can follow, in a random
    // direction. Nowhere is valid to step (all the ground is forbidden), so the leg must be
    // held up off the ground within its reach, rather than left stretched toward its
    // lost foothold; and no foot may land on the slab.
    const Shipped sc = loadShipped("spider");
    const CreatureDesc& c = sc.creature;
    Rng rng(13);
    for (int seed = 1; seed <= 6; ++seed) {
        world::AnalyticGround g = world::AnalyticGround::plane();
        constexpr float kSlab = 0.002f;
        (void)g.addBox(vec3(-2.0f, 0.0f, -2.0f), vec3(2.0f, kSlab, 2.0f),
                       world::SurfaceTag::kForbidden);
        CrowdSettings cs;
        cs.seed = uint64_t(seed);
        const size_t leg = size_t(rng.uniform(0.0f, float(c.legs.size()) - 0.01f));
        // Where that foot stands: spawn once without the pad.
        vec3 foot(0.0f);
        {
            Crowd probe(g, cs);
            auto id = probe.spawn(c, sc.gait, SpawnDesc{vec3(0.0f), 0.0f, vec3(0, 1, 0)});
            REQUIRE(id.ok());
            foot = probe.pose(*id).leg(leg).target_ws;
        }
        const uint32_t pad = g.addBox(vec3(foot.x - 0.02f, 0.0f, foot.z - 0.02f),
                                      vec3(foot.x + 0.02f, 2.0f * kSlab, foot.z + 0.02f),
                                      world::SurfaceTag::kWalkable);
        Crowd crowd(g, cs);
        auto id = crowd.spawn(c, sc.gait, SpawnDesc{vec3(0.0f), 0.0f, vec3(0, 1, 0)});
        REQUIRE(id.ok());
        const float a = rng.uniform(0.0f, kTwoPi);
        const vec3 dir(std::cos(a), 0.0f, std::sin(a));
        const float reach = legReach(c.legs[leg]);
        int stretched_run = 0, longest_stretched = 0, slab_landings = 0;
        bool was_swing = false;
        for (int f = 1; f <= 180; ++f) {
            // 3 leg reaches a second, for half a second, then it stays away.
            g.setBoxOffset(pad, dir * (3.0f * reach * std::min(0.5f, float(f) * kDt)));
            crowd.step(kDt);
            const PoseView p = crowd.pose(*id);
            for (size_t i = 0; i < p.leg_count; ++i) {
                const LegPoseView l = p.leg(i);
                if (i == leg) {
                    const bool stretched =
                        l.in_stance && glm::length(l.target_ws - l.joints_ws[0]) > 1.02f * reach;
                    stretched_run = stretched ? stretched_run + 1 : 0;
                    longest_stretched = std::max(longest_stretched, stretched_run);
                    if (was_swing && l.in_stance)
                        slab_landings += l.target_ws.y <= kSlab + 1e-4f &&
                                         glm::length(vec2(l.target_ws.x, l.target_ws.z)) < 1.9f;
                    was_swing = !l.in_stance;
                }
            }
        }
        const PoseView p = crowd.pose(*id);
        const LegPoseView l = p.leg(leg);
        INFO("seed " << seed << ", leg " << leg << ": longest stretched run " << longest_stretched
                     << " frames, foot at the end " << l.target_ws.x << " " << l.target_ws.y << " "
                     << l.target_ws.z << ", " << glm::length(l.target_ws - l.joints_ws[0]) / reach
                     << " reaches from the hip");
        CHECK(longest_stretched <= 3);
        CHECK(slab_landings == 0);
        CHECK(glm::length(l.target_ws - l.joints_ws[0]) <= reach);
        CHECK(l.target_ws.y > kSlab);
        CHECK(crowd.metrics().nan_count == 0);
    }
}
