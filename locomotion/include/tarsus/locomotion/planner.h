#pragma once
// FootstepPlanner: at lift-off, chooses where a foot lands and how it gets there
// (Abdul Karim et al. 2013, sections 5-6). A job over plain data: FootstepRequest in,
// FootstepPlan out; every ray goes through world::GroundQuery, and nothing allocates.

#include <cstdint>
#include <limits>
#include <span>

#include "tarsus/core/debug_draw.h"
#include "tarsus/core/math.h"
#include "tarsus/core/rng.h"
#include "tarsus/world/ground_query.h"

namespace tarsus::loco {

/// Effort of one plan (set by the level of detail).
struct PlannerEffort {
    int rings = 3;                 ///< candidate rings around the nominal footprint, >= 0
    int sectors = 8;               ///< candidates per ring, >= 1
    int heights = 3;               ///< swing arc heights tried (1, 1.75, 2.5 × step height), 1..3
    bool detours = true;           ///< also try arcs bent sideways
    bool trajectory_tests = true;  ///< test swing arcs for clearance at all
    int footprints_tested = 4;     ///< best footprints whose trajectories are tested, >= 1
};
PlannerEffort plannerEffortFull();
PlannerEffort plannerEffortReduced();
PlannerEffort plannerEffortCoarse();  ///< nominal footprint and one ray

/// A swing trajectory: a cubic Bézier from start to target, the inner control points
/// lifted along up by lift1/lift2 and shifted by detour (so that the arc can follow a
/// target carried by a moving platform).
struct SwingCurve {
    vec3 start_ws{0.0f};   ///< lift-off point. unit: meter
    vec3 target_ws{0.0f};  ///< touch-down point. unit: meter
    vec3 up_ws{0.0f, 1.0f, 0.0f};
    float lift1_m = 0.0f;  ///< control point height above start. unit: meter
    float lift2_m = 0.0f;  ///< control point height above target. unit: meter
    vec3 detour_ws{0.0f};  ///< sideways shift of both inner control points. unit: meter
    /// Point at curve parameter u in [0, 1]. (Inline: the planner samples every arc it
    /// tries 16 to 23 times.)
    vec3 at(float u) const {
        u = u < 0.0f ? 0.0f : (u > 1.0f ? 1.0f : u);
        const vec3 c1 = start_ws + up_ws * lift1_m + detour_ws;
        const vec3 c2 = target_ws + up_ws * lift2_m + detour_ws;
        const float v = 1.0f - u;
        return start_ws * (v * v * v) + c1 * (3.0f * v * v * u) + c2 * (3.0f * v * u * u) +
               target_ws * (u * u * u);
    }
};

/// Builds the arc for an apex `height_m` above the higher of the two end points.
SwingCurve makeSwingCurve(const vec3& start_ws, const vec3& target_ws, const vec3& up_ws,
                          float height_m, const vec3& detour_ws);

/// Another leg's foot, for the foot-circle and crossing tests.
struct OtherFoot {
    vec3 position_ws{0.0f};  ///< planted foot, or the target of a swinging one. unit: m
    float radius_m = 0.0f;   ///< its foot circle. unit: meter
    /// Its hip at this leg's touch-down (when has_hip): a footprint whose line from this
    /// leg's hip crosses the line from that hip to that foot, seen from above, would
    /// put the two legs through each other and their feet out of order. unit: meter
    vec3 hip_ws{0.0f};
    bool has_hip = false;
};

struct FootstepRequest {
    vec3 up_ws{0.0f, 1.0f, 0.0f};          ///< the creature's up (unit)
    vec3 start_ws{0.0f};                   ///< where the foot is now (lift-off point). unit: m
    vec3 nominal_ws{0.0f};                 ///< nominal footprint (predicted rest stance). unit: m
    vec3 hip_touchdown_ws{0.0f};           ///< predicted hip at touch-down. unit: meter
    vec3 hip_stance_end_ws{0.0f};          ///< predicted hip at the end of the next stance. unit: m
    vec3 body_center_ws{0.0f};             ///< predicted body centre at touch-down. unit: meter
    vec3 body_right_ws{1.0f, 0.0f, 0.0f};  ///< predicted body +x at touch-down (unit)
    float side = 0.0f;     ///< -1 left, +1 right, 0 center: which half the foot stays in
    float reach_m = 0.3f;  ///< leg length. unit: meter
    float max_reach_fraction = 0.92f;  ///< candidates farther than this × reach are rejected
    float min_reach_fraction = 0.12f;  ///< and closer than this × reach
    float span_m = 0.2f;               ///< leg span: scale of rings and costs. unit: meter
    float max_slope_rad = 0.6f;        ///< steepest landing. unit: radian
    float foot_radius_m = 0.02f;       ///< this foot's circle. unit: meter
    float clearance_radius_m = 0.01f;  ///< capsule radius for swing tests. unit: meter
    float step_height_m = 0.05f;       ///< nominal arc apex. unit: meter
    /// Length of the leg's last segment: with trajectory tests, a capsule of this length
    /// from the footprint toward the hip (and up) must be clear, so that the shin does not
    /// land inside an obstacle beside the footprint. 0 disables. unit: meter
    float shin_length_m = 0.0f;
    float shin_radius_m = 0.0f;  ///< radius of that capsule. unit: meter
    /// The last segment's direction from the foot in the rest pose at touch-down (unit;
    /// zero for none). When set, the shin capsule is also tested along it: a spider's
    /// ankle stands outward of its foot, so a foot against a wall's base puts it in the wall.
    vec3 shin_rest_dir_ws{0.0f};
    /// The hip now, at lift-off (used when has_hip_liftoff). An arc that takes the foot
    /// farther than 0.98 of the reach from the hip (moving linearly to its touch-down
    /// point while the foot follows the eased arc) costs more than any other: the leg
    /// would be straight and its knee cut through what the arc clears (a beetle's swing
    /// over a boulder). unit: meter
    vec3 hip_liftoff_ws{0.0f};
    bool has_hip_liftoff = false;  ///< hip_liftoff_ws is known. default false
    /// With trajectory tests, refuse a footprint where the ground between the hip (at
    /// touch-down and at the end of the stance) and the foot rises higher than the leg
    /// can bend its knees over (a nearly straight leg over a boulder's shoulder).
    bool knee_test = true;
    std::span<const OtherFoot> other_feet;  ///< every other leg's foot
    /// Moving geometry (GroundQuery::movingHazards): a footprint a forbidden one would run
    /// over within hazard_horizon_s (the swing and the stance after it) is refused. (Ground
    /// in a walkable platform's path stays allowed: a foot there lifts when it comes, and
    /// refusing it left creatures in a platform's sweep nowhere to step.)
    std::span<const world::MovingHazard> hazards;
    float hazard_horizon_s = 0.0f;  ///< unit: second
    PlannerEffort effort;
    float sector_phase = 0.0f;  ///< rotation of the candidate pattern, in [0, 1) of a sector
};

enum class PlanOutcome : uint8_t {
    kNominal,  ///< a footprint of the first search
    kWidened,  ///< found only by the wider / shorter fallback search
    kFailed,   ///< nothing valid: keep the foot planted and slow the body
};

/// Why candidates were rejected (counts), for debugging and tests.
struct RejectCounts {
    uint16_t gap = 0, forbidden = 0, steep = 0, reach = 0, foot_circle = 0, side = 0,
             trajectory = 0, shin = 0, knee = 0, hazard = 0;
    /// Valid candidates whose leg would cross another's (kept, at a cost above any other
    /// valid candidate's: the step is taken if nothing else is valid).
    uint16_t crossing = 0;
};

struct FootstepPlan {
    PlanOutcome outcome = PlanOutcome::kFailed;
    vec3 footprint_ws{0.0f};                    ///< chosen touch-down point. unit: meter
    vec3 normal_ws{0.0f, 1.0f, 0.0f};           ///< surface normal there
    uint32_t geometry_id = world::kNoGeometry;  ///< geometry the foot lands on
    SwingCurve curve;                           ///< chosen swing trajectory
    float score = 0.0f;                         ///< lower is better
    uint32_t rays = 0;                          ///< rays cast by this plan
    RejectCounts rejected;
    /// The box around where the search met relief: candidates on forbidden or too steep
    /// ground, footprints whose shin or knee met the ground, and the ends and top of arcs
    /// that met it. Empty (lo above hi) when it met none. unit: meter, world
    vec3 relief_lo_ws{std::numeric_limits<float>::infinity()};
    vec3 relief_hi_ws{-std::numeric_limits<float>::infinity()};
    bool metRelief() const { return relief_lo_ws.x <= relief_hi_ws.x; }
};

/// Plans one footstep. With `draw`, emits candidates (green valid, red rejected), the
/// chosen footprint and its trajectory.
FootstepPlan planFootstep(const world::GroundQuery& ground, const FootstepRequest& request,
                          DebugDraw* draw = nullptr);

/// Will one of the moving hazards run over the point p (a foot of `radius_m` standing on
/// the ground there) within horizon_s, or has it already (p inside it)? Hazards far from p
/// for their speed cost nothing; a near one costs one ray from p against its motion and,
/// when that misses, one down onto the hazard's top and one up from p to it. A hazard
/// whose id is `carried_by` (the platform the foot stands on) is skipped, and with
/// `forbidden_only` so is every walkable one (a platform coming in is something to step
/// onto).
bool hazardRunsOver(const world::GroundQuery& ground, std::span<const world::MovingHazard> hazards,
                    const vec3& p_ws, const vec3& up_ws, float radius_m, float horizon_s,
                    uint32_t carried_by, uint32_t* rays, bool forbidden_only = false);

/// Is the remaining part of a swing still valid? Casts one ray at the target (it must
/// still land on walkable ground of the same geometry, within 2 cm) and, when
/// `test_path`, tests the rest of the arc from parameter u for clearance.
bool swingStillValid(const world::GroundQuery& ground, const SwingCurve& curve, float u,
                     uint32_t target_geometry, float clearance_radius_m, float max_slope_rad,
                     bool test_path, uint32_t* rays);

}  // namespace tarsus::loco
