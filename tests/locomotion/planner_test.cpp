#include "tarsus/locomotion/planner.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "no_broad_phase.h"
#include "tarsus/core/rng.h"
#include "tarsus/world/analytic_ground.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {
// A leg whose hip is at (0, 0.1, 0), stepping forward along +z on the right (+x) side.
FootstepRequest request(const vec3& nominal) {
    FootstepRequest r;
    r.up_ws = vec3(0, 1, 0);
    r.start_ws = nominal - vec3(0, 0, 0.1f);
    r.nominal_ws = nominal;
    r.hip_touchdown_ws = vec3(0.0f, 0.1f, nominal.z - 0.02f);
    r.hip_stance_end_ws = vec3(0.0f, 0.1f, nominal.z + 0.05f);
    r.body_center_ws = vec3(-0.05f, 0.1f, nominal.z);
    r.body_right_ws = vec3(1, 0, 0);
    r.side = 1.0f;
    r.reach_m = 0.3f;
    r.span_m = 0.15f;
    r.foot_radius_m = 0.015f;
    r.clearance_radius_m = 0.005f;
    r.step_height_m = 0.04f;
    return r;
}
bool inBox(const vec3& p, const world::AnalyticBox& b, float margin) {
    const vec3 lo = b.min_ws + b.offset_ws - vec3(margin),
               hi = b.max_ws + b.offset_ws + vec3(margin);
    return p.x >= lo.x && p.x <= hi.x && p.z >= lo.z && p.z <= hi.z;
}
}  // namespace

TEST_CASE("planFootstep on flat ground", "[locomotion][planner]") {
    const world::AnalyticGround g = world::AnalyticGround::plane();
    Rng rng(2);
    for (int seed = 0; seed < 12; ++seed) {
        FootstepRequest r = request(vec3(0.12f, 0.0f, rng.uniform(-1, 1)));
        r.sector_phase = rng.uniform();
        const FootstepPlan p = planFootstep(g, r);
        REQUIRE(p.outcome == PlanOutcome::kNominal);
        CHECK_FALSE(p.metRelief());  // nothing refused for relief on a plane
        CHECK(glm::length(p.footprint_ws - r.nominal_ws) < 1e-4f);
        CHECK(p.footprint_ws.y == Approx(0.0f).margin(1e-5));
        CHECK(p.rays > 0);
        // The arc starts and ends exactly on its end points and rises in between.
        CHECK(glm::length(p.curve.at(0.0f) - r.start_ws) < 1e-6f);
        CHECK(glm::length(p.curve.at(1.0f) - p.footprint_ws) < 1e-6f);
        CHECK(p.curve.at(0.5f).y == Approx(r.step_height_m).epsilon(0.01));
    }
}

TEST_CASE("planFootstep rejections", "[locomotion][planner]") {
    SECTION("never on a forbidden box") {
        Rng rng(4);
        for (int seed = 0; seed < 12; ++seed) {
            world::AnalyticGround g = world::AnalyticGround::plane();
            const vec3 nominal(0.12f, 0.0f, 0.0f);
            const vec3 c =
                nominal + vec3(rng.uniform(-0.02f, 0.02f), 0.0f, rng.uniform(-0.02f, 0.02f));
            g.addBox(c - vec3(0.04f, 0.0f, 0.04f), c + vec3(0.04f, 0.03f, 0.04f),
                     world::SurfaceTag::kForbidden);
            FootstepRequest r = request(nominal);
            r.sector_phase = rng.uniform();
            const FootstepPlan p = planFootstep(g, r);
            REQUIRE(p.outcome != PlanOutcome::kFailed);
            CHECK_FALSE(inBox(p.footprint_ws, g.boxes()[0], 0.0f));
            CHECK(p.rejected.forbidden > 0);
            // Where the search met relief: the forbidden box's top (the candidates on it)
            // is inside the relief box, which ends on the ground around it (the arcs it
            // refused start and end there).
            REQUIRE(p.metRelief());
            const world::AnalyticBox& fb = g.boxes()[0];
            CHECK(p.relief_hi_ws.y >= 0.03f - 1e-4f);
            CHECK(p.relief_lo_ws.y >= -1e-4f);
            CHECK(p.relief_lo_ws.x <= fb.max_ws.x);
            CHECK(p.relief_hi_ws.x >= fb.min_ws.x);
            CHECK(p.relief_lo_ws.z <= fb.max_ws.z);
            CHECK(p.relief_hi_ws.z >= fb.min_ws.z);
            // The arc clears the box.
            for (int i = 1; i < 20; ++i) {
                const vec3 q = p.curve.at(float(i) / 20.0f);
                const bool inside = inBox(q, g.boxes()[0], -1e-3f) && q.y < 0.03f;
                CHECK_FALSE(inside);
            }
        }
    }
    SECTION("too steep") {
        const world::AnalyticGround g =
            world::AnalyticGround::ramp(-1.0f, 1.0f, 10.0f, vec3(0, 1, 0), vec3(0, 0, 1));
        FootstepRequest r = request(vec3(0.12f, 0.0f, 0.0f));
        r.nominal_ws.y = g.heightAt(r.nominal_ws);
        r.max_slope_rad = 0.5f;
        const FootstepPlan p = planFootstep(g, r);
        CHECK(p.outcome == PlanOutcome::kFailed);
        CHECK(p.rejected.steep > 0);
        // Every refused candidate lies on the ramp, within the widest ring of the nominal.
        REQUIRE(p.metRelief());
        for (const vec3& q : {p.relief_lo_ws, p.relief_hi_ws}) {
            CHECK(std::abs(q.x - r.nominal_ws.x) <= 0.3f * r.span_m * 4.0f);
            CHECK(std::abs(q.z - r.nominal_ws.z) <= 0.3f * r.span_m * 4.0f);
        }
    }
    SECTION("over a gap") {
        // A deep trench where the nominal foot would land (padded with far knots: the
        // profile's flat extensions are only float-exact well away from their end).
        const world::AnalyticGround g({vec2(-100.0f, 0.0f), vec2(-0.2f, 0.0f), vec2(-0.2f, -5.0f),
                                       vec2(0.2f, -5.0f), vec2(0.2f, 0.0f), vec2(100.0f, 0.0f)},
                                      vec3(0, 1, 0), vec3(0, 0, 1));
        FootstepRequest r = request(vec3(0.12f, 0.0f, 0.0f));
        const FootstepPlan p = planFootstep(g, r);
        CHECK(p.rejected.gap > 0);
        if (p.outcome != PlanOutcome::kFailed) CHECK(std::abs(p.footprint_ws.z) >= 0.2f);
    }
    SECTION("inside another foot's circle") {
        const world::AnalyticGround g = world::AnalyticGround::plane();
        FootstepRequest r = request(vec3(0.12f, 0.0f, 0.0f));
        const OtherFoot other{r.nominal_ws + vec3(0.005f, 0.0f, 0.0f), 0.02f};
        r.other_feet = std::span<const OtherFoot>(&other, 1);
        const FootstepPlan p = planFootstep(g, r);
        REQUIRE(p.outcome != PlanOutcome::kFailed);
        CHECK(p.rejected.foot_circle > 0);
        CHECK(glm::length(p.footprint_ws - other.position_ws) >= r.foot_radius_m + other.radius_m);
    }
    SECTION("out of reach") {
        const world::AnalyticGround g = world::AnalyticGround::plane(vec3(0, 1, 0), -2.0f);
        const FootstepPlan p = planFootstep(g, request(vec3(0.12f, 0.0f, 0.0f)));
        CHECK(p.outcome == PlanOutcome::kFailed);
        CHECK(p.rejected.reach + p.rejected.gap > 0);
    }
}

TEST_CASE("planFootstep steps clear of a neighbouring leg's line", "[locomotion][planner]") {
    // Seen from above, a footprint whose line from the hip crosses a neighbour's line
    // from its hip to its foot puts the legs through each other and the feet out of
    // order. A neighbour is placed so that its line cuts the nominal step's line: the
    // plan takes a footprint clear of it. Without the neighbour's hip (no crossing test),
    // the nominal footprint itself.
    const world::AnalyticGround g = world::AnalyticGround::plane();
    const auto flat = [](const vec3& v) { return vec2(v.x, v.z); };
    const auto orient = [](vec2 a, vec2 b, vec2 c) {
        return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    };
    const auto crosses = [&](vec3 a3, vec3 b3, vec3 c3, vec3 d3) {
        const vec2 a = flat(a3), b = flat(b3), c = flat(c3), d = flat(d3);
        return orient(a, b, c) * orient(a, b, d) < 0.0f && orient(c, d, a) * orient(c, d, b) < 0.0f;
    };
    Rng rng(11);
    for (int seed = 0; seed < 30; ++seed) {
        INFO("seed " << seed);
        FootstepRequest r = request(vec3(0.12f, 0.0f, rng.uniform(-1, 1)));
        r.sector_phase = rng.uniform();
        // A point on the nominal step's line, seen from above, and a neighbour's line
        // through it at a random angle.
        const vec3 hip = r.hip_touchdown_ws;
        const float u = rng.uniform(0.3f, 0.6f);
        const vec3 mid = hip + (r.nominal_ws - hip) * u;
        const float a = rng.uniform(0.5f, 2.6f);
        const vec3 dir(std::cos(a), 0.0f, std::sin(a));
        OtherFoot other;
        // (short enough that footprints of the search pass around its ends)
        other.hip_ws = vec3(mid.x, hip.y, mid.z) - dir * rng.uniform(0.01f, 0.025f);
        other.position_ws = vec3(mid.x, 0.0f, mid.z) + dir * rng.uniform(0.01f, 0.025f);
        other.radius_m = 0.005f;
        REQUIRE(crosses(hip, r.nominal_ws, other.hip_ws, other.position_ws));
        r.other_feet = std::span<const OtherFoot>(&other, 1);
        const FootstepPlan blind = planFootstep(g, r);
        REQUIRE(blind.outcome == PlanOutcome::kNominal);
        CHECK(glm::length(blind.footprint_ws - r.nominal_ws) < 1e-4f);
        CHECK(blind.rejected.crossing == 0);
        other.has_hip = true;
        const FootstepPlan p = planFootstep(g, r);
        REQUIRE(p.outcome != PlanOutcome::kFailed);
        CHECK(p.rejected.crossing > 0);
        CHECK_FALSE(crosses(hip, p.footprint_ws, other.hip_ws, other.position_ws));
    }
}

TEST_CASE("planFootstep trajectories", "[locomotion][planner]") {
    SECTION("a wall between lift-off and nominal needs a higher arc") {
        world::AnalyticGround g = world::AnalyticGround::plane();
        const vec3 nominal(0.12f, 0.0f, 0.0f);
        // A thin walkable ridge across the path, taller than the nominal arc.
        g.addBox(vec3(0.0f, 0.0f, -0.055f), vec3(0.3f, 0.06f, -0.045f),
                 world::SurfaceTag::kWalkable);
        FootstepRequest r = request(nominal);
        const FootstepPlan p = planFootstep(g, r);
        REQUIRE(p.outcome != PlanOutcome::kFailed);
        CHECK(p.rejected.trajectory > 0);
        // The refused arcs' ends and tops span the ridge they met.
        REQUIRE(p.metRelief());
        CHECK(p.relief_lo_ws.z < -0.055f);
        CHECK(p.relief_hi_ws.z > -0.045f);
        std::vector<vec3> pts;
        for (int i = 0; i <= 40; ++i)
            pts.push_back(p.curve.at(float(i) / 40.0f) + vec3(0, 0.008f, 0));
        CHECK(g.polylineClearance(std::span<const vec3>(pts).subspan(1, pts.size() - 2),
                                  r.clearance_radius_m)
                  .clear);
    }
    SECTION("no trajectory tests: nominal arc") {
        world::AnalyticGround g = world::AnalyticGround::plane();
        g.addBox(vec3(0.0f, 0.0f, -0.055f), vec3(0.3f, 0.06f, -0.045f),
                 world::SurfaceTag::kWalkable);
        FootstepRequest r = request(vec3(0.12f, 0.0f, 0.0f));
        r.effort = plannerEffortCoarse();
        const FootstepPlan p = planFootstep(g, r);
        REQUIRE(p.outcome != PlanOutcome::kFailed);
        CHECK(p.rejected.trajectory == 0);
        CHECK(p.rays == 1);
    }
    SECTION("makeSwingCurve clears the higher end") {
        const SwingCurve c =
            makeSwingCurve(vec3(0), vec3(0, 0.1f, 0.2f), vec3(0, 1, 0), 0.03f, vec3(0));
        float top = -1.0f;
        for (int i = 0; i <= 50; ++i) top = std::max(top, c.at(float(i) / 50.0f).y);
        CHECK(top > 0.1f);
    }
}

TEST_CASE("swingStillValid", "[locomotion][planner]") {
    world::AnalyticGround g = world::AnalyticGround::plane();
    const uint32_t box =
        g.addBox(vec3(5, 0, 5), vec3(5.2f, 0.05f, 5.2f), world::SurfaceTag::kForbidden);
    const SwingCurve c =
        makeSwingCurve(vec3(0, 0, 0), vec3(0, 0, 0.2f), vec3(0, 1, 0), 0.04f, vec3(0));
    uint32_t rays = 0;
    CHECK(
        swingStillValid(g, c, 0.2f, world::AnalyticGround::kTerrainId, 0.005f, 0.6f, true, &rays));
    CHECK(rays > 1);
    // The forbidden box moves onto the target.
    g.setBoxOffset(box, vec3(-5.1f, 0.0f, -4.9f));
    CHECK_FALSE(
        swingStillValid(g, c, 0.2f, world::AnalyticGround::kTerrainId, 0.005f, 0.6f, false, &rays));
}

namespace {
// Length of the shortest path from h to f (h on the near side, f on the far side of the
// wall x in [x0, x1], as high as top, running along z without end) that stays outside the
// wall: the upper convex hull of h, the wall's two top corners and f in the x-y plane,
// with the z difference spread along it (the wall is a prism along z).
float pathOverWall(const vec3& h, const vec3& f, float x0, float x1, float top) {
    std::vector<vec2> pts = {vec2(h.x, h.y), vec2(x0, top), vec2(x1, top), vec2(f.x, f.y)};
    std::vector<vec2> hull;
    for (const vec2& p : pts) {
        // Keep the hull's turns clockwise (upper hull, left to right).
        while (hull.size() >= 2) {
            const vec2 a = hull[hull.size() - 2], b = hull.back();
            const float cross = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
            if (cross < 0.0f) break;
            hull.pop_back();
        }
        hull.push_back(p);
    }
    float l2 = 0.0f;
    for (size_t i = 1; i < hull.size(); ++i) l2 += glm::length(hull[i] - hull[i - 1]);
    return std::sqrt(l2 * l2 + (f.z - h.z) * (f.z - h.z));
}
}  // namespace

TEST_CASE("planFootstep knee test: the leg can reach over what rises between hip and foot",
          "[locomotion][planner]") {
    // A forbidden wall between the hip and the nominal footprint, along the stride, of
    // random height around the straight hip-foot line. A footprint past the wall is only
    // fine if a leg of the given reach could go over the wall's top (with its joint
    // margin) from the hip at touch-down and at the end of the stance. With the knee test,
    // none of the chosen footprints breaks that; without it, some do (so the property is
    // not vacuous), and some footprints past the wall stay allowed (the test is not a
    // blanket refusal).
    Rng rng(17);
    int beyond_with = 0, bad_with = 0, bad_without = 0, plans = 0;
    for (int seed = 0; seed < 300; ++seed) {
        const float x = rng.uniform(0.1f, 0.2f);
        const float hip_h = rng.uniform(0.06f, 0.12f);
        const vec3 nominal(x, 0.0f, 0.0f);
        FootstepRequest r = request(nominal);
        r.hip_touchdown_ws = vec3(0.0f, hip_h, -0.02f);
        r.hip_stance_end_ws = vec3(0.0f, hip_h, 0.04f);
        const float d = std::max(glm::length(nominal - r.hip_touchdown_ws),
                                 glm::length(nominal - r.hip_stance_end_ws));
        r.reach_m = d / rng.uniform(0.7f, 0.9f);
        r.body_center_ws = vec3(-0.05f, hip_h, 0.0f);
        r.sector_phase = rng.uniform();
        const float x0 = rng.uniform(0.3f, 0.6f) * x;
        const float x1 = x0 + rng.uniform(0.005f, 0.04f);
        // The line's height over the wall's far edge, plus -1..8 cm.
        const float line_h = hip_h * (1.0f - x1 / x);
        const float top = std::max(0.005f, line_h + rng.uniform(-0.01f, 0.08f));
        world::AnalyticGround g = world::AnalyticGround::plane();
        g.addBox(vec3(x0, 0.0f, -1.0f), vec3(x1, top, 1.0f), world::SurfaceTag::kForbidden);
        const float margin = r.clearance_radius_m;
        for (bool knee : {true, false}) {
            r.knee_test = knee;
            const FootstepPlan p = planFootstep(g, r);
            if (p.outcome == PlanOutcome::kFailed) continue;
            const vec3 f = p.footprint_ws;
            if (knee) ++plans;
            if (f.x <= x1) continue;  // on the hip's side
            const bool fits =
                pathOverWall(r.hip_touchdown_ws, f, x0, x1, top + margin) <= r.reach_m &&
                pathOverWall(r.hip_stance_end_ws, f, x0, x1, top + margin) <= r.reach_m;
            INFO("seed " << seed << ": wall " << x0 << ".." << x1 << " top " << top
                         << ", footprint " << f.x << " " << f.y << " " << f.z << ", reach "
                         << r.reach_m << ", knee rejections " << p.rejected.knee);
            if (knee) {
                ++beyond_with;
                CHECK(fits);
                bad_with += fits ? 0 : 1;
            } else {
                bad_without += fits ? 0 : 1;
            }
        }
    }
    INFO(plans << " plans, " << beyond_with << " past the wall with the knee test, " << bad_without
               << " unreachable ones without it");
    CHECK(bad_with == 0);
    CHECK(bad_without >= 20);
    CHECK(beyond_with > 50);
    CHECK(plans > 100);
}

TEST_CASE("planFootstep with the ground's broad phase: the same plans as without it, in fewer rays",
          "[locomotion][planner][property]") {
    const world::TerrainKind kinds[] = {world::TerrainKind::kHills, world::TerrainKind::kStairs,
                                        world::TerrainKind::kBoulders,
                                        world::TerrainKind::kPlayground};
    uint64_t rays_with = 0, rays_without = 0;
    int plans = 0;
    for (world::TerrainKind kind : kinds) {
        for (uint64_t seed = 1; seed <= 3; ++seed) {
            CAPTURE(int(kind), seed);
            world::TerrainSettings ts = world::defaultTerrainSettings(kind);
            ts.seed = seed;
            ts.size_m = 16.0f;
            ts.cells = 64;
            auto t = world::Terrain::generate(ts);
            REQUIRE(t.ok());
            world::World w;
            REQUIRE(w.setTerrain(t.value().mesh()).ok());
            w.commit();
            const test::NoBroadPhase traced(w);
            Rng rng(seed * 7 + uint64_t(kind));
            for (int i = 0; i < 60; ++i) {
                // The test leg moved to a random spot, its nominal footprint on the ground.
                const float x = rng.uniform(-6.0f, 6.0f), z = rng.uniform(-6.0f, 6.0f);
                const vec3 shift(x, t.value().heightAt(x + 0.12f, z), z);
                FootstepRequest r = request(vec3(0.12f, 0.0f, 0.0f));
                for (vec3* p : {&r.start_ws, &r.nominal_ws, &r.hip_touchdown_ws,
                                &r.hip_stance_end_ws, &r.body_center_ws})
                    *p += shift;
                r.start_ws.y = t.value().heightAt(r.start_ws.x, r.start_ws.z);
                r.sector_phase = rng.uniform();
                const FootstepPlan a = planFootstep(w, r);
                const FootstepPlan b = planFootstep(traced, r);
                REQUIRE(a.outcome == b.outcome);
                CHECK(a.footprint_ws == b.footprint_ws);
                CHECK(a.score == b.score);
                CHECK(a.curve.target_ws == b.curve.target_ws);
                CHECK(a.curve.lift1_m == b.curve.lift1_m);
                CHECK(a.curve.lift2_m == b.curve.lift2_m);
                CHECK(a.curve.detour_ws == b.curve.detour_ws);
                CHECK(a.rays <= b.rays);
                rays_with += a.rays;
                rays_without += b.rays;
                plans += a.outcome != PlanOutcome::kFailed;
            }
        }
    }
    CHECK(plans > 400);
    // The arcs' upper segments lie over empty cells: a real share of the rays goes.
    CHECK(double(rays_with) < 0.8 * double(rays_without));
}
