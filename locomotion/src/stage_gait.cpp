// Stage 2, the gait manager: tempo and duty factor from the speed (a blended gait change
// advances), the global phase, and per leg: swing progress and touch-down exactly on the
// chosen point, stance time, and whether the leg wants to lift this frame (its phase is
// due, it is near the end of its reach, it is blocked or pinned, or it is out of reach).
// Whether it may lift is the support stage's decision.
//
// It also slows the body when planted legs near the end of their reach, or when swing
// targets would be left behind nearly out of reach at touch-down.

#include <algorithm>
#include <cmath>

#include "frame.h"

namespace tarsus::loco {
namespace {

float settleTempo(const GaitParams& g) { return std::clamp(2.0f, g.tempo_min_hz, g.tempo_max_hz); }

void gaitOf(Creature& c, const LegArrays& L, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    const size_t n = m.legs.size();
    const float dt = ctx.dt_s;
    if (c.gait_blend < 1.0f)
        c.gait_blend =
            std::min(1.0f, c.gait_blend + dt * std::max(c.tempo_hz, c.gait_to.tempo_min_hz));
    c.gait = blendGaitParams(c.gait_from, c.gait_to, smoothstep01(c.gait_blend));
    const GaitParams& g = c.gait;
    const float speed = glm::length(c.ctrl.velocity_ws);
    const float eff_speed = std::max(speed, std::abs(c.ctrl.yaw_rate_radps) * m.turn_radius_m);
    const float top = std::min(m.controller.max_speed_mps, g.stride_m * g.tempo_max_hz);
    // The gait's stand speed is in m/s: scaled down for creatures too small (too slow)
    // to ever exceed it (a 2 mm mite tops out at 5 mm/s), or they never walk.
    const float stand_speed = std::min(g.stand_speed_mps, 0.1f * m.controller.max_speed_mps);
    c.walking =
        eff_speed >= std::max(std::min(1e-4f, 0.01f * m.controller.max_speed_mps), stand_speed) ||
        (glm::length(c.ctrl.desired_velocity_ws) > stand_speed &&
         c.ctrl.mode == DriveMode::kVelocity);
    c.tempo_hz = c.walking ? gaitTempo(g, eff_speed) : settleTempo(g);
    c.swing_tempo_hz = std::max(c.tempo_hz, g.tempo_min_hz);
    c.duty = gaitDutyFactor(g, eff_speed, top);
    if (c.walking) c.phase = wrap01(c.phase + c.tempo_hz * dt);
    if (!lodProfile(c.lod).legs) return;
    const float cycles = c.tempo_hz * dt;
    // Stance time runs at least at the slowest tempo (a standing creature's legs settle).
    const float stance_step = std::max(cycles, g.tempo_min_hz * dt);

    // Legs near the end of their reach slow the body down before they overextend.
    float max_ext = 0.0f;
    for (size_t i = 0; i < n; ++i) {
        if (L.flags[i] & kLegSwing) continue;
        const LegModel& l = m.legs[i];
        max_ext = std::max(max_ext, glm::length(L.planted_ws[i] - hipOf(l, L)) / l.reach_m);
    }
    if (max_ext > 0.85f)
        c.ctrl.speed_scale =
            std::min(c.ctrl.speed_scale, std::clamp((0.97f - max_ext) / 0.12f, 0.1f, 1.0f));
    // So do swing targets the body would leave behind nearly out of reach at touch-down,
    // where the hip will be then (predictSegment: a segment behind the head follows its
    // path, not its velocity): a target was planned for the body's velocity at lift-off,
    // and a body that sped up again after a stop left a crab's foot at 0.98 of its reach,
    // its knee inside the boulder it stepped on. (Only targets behind the hip's path:
    // slowing down takes a target ahead farther away; the swing stage re-plans those.)
    float max_td = 0.0f;
    for (size_t i = 0; i < n; ++i) {
        if (!(L.flags[i] & kLegSwing)) continue;
        const LegModel& l = m.legs[i];
        const vec3 now = hipOf(l, L);
        const vec3 hip = hipAhead(c, L, l, swingTimeLeft(c, L, i));
        if (glm::dot(hip - L.curve[i].target_ws, hip - now) <= 0.0f) continue;
        max_td = std::max(max_td, glm::length(L.curve[i].target_ws - hip) / l.reach_m);
    }
    if (max_td > 0.93f && std::isfinite(max_td))
        c.ctrl.speed_scale =
            std::min(c.ctrl.speed_scale, std::clamp((0.99f - max_td) / 0.06f, 0.1f, 1.0f));

    const float blend = smoothstep01(c.gait_blend);
    for (size_t i = 0; i < n; ++i) {
        uint32_t& f = L.flags[i];
        f &= ~(kLegLiftRequest | kLegHeld | kLegWantsLift | kLegUrgentLift);
        if (f & kLegSwing) {
            L.swing_progress[i] += c.swing_tempo_hz * dt / std::max(1e-3f, L.swing_cycles[i]);
            if (L.swing_progress[i] >= 1.0f) {
                // Touch-down: exactly on the chosen point.
                L.swing_progress[i] = 0.0f;
                L.planted_ws[i] = L.curve[i].target_ws;
                L.planted_geom[i] = L.target_geom[i];
                f &= ~kLegSwing;
                if (f & kLegTargetMoving) {
                    f |= kLegPlantedMoving;
                    L.planted_ls[i] = L.target_ls[i];
                } else {
                    f &= ~kLegPlantedMoving;
                }
                f &= ~kLegTargetMoving;
                L.stance_cycles[i] = 0.0f;
                ++c.steps;
                if (ctx.metrics) ++ctx.metrics->steps;
            }
            continue;
        }
        L.stance_cycles[i] += stance_step;
        const LegModel& l = m.legs[i];
        const float extension = glm::length(L.planted_ws[i] - hipOf(l, L)) / l.reach_m;
        if (L.retry_cycles[i] > 0.0f) {
            L.retry_cycles[i] -= stance_step;
            continue;
        }
        if (extension > 1.0f) {
            // Out of reach (carried off by a moving platform, or pulled away by the body
            // riding one): the foot supports nothing and only drags. It lifts now, with no
            // support check (after the short wait of a failed plan, if one just failed).
            f |= kLegWantsLift | kLegUrgentLift;
            L.swing_cycles[i] = urgentSwingCycles(c.duty);
            continue;
        }
        bool want = false;
        float swing_cycles = 1.0f - c.duty;
        // Blocked, or pinned (a knee on the ground with no room left: the body waits for it).
        const bool stuck = (f & (kLegBlocked | kLegPinned)) != 0;
        if (c.walking) {
            const float offset = blendPhase(L.offset_from[i], L.offset_to[i], blend);
            const float phi = wrap01(c.phase + offset);
            const bool due = phi >= c.duty && L.stance_cycles[i] >= 0.6f * c.duty;
            // (A blocked leg steps without waiting out the stance minimum: one that
            // touched down blocked steps again at once.)
            const bool urgent = (extension > 0.9f || stuck) &&
                                (L.stance_cycles[i] >= 0.25f * c.duty || (f & kLegBlocked));
            want = due || urgent;
            if (due)
                swing_cycles = std::clamp(1.0f - phi, 0.6f * (1.0f - c.duty), 1.0f - c.duty);
            else
                swing_cycles = 0.8f * (1.0f - c.duty);
        } else {
            const vec3 rest = restFoot(l, L.body[l.body_segment], g.feet_spacing);
            const float err = glm::length(projectOnPlane(L.planted_ws[i] - rest, c.ctrl.up_ws));
            // A leg planted out of reach (the body stopped short of where the step was
            // planned for) re-steps at once. (The support stage lets a standing creature
            // settle only a third of its legs at a time.)
            want = (err > 0.12f * m.leg_span_m || extension > 0.9f || stuck) &&
                   (L.stance_cycles[i] >= 0.3f || extension > 0.97f);
            swing_cycles = 1.0f - g.duty_slow;
        }
        if (!want) continue;
        f |= kLegWantsLift;
        L.swing_cycles[i] = std::max(0.05f, swing_cycles);
    }
}

}  // namespace

void stageGait(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) gaitOf(t.creatures[k], b.legsOf(k), ctx);
}

}  // namespace tarsus::loco
