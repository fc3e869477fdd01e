// Stage 10, ground contact: the interior joints of every solved leg are kept out of the
// ground. The ground under the joints that need it is probed (one batch per creature:
// a joint whose last probe still vouches for it is not probed again) and joints below it are
// pushed back out over its tangent planes, three rounds at most, every frame the leg is
// solved (skipping frames lets the warm-started solve pull a knee back down unseen). The
// rungs of the ladder that need the probes live here: lift over the tangent planes; stand
// the last segment up from the foot; keep out of an obstacle's side faces; raise a
// swinging foot off its arc; keep the first on-target solve; and, when nothing clears,
// keep the least buried pose and ask the leg to step early (blocked). A joint pressed on
// the ground with no room left to rise pins its hip for the pelvis. Finally every leg's
// pose is checked for non-finite values (reset to rest, counted).

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "frame.h"

namespace tarsus::loco {
namespace {

// A swinging leg whose joints cannot clear the ground with the foot on the arc keeps the
// cleared pose if its foot stays within this fraction of the reach from the arc.
constexpr float kSwingLiftSlack = 0.25f;
// A joint of a planted leg pressed against the ground (within 1% of the reach of its
// floor) whose two sub-chains, hip to joint and joint to foot, span more than this
// fraction of the reach has no room left to rise: the body stops carrying the hip away
// from the foot (an ant's knee on a boulder's shoulder, pushed out each frame until the
// leg ran out of bend, then left 17 mm inside).
constexpr float kPinRoom = 0.97f;
// A joint clear of the ground is probed again after at most this many frames...
constexpr uint8_t kMaxProbeAge = 8;
// A joint within this fraction of its leg's reach of where a plan met relief is probed as
// one near relief (jointsToProbe). At a tenth, a spider's knee went 1.7 mm into a kerb's
// edge that the whole creature's relief kept it out of; from a quarter on, the obstacle
// tests' joints are kept out as well as by relief anywhere near the creature.
constexpr float kReliefNear = 0.25f;
// No floor under a joint: a half-space every point is in.
constexpr float kNoFloor = -std::numeric_limits<float>::infinity();

// How far above the ground interior joint k (1..N-1) of a leg is kept: its bone's radius
// (at most 5 % of the reach) plus 0.2 % of the reach.
float jointMargin(const CreatureModel& m, const LegModel& l, size_t k) {
    return std::min(m.radii_m[l.bone_begin + k - 1], 0.05f * l.reach_m) + 0.002f * l.reach_m;
}

// The ray that probes the ground under joint k of a leg: down from `above_m` over the
// joint to `below_m` under it.
world::Ray groundProbe(const ik::ChainView& ch, size_t k, const vec3& up, float above_m,
                       float below_m) {
    world::Ray r;
    r.origin_ws = ch.joints_ws[k] + up * above_m;
    r.direction_ws = -up;
    r.t_max_m = above_m + below_m;
    return r;
}

// The rays that probe the ground under a leg's interior joints (one per joint 1..N-1).
void groundProbes(const ik::ChainView& ch, const vec3& up, float above_m, float below_m,
                  world::Ray* out) {
    const size_t nb = ch.boneCount();
    for (size_t k = 1; k < nb; ++k) out[k - 1] = groundProbe(ch, k, up, above_m, below_m);
}

// Bits 1..N-1: every interior joint of a leg of N bones.
uint32_t interiorJoints(size_t bones) { return ((1u << bones) - 1u) & ~1u; }

// After the ground-aware solve of leg i (`ground`: the tangent plane under each joint,
// w = kNoFloor where none): may the body carry the hip farther from the planted foot? Not
// when a joint pressed against the ground has no room left to rise (kPinRoom), nor when
// the leg is blocked: then the body holds the hip where the last stance solve that kept
// every joint out had it (stagePelvis moves it back), and the leg steps early.
void pinLeg(Creature& c, const LegArrays& L, size_t i, const ik::ChainView& ch,
            const vec4* ground) {
    const LegModel& l = c.model->legs[i];
    // (Only planted legs of the front segment on static ground, of a body not riding a
    // platform: the pelvis holds no other hip.)
    if ((L.flags[i] & (kLegSwing | kLegPlantedMoving)) || l.body_segment != 0 || c.riding) {
        L.flags[i] &= ~(kLegHasClearHip | kLegPinned);
        return;
    }
    if (L.flags[i] & kLegBlocked) {
        // Held where the last clear solve had it (free when there was none this stance).
        L.pin_hip_ws[i] = L.clear_hip_ws[i];
        if (L.flags[i] & kLegHasClearHip)
            L.flags[i] |= kLegPinned;
        else
            L.flags[i] &= ~kLegPinned;
        return;
    }
    const size_t nb = l.bone_count;
    const float near = 0.01f * l.reach_m;
    float span = 0.0f;
    for (size_t k = 1; k < nb; ++k) {
        const vec3 n(ground[k]);
        if (!(ground[k].w > kNoFloor) || glm::dot(ch.joints_ws[k], n) > ground[k].w + near)
            continue;
        span = std::max(span, glm::length(ch.joints_ws[k] - ch.joints_ws[0]) +
                                  glm::length(ch.joints_ws[nb] - ch.joints_ws[k]));
    }
    L.clear_hip_ws[i] = ch.joints_ws[0];
    L.flags[i] |= kLegHasClearHip;
    if (span > kPinRoom * l.reach_m) {
        L.pin_hip_ws[i] = ch.joints_ws[0];
        L.flags[i] |= kLegPinned;
    } else {
        L.flags[i] &= ~kLegPinned;
    }
}

// Probes the ground under the interior joints of leg i (one batch) and pushes the joints
// that are below it back out, three times at most (a pushed joint moves sideways, perhaps
// over a higher surface), every frame the leg is solved (skipping frames lets the
// warm-started solve pull a knee back down unseen). Each joint is kept on the outer side
// of the ground's tangent plane under it, offset by a margin: pushing straight up on a
// boulder's flank let the re-solved joint slide back into the slope. The first round takes
// `first_hits` when given: the probes of the joints in `first_mask` (bit k: joint k), cast
// with the creature's other legs'; a joint left out is clear by its last probe and has no
// floor this round. Returns the end effector's distance to the target afterwards; when
// the leg cleared, `clearance_m` holds how far each joint in `*measured` stands above
// its floor.
float liftLeg(Creature& c, const LegArrays& L, size_t i, const ik::ChainView& ch,
              const vec3& target, const world::GroundQuery& g, float tolerance_m, uint64_t* rays,
              const StageContext& ctx, float* clearance_m, bool* cleared, uint32_t* measured,
              const world::RayHit* first_hits, uint32_t first_mask) {
    const CreatureModel& m = *c.model;
    const LegModel& l = m.legs[i];
    const vec3 up = c.ctrl.up_ws;
    const size_t nb = l.bone_count;
    const float above = probeAbove(l);
    const float below = 0.5f * l.reach_m;
    const bool swinging = (L.flags[i] & kLegSwing) != 0;
    float floor_m[kMaxSegmentsPerLeg + 1];
    vec4 ground[kMaxSegmentsPerLeg + 1];
    world::Ray r[kMaxSegmentsPerLeg];
    world::RayHit h[kMaxSegmentsPerLeg];
    float err = glm::length(ch.joints_ws[nb] - target);
    L.flags[i] &= ~kLegBlocked;
    *cleared = false;
    // The least buried pose probed so far (deepest joint below the ground straight above
    // it): a push can move a joint sideways under higher ground (a crab's coxa pushed
    // along a boulder's flank ended 14 mm deeper), and a leg that stays blocked keeps the
    // best of its rounds, not the last.
    LegPose best;
    float best_depth = std::numeric_limits<float>::infinity(), depth_now = 0.0f;
    auto keepBest = [&] {
        if (!(best_depth < depth_now)) return;
        best.restore(ch);
        err = glm::length(ch.joints_ws[nb] - target);
    };
    for (int round = 0; round <= 3; ++round) {
        const size_t nr = nb - 1;
        const uint32_t probed = round == 0 && first_hits ? first_mask : interiorJoints(nb);
        if (round == 0 && first_hits) {
            // The first round's probes, cast with the creature's other legs' (groundOf).
            std::copy(first_hits, first_hits + nr, h);
        } else {
            groundProbes(ch, up, above, below, r);
            g.raycastBatch(std::span<const world::Ray>(r, nr), std::span<world::RayHit>(h, nr));
            *rays += nr;
        }
        bool lift = false;
        depth_now = 0.0f;
        floor_m[0] = floor_m[nb] = kNoFloor;
        ground[0] = ground[nb] = vec4(up, kNoFloor);
        for (size_t k = 1; k < nb; ++k) {
            const world::RayHit& hk = h[k - 1];
            floor_m[k] = kNoFloor;
            ground[k] = vec4(up, kNoFloor);
            if (!hk.hit || !isFinite(hk.point_ws)) continue;
            const float depth = glm::dot(hk.point_ws - ch.joints_ws[k], up);
            if (depth > 0.0f && underOverhang(g, ch.joints_ws[k], up, depth, rays)) continue;
            depth_now = std::max(depth_now, depth);
            const float margin = jointMargin(m, l, k);
            floor_m[k] = glm::dot(hk.point_ws, up) + margin;
            // The tangent plane, for ground that faces up at all (a ray cast down hits
            // nothing else, but a bad normal must not turn the push sideways).
            vec3 n = isFinite(hk.normal_ws) ? safeNormalize(hk.normal_ws, up) : up;
            if (glm::dot(n, up) < 0.2f) n = up;
            ground[k] = vec4(n, glm::dot(n, hk.point_ws) + margin);
            lift |= glm::dot(ch.joints_ws[k], n) < ground[k].w - tolerance_m;
        }
        if (round == 0 && (probed & 2u)) {
            L.hip_floor_m[i] = floor_m[1];
            if (floor_m[1] > kNoFloor)
                L.flags[i] |= kLegHasHipFloor;
            else
                L.flags[i] &= ~kLegHasHipFloor;
        }
        if (depth_now < best_depth) {
            best_depth = depth_now;
            best.save(ch);
        }
        if (!lift) {
            // Every joint is out: how far each stands above its floor (no floor within
            // the probe: as far as the probe looked below it).
            for (size_t k = 1; k < nb; ++k)
                clearance_m[k] = ground[k].w > kNoFloor
                                     ? glm::dot(ch.joints_ws[k], vec3(ground[k])) - ground[k].w
                                     : below;
            *cleared = true;
            *measured = probed;
            break;
        }
        if (round == 3) {
            // Still under after three pushes: ask for an early step.
            L.flags[i] |= kLegBlocked;
            ctx.count(Rung::kBlocked);
            keepBest();
            break;
        }
        LegPose keep;
        keep.save(ch);
        const auto& keep_j = keep.joints;
        auto restore = [&] { keep.restore(ch); };
        const float limit = std::max(err, 5.0f * tolerance_m);
        const std::span<const vec4> planes_ground(ground, nb + 1);
        // A solve can end on its target with a joint still inside (a bone along the
        // plane's normal turns about its neighbours without leaving the half-space): that
        // is a failure too.
        const float under_tol = std::max(tolerance_m, 0.002f * l.reach_m);
        auto under = [&](std::span<const vec4> pl) {
            for (size_t k = 1; k < nb; ++k)
                if (glm::dot(ch.joints_ws[k], vec3(pl[k])) < pl[k].w - under_tol) return true;
            return false;
        };
        // The first solve on its target, inside or not: taken when no other clears (the
        // planes are only the ground's tangents under where the joints were, and the next
        // round's probe judges it).
        LegPose first;
        float first_e = -1.0f;
        auto note = [&](float e) {
            if (first_e >= 0.0f || e > limit) return;
            first_e = e;
            first.save(ch);
        };
        ctx.count(Rung::kLiftOver);
        // The rung whose pose the chain holds: credited when the round keeps it.
        Rung producer = Rung::kLiftOver;
        float e = liftLegOutside(ch, target, up, planes_ground, tolerance_m, 16);
        bool inside = under(planes_ground);
        note(e);
        if ((e > limit || inside) && nb >= 3) {
            // The joint cannot rise where it is (an ankle out over a higher step than the
            // foot's): stand the last segment up from the foot (straight up, then leaning
            // toward the hip) and lift the rest.
            ctx.count(Rung::kStandShin);
            producer = Rung::kStandShin;
            const vec3 in = safeNormalize(projectOnPlane(keep_j[0] - target, up), vec3(0.0f));
            for (float a : {0.0f, 0.5f, 0.9f}) {
                restore();
                const vec3 dir = safeNormalize(up * std::cos(a) + in * std::sin(a), up);
                e = liftLegOutside(ch, target, up, planes_ground, tolerance_m, 16, &dir);
                inside = under(planes_ground);
                note(e);
                if (e <= limit && !inside) break;
            }
        }
        if (e > limit || inside) {
            // Not over it, then: out of its side (a post, a crate's wall). For each buried
            // joint, the bone coming from the hip side (or from the foot) meets the
            // obstacle's face; keep the joint outside that face.
            vec4 planes[7];
            bool any_side = false;
            for (size_t k = 0; k <= nb; ++k) planes[k] = ground[k];
            for (size_t k = 1; k < nb; ++k) {
                if (glm::dot(keep_j[k], vec3(ground[k])) >= ground[k].w) continue;
                for (const vec3& from : {keep_j[k - 1], keep_j[k + 1]}) {
                    const vec3 d = keep_j[k] - from;
                    const float dl = glm::length(d);
                    if (!(dl > 1e-9f)) continue;
                    world::Ray ray;
                    ray.origin_ws = from;
                    ray.direction_ws = d / dl;
                    ray.t_max_m = dl;
                    const world::RayHit hk = g.raycast(ray);
                    ++*rays;
                    if (!hk.hit || !isFinite(hk.point_ws) || !isFinite(hk.normal_ws)) continue;
                    const vec3 nrm = safeNormalize(hk.normal_ws, up);
                    const float margin = floor_m[k] - glm::dot(h[k - 1].point_ws, up);
                    planes[k] = vec4(nrm, glm::dot(nrm, hk.point_ws) + margin);
                    any_side = true;
                    break;
                }
            }
            if (any_side) {
                ctx.count(Rung::kSidePlanes);
                producer = Rung::kSidePlanes;
                restore();
                const std::span<const vec4> pl(planes, nb + 1);
                e = liftLegOutside(ch, target, up, pl, tolerance_m, 16);
                inside = under(pl);
                note(e);
            }
        }
        if (swinging && inside) {
            // A swinging foot touches nothing: it may rise off its arc until the leg
            // clears the ground (a crab's ankle stayed in a boulder's flank just after
            // lift-off, its shin along the slope's normal).
            // A straight leg cannot bend its knee out at all: the foot comes in toward
            // the hip too (a beetle's arc over a boulder passed 1.03 of its reach).
            ctx.count(Rung::kSwingRise);
            const vec3 hip = keep_j[0];
            for (float rise : {0.1f, 0.2f}) {
                restore();
                vec3 t = target + up * (rise * l.reach_m);
                const float d = glm::length(t - hip), bound = 0.95f * l.reach_m;
                if (d > bound) t = hip + (t - hip) * (bound / d);
                // The foot itself must not end up inside anything: no surface straight
                // above it, nor between where it is and there (a harvestman's foot, pulled
                // in toward a hip below it, went 0.23 m into a boulder's flank).
                world::Ray to[2];
                to[0].origin_ws = keep_j[nb];
                to[0].direction_ws = safeNormalize(t - keep_j[nb], up);
                to[0].t_max_m = glm::length(t - keep_j[nb]) + m.radii_m[l.bone_begin + nb - 1];
                to[1].origin_ws = t + up * above;
                to[1].direction_ws = -up;
                to[1].t_max_m = above;
                world::RayHit hit_to[2];
                g.raycastBatch(std::span<const world::Ray>(to, 2),
                               std::span<world::RayHit>(hit_to, 2));
                *rays += 2;
                if (hit_to[0].hit || hit_to[1].hit) continue;
                if (liftLegOutside(ch, t, up, planes_ground, tolerance_m, 16) <= limit &&
                    !under(planes_ground)) {
                    e = glm::length(ch.joints_ws[nb] - target);
                    inside = false;
                    producer = Rung::kSwingRise;
                    break;
                }
            }
        }
        const bool slack_ok = e > limit && !inside && swinging && e <= kSwingLiftSlack * l.reach_m;
        if ((inside || (e > limit && !slack_ok)) && first_e >= 0.0f) {
            first.restore(ch);
            ctx.count(Rung::kFirstOnTarget);
            producer = Rung::kFirstOnTarget;
            e = first_e;
            inside = false;
        }
        if (e > limit && !inside && swinging && e <= kSwingLiftSlack * l.reach_m) {
            // A swinging foot touches nothing: clearing the ground comes before following
            // the arc exactly (a leg lifting off a flank with its knee in the slope).
            ctx.win(producer);
            err = e;
            continue;
        }
        if (inside) e = std::max(e, 2.0f * limit + tolerance_m);
        if (e > limit) {
            // The floors cannot all be met with the foot on its target (the foot is too
            // far from the hip past an edge, or the hip itself is too low): keep the solved
            // pose rather than drag the foot, and ask for an early step.
            restore();
            keepBest();
            L.flags[i] |= kLegBlocked;
            ctx.count(Rung::kBlocked);
            pinLeg(c, L, i, ch, ground);
            return err;
        }
        ctx.win(producer);
        err = e;
    }
    pinLeg(c, L, i, ch, ground);
    return err;
}

// Which interior joints of leg i need a probe this frame (bit k: joint k)? Every one unless
// the leg was clear at its last lift. Then only those whose own last probe no longer
// vouches for them: a joint may skip its probe while that probe is recent (kMaxProbeAge
// frames) and it has moved since by at most half its clearance then (ground no steeper
// than 45° cannot rise into it), nor by more than the LOD profile's ground_probe_travel of
// the reach: a joint high above flat ground is probed a few times a second, one near the
// ground (or a leg that had to be lifted) every frame. A leg's joints are judged one by
// one: a knee high above the ground keeps its probe while the ankle below it needs a new
// one. The
// clearance is measured straight down only, blind to ground rising beside a joint (a
// harvestman's ankle, high above the floor, walked 23 mm into the wall of the crate beside
// its foot between two probes, and no rung could lift it out from that deep). So near
// relief, a joint is probed again once it has moved by its margin over the ground: a wall
// beside it is met while it is shallow enough to be pushed back out. Near relief means
// within kReliefNear of the reach from the box around where the last plan of any of the
// creature's legs met it (ReliefBox: candidates on forbidden or too steep ground, a shin,
// a knee or an arc that met the ground): the wall a joint walks into is often one that
// another leg's plan met, but a joint across the body from it cannot reach it unprobed.
// A joint that needs a probe but has no surface within the travel cap of it in any
// direction (the ground's broad phase, GroundQuery::boxClear) needs no ray: it is vouched
// for as a probe finding it clear by the cap would vouch.
uint32_t jointsToProbe(const Creature& c, const LegArrays& L, size_t i,
                       std::span<const ReliefBox> relief, const world::GroundQuery& g) {
    const LegModel& l = c.model->legs[i];
    if (!(L.flags[i] & kLegGroundKnown)) return interiorJoints(l.bone_count);
    const float cap = lodProfile(c.lod).ground_probe_travel * l.reach_m;
    const float near = kReliefNear * l.reach_m;
    uint32_t need = 0;
    for (size_t k = 1; k < l.bone_count; ++k) {
        const uint32_t j = l.joint_begin + uint32_t(k);
        const vec3 p = L.joints_ws[j];
        bool in_relief = false;
        for (const ReliefBox& b : relief)
            in_relief |= glm::all(glm::greaterThanEqual(p, b.lo_ws - near)) &&
                         glm::all(glm::lessThanEqual(p, b.hi_ws + near));
        const float travel = in_relief ? jointMargin(*c.model, l, k) : cap;
        const float allowed = std::min(0.5f * L.probe_clear_m[j], travel);
        if (L.probe_age[j] < kMaxProbeAge && glm::length(p - L.probe_ws[j]) <= allowed) continue;
        // No surface within `cap` of the joint in any direction: it is clear by at least
        // that, as a probe would find, and vouched for as by one.
        if (g.boxClear(p - vec3(cap), p + vec3(cap))) {
            L.probe_ws[j] = p;
            L.probe_clear_m[j] = cap;
            L.probe_age[j] = 0;
            continue;
        }
        need |= 1u << k;
    }
    return need;
}

void groundOf(Creature& c, const LegArrays& L, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    const LodProfile& lod = lodProfile(c.lod);
    if (!lod.legs) return;
    uint64_t rays = 0;
    // The first probes of every leg that needs them, in one batch for the creature (its
    // legs' rays are close together: Embree traces them as packets).
    FrameScratch& s = *ctx.scratch;
    s.rays.clear();
    s.first_probe.assign(m.legs.size(), ~0u);
    s.probe_mask.assign(m.legs.size(), 0u);
    size_t probe_rows = 0;
    // Relief near the creature: where the last plans of its legs met it (jointsToProbe).
    s.relief.clear();
    for (size_t i = 0; i < m.legs.size(); ++i)
        if (L.relief[i].lo_ws.x <= L.relief[i].hi_ws.x) s.relief.push_back(L.relief[i]);
    const std::span<const ReliefBox> relief(s.relief);
    for (size_t i = 0; i < m.legs.size() && lod.ground_contact; ++i) {
        if (!(L.flags[i] & kLegSolveDue)) continue;
        const uint32_t need = jointsToProbe(c, L, i, relief, *ctx.ground);
        if (!need) continue;
        const LegModel& l = m.legs[i];
        s.first_probe[i] = uint32_t(probe_rows);
        s.probe_mask[i] = need;
        probe_rows += l.bone_count - 1;
        const ik::ChainView ch = legChain(c, L, i);
        for (size_t k = 1; k < l.bone_count; ++k)
            if (need & (1u << k))
                s.rays.push_back(groundProbe(ch, k, c.ctrl.up_ws, probeAbove(l), 0.5f * l.reach_m));
    }
    s.hits.resize(s.rays.size());
    if (!s.rays.empty()) ctx.ground->raycastBatch(s.rays, s.hits);
    rays += s.rays.size();
    // Each probed leg's hits, one per interior joint: none for the joints not probed.
    s.probe_hits.assign(probe_rows, world::RayHit{});
    for (size_t i = 0, next = 0; i < m.legs.size(); ++i) {
        if (s.first_probe[i] == ~0u) continue;
        for (size_t k = 1; k < m.legs[i].bone_count; ++k)
            if (s.probe_mask[i] & (1u << k))
                s.probe_hits[s.first_probe[i] + k - 1] = s.hits[next++];
    }
    for (size_t i = 0; i < m.legs.size(); ++i) {
        uint32_t& f = L.flags[i];
        const LegModel& l = m.legs[i];
        const ik::ChainView ch = legChain(c, L, i);
        if (f & kLegSolveDue) {
            if (lod.ground_contact && s.first_probe[i] == ~0u) {
                // Clear at the last probe, and no joint has moved far enough since to reach
                // the ground: nothing to probe, nothing to lift, nothing pressed.
                for (size_t k = 1; k < l.bone_count; ++k) ++L.probe_age[l.joint_begin + k];
                f &= ~kLegBlocked;
                vec4 none[kMaxSegmentsPerLeg + 1];
                std::fill_n(none, l.bone_count + 1, vec4(c.ctrl.up_ws, kNoFloor));
                pinLeg(c, L, i, ch, none);
            } else if (lod.ground_contact) {
                const float tol = (f & kLegSwing) ? 10.0f * kIkTolerance : kIkTolerance;
                float clearance[kMaxSegmentsPerLeg + 1];
                bool cleared = false;
                uint32_t measured = 0;
                const float err = liftLeg(c, L, i, ch, L.ik_target_ws[i], *ctx.ground, tol, &rays,
                                          ctx, clearance, &cleared, &measured,
                                          s.probe_hits.data() + s.first_probe[i], s.probe_mask[i]);
                if (err > tol) f &= ~kLegReached;
                if (cleared) {
                    // A joint not measured keeps its last probe, which still vouches for it.
                    for (size_t k = 1; k < l.bone_count; ++k) {
                        const uint32_t j = l.joint_begin + uint32_t(k);
                        if (!(measured & (1u << k))) {
                            ++L.probe_age[j];
                            continue;
                        }
                        L.probe_ws[j] = ch.joints_ws[k];
                        L.probe_clear_m[j] = clearance[k];
                        L.probe_age[j] = 0;
                    }
                    f |= kLegGroundKnown;
                } else {
                    f &= ~kLegGroundKnown;
                }
            }
            if (f & kLegReached)
                f |= kLegIkConverged;
            else
                f &= ~kLegIkConverged;
        }
        // Non-finite joints (never expected) go back to the rest pose.
        bool bad = false;
        for (const vec3& j : ch.joints_ws) bad |= !isFinite(j);
        for (const quat& q : ch.frames_ws) bad |= !isFinite(q);
        if (!bad) continue;
        const BodyTransform& t = L.body[l.body_segment];
        for (size_t k = 0; k <= l.bone_count; ++k)
            ch.joints_ws[k] = bodyPoint(t, m.rest_joints_bs[l.joint_begin + k]);
        for (size_t k = 0; k < l.bone_count; ++k)
            ch.frames_ws[k] = glm::normalize(t.orientation_ws * m.rest_frames_bs[l.bone_begin + k]);
        ctx.count(Rung::kNanRepair);
        ctx.win(Rung::kNanRepair);
        if (ctx.metrics) ++ctx.metrics->nan;
    }
    ctx.countRays(rays);
}

}  // namespace

// Height above a joint from which the ground under it is probed (the penetration metric
// uses the same). unit: meter
float probeAbove(const LegModel& l) {
    return std::max(std::min(0.05f, 2.0f * l.reach_m), 0.5f * l.reach_m);
}

// A joint with a surface `depth_m` straight above it (found by a ray cast down from higher
// up) is either inside solid ground, whose top that surface is, or under an overhang (the
// playground's roller over a robot's foot): then the ray cast up from the joint meets the
// overhang's underside first, below that surface. Only the first is a penetration, and
// only there does lifting the joint out make sense (lifting it onto the roller's top did
// not). One ray.
bool underOverhang(const world::GroundQuery& g, const vec3& joint, const vec3& up, float depth_m,
                   uint64_t* rays) {
    world::Ray ray;
    ray.origin_ws = joint;
    ray.direction_ws = up;
    ray.t_max_m = depth_m;
    ++*rays;
    const world::RayHit h = g.raycast(ray);
    return h.hit && h.distance_m < depth_m - std::max(1e-4f, 0.05f * depth_m);
}

// How deep a joint `depth_m` below the surface straight above it is inside the solid: the
// way out can be shorter sideways (a knee just behind a stair's riser is not as deep as
// the step is high above it). Four rays along the plane perpendicular to up, as far as
// `depth_m`, one batch; returns the shortest way out found.
float depthInside(const world::GroundQuery& g, const vec3& joint, const vec3& up, float depth_m,
                  uint64_t* rays) {
    const vec3 a = anyPerpendicular(up), b = glm::cross(up, a);
    const vec3 dirs[4] = {a, -a, b, -b};
    world::Ray r[4];
    world::RayHit h[4];
    for (int k = 0; k < 4; ++k) {
        r[k].origin_ws = joint;
        r[k].direction_ws = dirs[k];
        r[k].t_max_m = depth_m;
    }
    g.raycastBatch(std::span<const world::Ray>(r, 4), std::span<world::RayHit>(h, 4));
    *rays += 4;
    float d = depth_m;
    for (const world::RayHit& hk : h)
        if (hk.hit && std::isfinite(hk.distance_m)) d = std::min(d, hk.distance_m);
    return d;
}

void stageGroundContact(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) groundOf(t.creatures[k], b.legsOf(k), ctx);
}

}  // namespace tarsus::loco
