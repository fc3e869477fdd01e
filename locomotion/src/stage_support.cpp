// Stage 3, support: which of the legs that want to lift may lift now. At least a tripod
// stays down for 6 legs or more, and the centre of mass must stay inside the support
// polygon of the remaining planted feet unless it is not inside it now either (then no
// order of lift-offs would be safer). A standing creature settles at most a third of its
// legs at a time. A leg held down slows the body, or stops it when a blocked or pinned
// leg waits for another to land first.
//
// Two legs skip the polygon test: a blocked one (its knee held against the ground it
// cannot clear) and one held down for kMaxHeldCycles already. A knee driven into a
// boulder, or a creature stalled for good, is worse than a moment of dynamic balance, and
// the tripod rule still holds. (An ant up a ramp kept its last rear foot at the bottom
// for 3 cycles: lifting it would have left the centre of mass outside the other five, and
// that foot held the body back.)

#include <algorithm>

#include "frame.h"

namespace tarsus::loco {
namespace {

// Gait cycles after which a leg held down for static support lifts anyway.
constexpr float kMaxHeldCycles = 1.5f;

void supportOf(Creature& c, const LegArrays& L, const StageContext& ctx) {
    const CreatureModel& m = *c.model;
    const size_t n = m.legs.size();
    if (!lodProfile(c.lod).legs) return;
    FrameScratch& s = *ctx.scratch;
    const PlaneBasis basis(c.ctrl.up_ws);
    vec2 com(0.0f);
    for (uint32_t k = 0; k < m.segment_count; ++k) com += basis(L.body[k].position_ws);
    com /= float(m.segment_count);
    int stance = 0, swinging = 0;
    for (size_t i = 0; i < n; ++i) (L.flags[i] & kLegSwing) ? ++swinging : ++stance;
    // Is the centre of mass over the planted feet now, and without leg `skip`?
    auto supportedWithout = [&](size_t skip, bool* supported_now) {
        s.all2.clear();
        s.feet2.clear();
        for (size_t j = 0; j < n; ++j) {
            if (L.flags[j] & (kLegSwing | kLegLiftRequest)) continue;
            const vec2 p = basis(L.planted_ws[j]);
            s.all2.push_back(p);
            if (j != skip) s.feet2.push_back(p);
        }
        *supported_now = staticallySupported(s.all2, com, 0.0f);
        return staticallySupported(s.feet2, com, 0.0f);
    };
    const int max_settle = std::max(1, int(n) / 3);
    for (size_t i = 0; i < n; ++i) {
        uint32_t& f = L.flags[i];
        if (!(f & kLegWantsLift)) continue;
        if (!(f & kLegUrgentLift)) {
            if (!c.walking && swinging >= max_settle) continue;
            bool allowed = !(n >= 6 && stance - 1 < 3);
            if (allowed && n >= 3 && !(f & kLegBlocked) && L.stance_cycles[i] < kMaxHeldCycles) {
                bool now = false;
                const bool after = supportedWithout(i, &now);
                if (now && !after) allowed = false;
            }
            if (!allowed) {
                f |= kLegHeld;
                // A held leg whose knee is already against the ground (blocked or pinned)
                // stops the body while another leg is in the air to take over; otherwise
                // it creeps.
                const LegModel& l = m.legs[i];
                const float extension = glm::length(L.planted_ws[i] - hipOf(l, L)) / l.reach_m;
                const bool stuck = (f & (kLegBlocked | kLegPinned)) != 0;
                c.ctrl.speed_scale = stuck && swinging > 0 ? 0.0f
                                     : extension > 0.93f
                                         ? 0.1f
                                         : std::max(0.3f, c.ctrl.speed_scale - 3.0f * ctx.dt_s);
                continue;
            }
        }
        f |= kLegLiftRequest;
        --stance;
        ++swinging;
    }
}

}  // namespace

void stageSupport(const Block& b, const StageContext& ctx) {
    CrowdTables& t = *b.tables;
    for (uint32_t k = b.begin; k < b.end; ++k) supportOf(t.creatures[k], b.legsOf(k), ctx);
}

}  // namespace tarsus::loco
