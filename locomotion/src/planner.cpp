// FootstepPlanner.
//
// Design note. This is the footstep search of Abdul Karim et al. 2013 (sections 5 and
// 6). At lift-off the nominal footprint is where the rest stance will be under the hip
// halfway through the next stance (a Raibert-style placement, so the foot passes under
// its rest position mid-stance). Candidates are sampled on rings × sectors around it in
// the plane perpendicular to the creature's up and raycast onto the terrain in one
// batch (packets in the Embree implementation). A candidate is rejected when it is over
// a gap (no hit, or far below), on a forbidden surface, too steep, out of the leg's
// reach at touch-down or at the end of the stance, inside another foot's circle, or on
// the wrong side of the body (crossed legs). The surviving footprints are ranked by a
// cost — distance to nominal, slope, reach margin, step height — and the best few get
// swing trajectories tested for clearance: Bézier arcs of increasing height and, at full
// detail, arcs bent to either side (lateral detours), tested as capsules along a
// polyline. The first clear arc of a footprint is its cheapest; the best (footprint, arc)
// couple wins. If nothing survives, a wider ring and shorter steps (toward the current
// foot) are tried; if that fails too, the plan fails and the caller keeps the foot
// planted, slows the body and counts a footstep failure.

#include "tarsus/locomotion/planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tarsus::loco {
namespace {

constexpr int kMaxCandidates = 1 + 4 * 12 + 16;  // rings x sectors cap, plus fallback
// The swing arc is tested as a polyline of this many segments (capsules of 5 rays each, the
// first one its axis only): a cubic arc is within 3% of its height of six chords. (Five
// sagged enough under the arc at stair edges to refuse a harvestman's steps up a flight.)
constexpr int kCurveSamples = 6;
// An arc may take the foot up to this fraction of the reach from the moving hip.
constexpr float kArcReach = 0.98f;
// What an arc beyond that adds to its couple's cost (a footprint's costs are distances to
// nominal and margins in units of the span and the reach; a trajectory's own 0.25 a height
// step and 0.35 a detour).
constexpr float kArcOverCost = 1.0f;

const Color kValid = rgba(60, 220, 60);
const Color kRejected = rgba(220, 60, 60);
const Color kChosen = rgba(255, 255, 255);
const Color kTrajectory = rgba(80, 160, 255);

struct Candidate {
    vec3 p_ws;
    vec3 n_ws;
    uint32_t geom;
    float cost;
    bool tested = false;  ///< its trajectories were tested (or it was filtered out)
};

}  // namespace

PlannerEffort plannerEffortFull() { return PlannerEffort{}; }
PlannerEffort plannerEffortReduced() {
    PlannerEffort e;
    e.rings = 2;
    e.sectors = 6;
    e.heights = 2;
    e.detours = false;
    e.footprints_tested = 2;
    return e;
}
PlannerEffort plannerEffortCoarse() {
    PlannerEffort e;
    e.rings = 0;
    e.sectors = 1;
    e.heights = 1;
    e.detours = false;
    e.trajectory_tests = false;
    e.footprints_tested = 1;
    return e;
}

SwingCurve makeSwingCurve(const vec3& start, const vec3& target, const vec3& up, float height,
                          const vec3& detour) {
    SwingCurve c;
    c.start_ws = start;
    c.target_ws = target;
    c.up_ws = up;
    const float dh = glm::dot(target - start, up);  // > 0 stepping up
    // A cubic with both inner control points lifted by L peaks at 0.75 L above the chord.
    const float h = std::max(0.0f, height) / 0.75f;
    c.lift1_m = h + std::max(0.0f, dh);
    c.lift2_m = h + std::max(0.0f, -dh);
    c.detour_ws = detour / 0.75f;
    return c;
}

namespace {

// Does the foot stay within kArcReach of the hip all along the arc? The hip moves
// linearly in time from `hip0` to `hip1`; the foot follows the arc eased in time (the
// swing's own timing). No rays.
bool arcInReach(const SwingCurve& c, const vec3& hip0, const vec3& hip1, float reach) {
    if (!isFinite(hip0)) return true;
    const float bound = kArcReach * reach;
    constexpr int kSamples = 16;  // no rays: as many as it takes
    for (int i = 1; i < kSamples; ++i) {
        const float t = float(i) / float(kSamples);
        const vec3 hip = hip0 + (hip1 - hip0) * t;
        if (glm::length(c.at(smoothstep01(t)) - hip) > bound) return false;
    }
    return true;
}

// The arc as a polyline lifted off its end points, for the capsule test.
bool curveClear(const world::GroundQuery& g, const SwingCurve& c, float u0, float radius,
                uint32_t* rays) {
    vec3 pts[kCurveSamples + 1];
    int n = 0;
    const float lift = 2.0f * radius + std::min(0.005f, 2.0f * radius);
    for (int i = 0; i <= kCurveSamples; ++i) {
        const float u = u0 + (1.0f - u0) * float(i) / float(kCurveSamples);
        vec3 p = c.at(u);
        if (i == 0 && u0 <= 0.0f) p += c.up_ws * lift;
        if (i == kCurveSamples) p += c.up_ws * lift;
        pts[n++] = p;
    }
    // The first segment leaves the ground the foot stands on (perhaps against a riser):
    // only its axis is tested (one ray), so that a foot can always lift. Every other
    // segment, including the landing, keeps the full radius, so no foot lands against a
    // wall. Segment by segment: the first blocked one ends the test.
    // A segment in a box the ground knows to be empty needs no ray.
    for (int i = 0; i + 1 < n; ++i) {
        const float r = (i == 0 && u0 <= 0.0f) ? 0.0f : radius;
        if (g.capsuleBoxClear(pts[i], pts[i + 1], r)) continue;
        if (rays) *rays += r > 0.0f ? uint32_t(world::kCapsuleRays) : 1u;
        if (!g.segmentClear(pts[i], pts[i + 1], r)) return false;
    }
    return true;
}

// Can a leg of total length `reach` from `hip` to `foot` keep its joints `margin` above
// the ground? Every point of a chain of length R between A and B lies in the ellipsoid
// |P - A| + |P - B| <= R, whose half-height over the straight line shrinks to nothing as
// the leg straightens. Where the ground rises above the line hip -> foot by more than
// kKneeRoom of that half-height, no bend of the knees clears it (a nearly straight leg
// over a boulder's shoulder, a knee through a crate's corner). One ray along the line;
// only when it hits, one back from the foot's end (where the line leaves the obstacle)
// and the ground under six points of the line: a quarter, half and three quarters of the
// way, 90 %, and just past where it enters and before it leaves the obstacle (so that a
// thin wall is not missed, and a flat top is measured at its edges, where it rises most).
constexpr float kKneeRoom = 0.6f;
bool legLineClear(const world::GroundQuery& g, const vec3& hip, const vec3& foot, const vec3& up,
                  float reach, float margin, uint32_t* rays) {
    const vec3 d = foot - hip;
    const float len = glm::length(d);
    if (!(len > 1e-6f) || !isFinite(d)) return true;
    const vec3 dir = d / len;
    // Short of the foot's own ground.
    const float end = len - std::min(0.5f * len, 2.0f * margin);
    world::Ray line;
    line.origin_ws = hip;
    line.direction_ws = dir;
    line.t_max_m = end;
    if (g.capsuleBoxClear(hip, hip + dir * end, 0.0f)) return true;
    ++*rays;
    const world::RayHit in = g.raycast(line);
    if (!in.hit || !std::isfinite(in.distance_m)) return true;
    line.origin_ws = hip + dir * end;
    line.direction_ws = -dir;
    line.t_max_m = end - in.distance_m;
    ++*rays;
    const world::RayHit out = g.raycast(line);
    const float exit = out.hit && std::isfinite(out.distance_m) ? end - out.distance_m : end;
    const float a = 0.5f * reach, c = 0.5f * len;
    const float b = std::sqrt(std::max(0.0f, a * a - c * c));
    constexpr int kSamples = 6;
    const float inset = std::min(0.01f * len, 0.25f * std::max(0.0f, exit - in.distance_m));
    const float at_s[kSamples] = {0.25f,
                                  0.5f,
                                  0.75f,
                                  0.9f,
                                  std::clamp((in.distance_m + inset) / len, 0.0f, 1.0f),
                                  std::clamp((exit - inset) / len, 0.0f, 1.0f)};
    world::Ray down[kSamples];
    world::RayHit hit[kSamples];
    float room[kSamples];
    vec3 at[kSamples];
    for (int k = 0; k < kSamples; ++k) {
        const float u = (at_s[k] - 0.5f) * len;
        room[k] = b * std::sqrt(std::max(0.0f, 1.0f - u * u / (a * a)));
        at[k] = hip + d * at_s[k];
        down[k].origin_ws = at[k] + up * reach;
        down[k].direction_ws = -up;
        down[k].t_max_m = 2.0f * reach;
    }
    g.raycastBatch(std::span<const world::Ray>(down, kSamples),
                   std::span<world::RayHit>(hit, kSamples));
    *rays += kSamples;
    for (int k = 0; k < kSamples; ++k) {
        if (!hit[k].hit || !isFinite(hit[k].point_ws)) continue;
        const float rise = glm::dot(hit[k].point_ws - at[k], up);
        if (rise + margin > kKneeRoom * room[k]) return false;
    }
    return true;
}

// What a footprint whose leg crosses another's adds to its cost: more than the other
// terms of a valid candidate add up to, so any footprint that crosses no leg wins.
constexpr float kCrossingCost = 4.0f;

// Whether the line from this leg's hip at touch-down to footprint p crosses, seen from
// above (in the plane of e1, e2), the line from another leg's hip to its foot. Only a
// proper crossing counts: lines that touch or run along each other do not.
bool crossesAnotherLeg(const FootstepRequest& r, const vec3& p, const vec3& e1, const vec3& e2) {
    const auto flat = [&](const vec3& v) { return vec2(glm::dot(v, e1), glm::dot(v, e2)); };
    const auto orient = [](vec2 a, vec2 b, vec2 c) {
        return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    };
    const vec2 a = flat(r.hip_touchdown_ws), b = flat(p);
    for (const OtherFoot& o : r.other_feet) {
        if (!o.has_hip) continue;
        const vec2 c = flat(o.hip_ws), d = flat(o.position_ws);
        if (orient(a, b, c) * orient(a, b, d) < 0.0f && orient(c, d, a) * orient(c, d, b) < 0.0f)
            return true;
    }
    return false;
}

}  // namespace

FootstepPlan planFootstep(const world::GroundQuery& ground, const FootstepRequest& r,
                          DebugDraw* draw) {
    FootstepPlan plan;
    const vec3 up = safeNormalize(r.up_ws, vec3(0, 1, 0));
    const float span = std::max(1e-3f, r.span_m);
    const float reach = std::max(1e-3f, r.reach_m);
    const vec3 e1 = safeNormalize(projectOnPlane(r.body_right_ws, up), anyPerpendicular(up));
    const vec3 e2 = glm::cross(up, e1);
    const float nominal_h = glm::dot(r.nominal_ws, up);
    const float cast_above = reach;
    const float cast_below = 2.0f * reach;

    world::Ray rays[kMaxCandidates];
    world::RayHit hits[kMaxCandidates];
    vec3 points[kMaxCandidates];
    Candidate valid[kMaxCandidates];

    // Grows the plan's relief box by p (kept out of the box when not finite).
    auto metRelief = [&](const vec3& p) {
        if (!isFinite(p)) return;
        plan.relief_lo_ws = glm::min(plan.relief_lo_ws, p);
        plan.relief_hi_ws = glm::max(plan.relief_hi_ws, p);
    };

    const PlannerEffort& e = r.effort;
    const int sectors = std::clamp(e.sectors, 1, 12);
    auto ringStep = [&](int pass) { return (pass == 0 ? 0.14f : 0.28f) * span; };
    auto ringCount = [&](int pass) {
        return std::clamp(pass == 0 ? e.rings : std::max(2, e.rings), 0, 4);
    };
    // Casts the candidates of rings [ring_lo, ring_hi] (ring 0: the nominal footprint; the
    // widened pass adds shorter steps with its last ring) and adds the valid ones to the
    // first nv of `valid`, which stay sorted by cost. Returns the new count.
    auto runSearch = [&](int pass, int ring_lo, int ring_hi, int nv) -> int {
        // Sample points in the plane.
        int n = 0;
        const float ring_step = ringStep(pass);
        const int rings = ringCount(pass);
        if (ring_lo == 0) points[n++] = r.nominal_ws;
        for (int k = std::max(1, ring_lo); k <= std::min(rings, ring_hi); ++k)
            for (int s = 0; s < sectors && n < kMaxCandidates; ++s) {
                const float a =
                    kTwoPi * (float(s) + r.sector_phase + 0.5f * float(k & 1)) / float(sectors);
                points[n++] =
                    r.nominal_ws + (e1 * std::cos(a) + e2 * std::sin(a)) * (ring_step * float(k));
            }
        if (pass == 1 && ring_hi >= rings) {
            // Shorter steps: toward the current foot.
            const vec3 back = projectOnPlane(r.start_ws - r.nominal_ws, up);
            for (float f : {0.35f, 0.6f, 0.85f})
                if (n < kMaxCandidates) points[n++] = r.nominal_ws + back * f;
        }
        for (int i = 0; i < n; ++i) {
            const float above = nominal_h - glm::dot(points[i], up);  // bring to nominal level
            rays[i].origin_ws = points[i] + up * (above + cast_above);
            rays[i].direction_ws = -up;
            rays[i].t_max_m = cast_above + cast_below;
        }
        ground.raycastBatch(std::span<const world::Ray>(rays, size_t(n)),
                            std::span<world::RayHit>(hits, size_t(n)));
        plan.rays += uint32_t(n);
        for (int i = 0; i < n; ++i) {
            const world::RayHit& h = hits[i];
            auto reject = [&](uint16_t& counter) {
                ++counter;
                if (draw) draw->point(h.hit ? h.point_ws : points[i], 5.0f, kRejected);
            };
            if (!h.hit || !isFinite(h.point_ws) ||
                nominal_h - glm::dot(h.point_ws, up) > 0.75f * reach) {
                reject(plan.rejected.gap);
                continue;
            }
            if (h.tag == world::SurfaceTag::kForbidden) {
                reject(plan.rejected.forbidden);
                metRelief(h.point_ws);
                continue;
            }
            const float slope = angleBetween(safeNormalize(h.normal_ws, up), up);
            if (slope > r.max_slope_rad) {
                reject(plan.rejected.steep);
                metRelief(h.point_ws);
                continue;
            }
            const float d_td = glm::length(h.point_ws - r.hip_touchdown_ws);
            const float d_end = glm::length(h.point_ws - r.hip_stance_end_ws);
            if (d_td > r.max_reach_fraction * reach || d_end > 0.97f * reach ||
                d_td < r.min_reach_fraction * reach) {
                reject(plan.rejected.reach);
                continue;
            }
            bool collide = false;
            for (const OtherFoot& o : r.other_feet) {
                const vec3 d = projectOnPlane(h.point_ws - o.position_ws, up);
                if (glm::length(d) < r.foot_radius_m + o.radius_m) {
                    collide = true;
                    break;
                }
            }
            if (collide) {
                reject(plan.rejected.foot_circle);
                continue;
            }
            const bool crossing = crossesAnotherLeg(r, h.point_ws, e1, e2);
            if (r.side != 0.0f && glm::dot(h.point_ws - r.body_center_ws, e1) * r.side < 0.0f) {
                reject(plan.rejected.side);
                continue;
            }
            if (!r.hazards.empty() &&
                hazardRunsOver(ground, r.hazards, h.point_ws, up, r.foot_radius_m,
                               r.hazard_horizon_s, h.geometry_id, &plan.rays, true)) {
                reject(plan.rejected.hazard);
                continue;
            }
            if (draw) draw->point(h.point_ws, 5.0f, kValid);
            if (crossing) ++plan.rejected.crossing;
            Candidate c;
            c.p_ws = h.point_ws;
            c.n_ws = safeNormalize(h.normal_ws, up);
            c.geom = h.geometry_id;
            const float dn = glm::length(projectOnPlane(h.point_ws - r.nominal_ws, up)) / span;
            const float rest_frac = glm::length(r.nominal_ws - r.hip_touchdown_ws) / reach;
            const float reach_term = std::abs(d_td / reach - rest_frac);
            const float dh = std::abs(glm::dot(h.point_ws - r.start_ws, up)) / span;
            c.cost = 1.0f * dn + 0.3f * slope / std::max(1e-3f, r.max_slope_rad) +
                     0.6f * reach_term + 0.4f * dh + (pass == 1 ? 0.5f : 0.0f) +
                     (crossing ? kCrossingCost : 0.0f);
            valid[nv++] = c;
        }
        std::sort(valid, valid + nv,
                  [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
        return nv;
    };

    // The search for the best couple keeps its state across rings: the best cost so far,
    // and how many footprints had their trajectories tested or were filtered out.
    float best = std::numeric_limits<float>::infinity();
    bool found = false;
    int trajectories = 0, filtered = 0;
    auto chooseTrajectory = [&](int nv) -> bool {
        const int heights = std::clamp(e.heights, 1, 3);
        static constexpr float kHeights[3] = {1.0f, 1.75f, 2.5f};
        // The shin and knee tests are cheap filters: footprints they refuse do not count
        // toward the footprints whose trajectories are tested (near a wall they refused
        // all of the best four and the step failed), up to kMaxFiltered of them.
        constexpr int kMaxFiltered = 12;
        const int tested = std::max(1, e.footprints_tested);
        for (int i = 0; i < nv && trajectories < tested && filtered < kMaxFiltered; ++i) {
            Candidate& c = valid[i];
            if (c.cost >= best) break;  // costs only grow from here
            if (c.tested) continue;     // in an earlier ring's round
            c.tested = true;
            if (!e.trajectory_tests) {
                plan.curve = makeSwingCurve(r.start_ws, c.p_ws, up, r.step_height_m, vec3(0.0f));
                plan.footprint_ws = c.p_ws;
                plan.normal_ws = c.n_ws;
                plan.geometry_id = c.geom;
                plan.score = best = c.cost;
                return found = true;
            }
            if (r.shin_length_m > 0.0f) {
                const vec3 to_hip = safeNormalize(r.hip_touchdown_ws - c.p_ws, up);
                const vec3 dir = safeNormalize(to_hip + up, up);
                const vec3 a =
                    c.p_ws + up * (2.0f * r.shin_radius_m + std::min(0.005f, 0.05f * span));
                const auto shinClear = [&](const vec3& b) {
                    if (ground.capsuleBoxClear(a, b, r.shin_radius_m)) return true;
                    plan.rays += 5;
                    return ground.segmentClear(a, b, r.shin_radius_m);
                };
                bool clear = shinClear(a + dir * r.shin_length_m);
                const vec3 rest = safeNormalize(r.shin_rest_dir_ws, vec3(0.0f));
                if (clear && glm::dot(rest, rest) > 0.5f && glm::dot(rest, dir) < 0.98f)
                    clear = shinClear(a + rest * r.shin_length_m);
                if (!clear) {
                    ++plan.rejected.shin;
                    metRelief(c.p_ws);
                    ++filtered;
                    continue;
                }
            }
            if (r.knee_test) {
                const float margin = r.clearance_radius_m + 0.002f * reach;
                if (!legLineClear(ground, r.hip_touchdown_ws, c.p_ws, up, reach, margin,
                                  &plan.rays) ||
                    !legLineClear(ground, r.hip_stance_end_ws, c.p_ws, up, reach, margin,
                                  &plan.rays)) {
                    ++plan.rejected.knee;
                    metRelief(c.p_ws);
                    ++filtered;
                    continue;
                }
            }
            ++trajectories;
            const vec3 stride = projectOnPlane(c.p_ws - r.start_ws, up);
            const vec3 lateral = safeNormalize(glm::cross(up, stride), e1);
            const int detours = e.detours ? 3 : 1;
            bool done = false;
            for (int hi = 0; hi < heights && !done; ++hi)
                for (int di = 0; di < detours && !done; ++di) {
                    const float side = di == 0 ? 0.0f : di == 1 ? 1.0f : -1.0f;
                    const float h = r.step_height_m * kHeights[hi];
                    const vec3 detour = lateral * (side * 0.35f * span);
                    float traj_cost = 0.25f * float(hi) + 0.35f * std::abs(side);
                    if (c.cost + traj_cost >= best) continue;
                    const SwingCurve curve = makeSwingCurve(r.start_ws, c.p_ws, up, h, detour);
                    // An arc the leg cannot follow bent costs more than any other choice
                    // of height or detour (a crab's leading legs often have no other): one
                    // that clears is kept while the rest of this footprint's arcs are
                    // tried.
                    const bool in_reach =
                        !r.has_hip_liftoff ||
                        arcInReach(curve, r.hip_liftoff_ws, r.hip_touchdown_ws, reach);
                    if (!in_reach) {
                        traj_cost += kArcOverCost;
                        if (c.cost + traj_cost >= best) continue;
                    }
                    if (!curveClear(ground, curve, 0.0f, r.clearance_radius_m, &plan.rays)) {
                        ++plan.rejected.trajectory;
                        metRelief(curve.start_ws);
                        metRelief(curve.at(0.5f));
                        metRelief(curve.target_ws);
                        continue;
                    }
                    best = c.cost + traj_cost;
                    plan.curve = curve;
                    plan.footprint_ws = c.p_ws;
                    plan.normal_ws = c.n_ws;
                    plan.geometry_id = c.geom;
                    plan.score = best;
                    found = true;
                    done = in_reach;
                }
        }
        return found;
    };

    // Ring by ring: every candidate of ring k is k ring steps from the nominal footprint,
    // so its cost is at least 0.14 k (the distance term alone); once the best couple costs
    // no more than that, no candidate of ring k or beyond can beat it and the search stops.
    // On even ground that is after the nominal footprint: one ray instead of a ring batch.
    int nv = 0;
    for (int k = 0; k <= ringCount(0); ++k) {
        nv = runSearch(0, k, k, nv);
        chooseTrajectory(nv);
        if (found && best <= ringStep(0) / span * float(k + 1)) break;
    }
    bool ok = found;
    plan.outcome = PlanOutcome::kNominal;
    if (!ok) {
        best = std::numeric_limits<float>::infinity();
        trajectories = filtered = 0;
        nv = runSearch(1, 0, ringCount(1), 0);
        ok = nv > 0 && chooseTrajectory(nv);
        plan.outcome = PlanOutcome::kWidened;
    }
    if (!ok) {
        plan.outcome = PlanOutcome::kFailed;
        return plan;
    }
    if (draw) {
        draw->sphere(plan.footprint_ws, r.foot_radius_m, kChosen);
        vec3 prev = plan.curve.at(0.0f);
        for (int i = 1; i <= 12; ++i) {
            const vec3 p = plan.curve.at(float(i) / 12.0f);
            draw->line(prev, p, kTrajectory);
            prev = p;
        }
    }
    return plan;
}

bool hazardRunsOver(const world::GroundQuery& ground, std::span<const world::MovingHazard> hazards,
                    const vec3& p, const vec3& up, float radius, float horizon_s,
                    uint32_t carried_by, uint32_t* rays, bool forbidden_only) {
    if (!(horizon_s > 0.0f)) return false;
    for (const world::MovingHazard& h : hazards) {
        if (h.geometry_id == carried_by) continue;
        if (forbidden_only && h.tag != world::SurfaceTag::kForbidden) continue;
        const vec3 v = h.pointVelocity(p);
        const float speed = glm::length(v);
        if (!(speed > 1e-4f) || !std::isfinite(speed)) continue;
        const float travel = speed * horizon_s + radius;
        if (glm::length(p - h.center_ws) - h.radius_m > travel) continue;
        // Where the hazard will be relative to p is where p is relative to it, moved back
        // along its motion: a ray from p (lifted off its own ground by the foot's radius)
        // against the motion finds it (a straight-line reading of a rotation, good for
        // the short horizon).
        world::Ray ray;
        ray.origin_ws = p + up * radius;
        ray.direction_ws = -v / speed;
        ray.t_max_m = travel;
        if (rays) ++*rays;
        const world::RayHit hit = ground.raycast(ray);
        if (hit.hit && hit.geometry_id == h.geometry_id) return true;
        // Already inside it (a foot on the ground that the playground's platform, a slab
        // sliding along the ground, has run over: its trailing face is farther than the
        // horizon): its top is above p with no face of it in between, where a roller
        // passing over a foot has its underside in between. A ray down onto its top,
        // then one up from p to there.
        const float span = 2.0f * h.radius_m;
        ray.origin_ws = p + up * (radius + span);
        ray.direction_ws = -up;
        ray.t_max_m = span;
        if (rays) ++*rays;
        const world::RayHit top = ground.raycast(ray);
        if (top.hit && top.geometry_id == h.geometry_id && std::isfinite(top.distance_m)) {
            const float rise = span - top.distance_m;  // its top above p + up * radius
            ray.origin_ws = p + up * radius;
            ray.direction_ws = up;
            ray.t_max_m = rise;
            if (rays) ++*rays;
            const world::RayHit below = ground.raycast(ray);
            const bool face_between = below.hit && below.geometry_id == h.geometry_id &&
                                      below.distance_m < rise - std::max(1e-5f, 0.05f * rise);
            if (!face_between) return true;
        }
    }
    return false;
}

bool swingStillValid(const world::GroundQuery& ground, const SwingCurve& curve, float u,
                     uint32_t target_geometry, float clearance_radius_m, float max_slope_rad,
                     bool test_path, uint32_t* rays) {
    const vec3 up = curve.up_ws;
    // Tolerances scale with the leg (its last segment's radius), capped for big legs.
    const float tol = std::min(0.02f, 10.0f * clearance_radius_m);
    const float above = std::max(curve.lift2_m, 4.0f * clearance_radius_m) + tol;
    const world::RayHit h = ground.groundBelow(curve.target_ws, up, above, 5.0f * tol);
    if (rays) *rays += 1;
    if (!h.hit || h.tag == world::SurfaceTag::kForbidden || h.geometry_id != target_geometry)
        return false;
    if (glm::length(h.point_ws - curve.target_ws) > tol) return false;
    if (angleBetween(safeNormalize(h.normal_ws, up), up) > max_slope_rad) return false;
    if (test_path && u < 0.85f) return curveClear(ground, curve, u, clearance_radius_m, rays);
    return true;
}

}  // namespace tarsus::loco
