#pragma once
// Quality metrics (the fields of tarsus-sim's and tarsus-bench's reports) and per-stage
// timers. Accumulation is thread-safe and order-independent: integer counters and
// fixed-point sums, so metrics do not depend on the number of threads either.

#include <array>
#include <atomic>
#include <cstdint>
#include <span>

namespace tarsus::loco {

/// The rungs of the leg solve's recovery ladder, in the order they are tried after the
/// constrained solve (docs/architecture.md). Metrics::recovery counts how often each ran,
/// Metrics::recovery_wins how often the pose it made is the one the leg kept.
enum class RecoveryRung : uint8_t {
    kFreeFallback,   ///< the unconstrained solve from the warm start
    kColdRestart,    ///< a solve from the rest pose
    kLongStance,     ///< a longer unconstrained solve for a planted foot off its target
    kLiftOver,       ///< joints lifted over the ground's tangent planes
    kStandShin,      ///< the last segment stood up from the foot, the rest lifted
    kSidePlanes,     ///< joints kept out of an obstacle's side faces
    kSwingRise,      ///< a swinging foot raised off its arc until the leg clears
    kFirstOnTarget,  ///< the first on-target solve kept when nothing clears
    kBlocked,        ///< nothing cleared: the least buried pose kept, the leg steps early
    kNanRepair,      ///< a non-finite pose reset to rest
};
inline constexpr size_t kRecoveryRungs = 10;
/// Snake-case name of a rung, as in the reports ("free_fallback", ...).
const char* recoveryRungName(RecoveryRung rung);

/// The `metrics` object of tarsus-sim's report.
struct Metrics {
    double stance_slide_mm_max = 0;   ///< largest distance of a planted foot from its touch-down
                                      ///< point (relative to its platform). unit: mm
    double stance_slide_mm_mean = 0;  ///< mean of that distance over stance leg-frames. unit: mm
    /// Deepest foot or joint inside the ground or an obstacle: how far it is below the
    /// surface straight above it, or the shorter way out sideways where there is one (a
    /// joint 1 mm behind a stair's riser is 1 mm inside, not the step's height). Sampled:
    /// each leg's joints are probed every 16th frame (legs staggered: about 4 Hz at 60 Hz);
    /// coarse creatures are not probed. unit: mm
    double penetration_mm_max = 0;
    /// The same joints' deepest distance below the surface straight above them, whatever
    /// the way out sideways (the older measure; it counts a joint just behind a
    /// vertical face as deep as the face is high above it). unit: mm
    double penetration_vertical_mm_max = 0;
    double ik_error_mm_p99 =
        0;  ///< 99th percentile of foot-to-target distance after the solve. unit: mm
    double ik_error_mm_max = 0;        ///< largest foot-to-target distance. unit: mm
    uint64_t overextension_count = 0;  ///< leg-frames whose target was beyond the leg's reach
    uint64_t footstep_failures = 0;    ///< lift-offs with no valid footprint (foot kept planted)
    uint64_t steps_taken = 0;          ///< completed swings (touch-downs)
    double distance_m = 0;             ///< distance travelled by all creatures' bodies. unit: meter
    uint64_t nan_count = 0;            ///< non-finite values found in poses (repaired)
    uint64_t plans = 0;      ///< footstep plans made (lift-offs, re-plans and relaxed retries)
    uint64_t replans = 0;    ///< of them, swings re-planned in flight
    uint64_t plan_rays = 0;  ///< rays cast by those plans
    /// Lift-offs put off to the next frame by the LOD's plans-per-frame budget.
    uint64_t plans_deferred = 0;
    /// Leg-frames in which each rung of the recovery ladder ran, by RecoveryRung.
    std::array<uint64_t, kRecoveryRungs> recovery{};
    /// Of them, the leg-frames (a ground rung: the rounds of its lift) in which the rung's
    /// own pose was kept: a solve rung's result, closer to the target than what came
    /// before it; a ground rung's pose, when its round keeps it (clear of the ground on
    /// target, or a swinging foot within its slack of the arc; first_on_target's whenever
    /// it is taken; nan_repair's always). `blocked` keeps a pose another rung made, so it
    /// never wins. wins <= runs, rung by rung.
    std::array<uint64_t, kRecoveryRungs> recovery_wins{};

    // Plausibility: what precision alone hides (locomotion/src/plausibility.h). Creatures
    // off screen (legs not solved) are not measured except for their progress.

    /// Joint limits after the final solve of each frame, against the joint constraints the
    /// solver uses, in each bone's parent frame. A joint-frame violates when a part of it
    /// (direction or twist) is more than kLimitToleranceDeg outside its limit.
    /// Leg-frames measured: every solved leg every 4th frame (legs staggered).
    uint64_t joint_limit_leg_frames = 0;
    uint64_t joint_limit_violations = 0;  ///< joint-frames outside a limit, all kinds
    /// Share of leg-frames with a joint outside its limits, [0, 1].
    double joint_limit_violation_share = 0;
    /// Share of leg-frames with a joint more than 2 degrees outside, [0, 1] (the bar: 0).
    double joint_limit_beyond_2deg_share = 0;
    uint64_t joint_limit_beyond_2deg_count = 0;  ///< joint-frames more than 2 degrees outside
    double joint_limit_deg_max = 0;              ///< largest excess, any kind. unit: degree
    /// Per kind: a cone's (or elliptical cone's) direction limit, a twist limit, a hinge's
    /// plane and range. Joint-frames outside, and the largest excess in degrees.
    uint64_t joint_limit_cone_violations = 0;   ///< joint-frames outside a cone
    uint64_t joint_limit_twist_violations = 0;  ///< joint-frames outside a twist range
    uint64_t joint_limit_hinge_violations = 0;  ///< joint-frames off a hinge's plane or range
    double joint_limit_cone_deg_max = 0;        ///< unit: degree
    double joint_limit_twist_deg_max = 0;       ///< unit: degree
    double joint_limit_hinge_deg_max = 0;       ///< unit: degree

    /// Leg-leg contacts within a creature: segments as capsules of their radii; a contact
    /// is two segments of different legs deeper than their rest-pose overlap by more than 1%
    /// of their radii. Sampled: every creature every 8th frame (staggered by id).
    uint64_t leg_contact_creature_frames = 0;  ///< creature-frames sampled
    double leg_contact_share = 0;              ///< share of them with a contact, [0, 1]
    double leg_contact_depth_mm_max = 0;       ///< deepest contact, less rest overlap. unit: mm
    /// Foot-order swaps on the same sampled creature-frames: two legs of one side that are
    /// neighbours along the body at rest, the front foot more than 5% of the pair's mean
    /// reach behind the back foot along the body's forward axis.
    double foot_order_swap_share = 0;   ///< share of creature-frames with a swap, [0, 1]
    double foot_order_swap_mm_max = 0;  ///< largest swap beyond the tolerance. unit: mm

    /// Body kinematics of the front body segment, frame to frame.
    uint64_t body_frames = 0;         ///< creature-frames with a previous frame
    double tilt_rate_degps_p99 = 0;   ///< 99th percentile of the body up's turn rate. unit: deg/s
    double tilt_rate_degps_max = 0;   ///< unit: deg/s
    double vertical_accel_g_p99 = 0;  ///< second difference of the height along up. unit: g
    double vertical_accel_g_max = 0;  ///< unit: g (9.81 m/s²; the bar: 3)
    uint64_t vertical_accel_over_1g = 0;  ///< creature-frames above 1 g
    uint64_t vertical_accel_over_3g = 0;  ///< creature-frames above 3 g
    double height_jump_mm_max = 0;        ///< largest one-frame change of the height. unit: mm

    /// Support: creature-frames (of creatures with 3 legs or more) with fewer than three
    /// feet planted.
    uint64_t support_creature_frames = 0;  ///< creature-frames measured
    double few_planted_share = 0;          ///< share with fewer than 3 planted, [0, 1]

    /// Crowd interpenetration, between creatures, every frame (pairs whose bounding spheres
    /// of body and legs meet). Pair-frames count a pair of creatures once per frame.
    uint64_t body_overlap_pair_frames = 0;  ///< body ellipsoids of two creatures overlapping
    double body_overlap_depth_mm_max = 0;   ///< deepest, as two spheres would. unit: mm
    uint64_t joint_inside_pair_frames = 0;  ///< a joint of one inside the other's body
    uint64_t joints_inside = 0;             ///< joint-frames inside another creature's body
    double joint_inside_depth_mm_max = 0;   ///< radial depth inside the ellipsoid. unit: mm
    /// Feet of two creatures closer than the sum of their last segments' radii.
    uint64_t feet_contact_pair_frames = 0;

    /// Progress of creatures walking to a goal or along a path (a new goal starts a new
    /// task). Made good: how much nearer the target (remaining path) the body got; allowed:
    /// what top speed allows in the time walked, at most the task's starting distance.
    uint64_t goal_tasks = 0;        ///< tasks started
    uint64_t goals_reached = 0;     ///< tasks whose target came within its arrive radius
    double goal_reached_share = 0;  ///< goals_reached / goal_tasks, [0, 1]
    double progress_share = 0;      ///< distance made good / allowed, [-inf, 1]
    /// Creature-time stuck: half-second windows with a target not reached in which the body
    /// moved less than a tenth of what its top speed allows. unit: second
    double stuck_s = 0;
    double stuck_share = 0;  ///< stuck time / time with a target, [0, 1]
};

/// A joint-frame is outside its limit when a part of it is beyond by more than this (float
/// noise of the constrained solve is far below it). unit: degree
inline constexpr double kLimitToleranceDeg = 0.1;

/// One field of Metrics as the reports name it: exactly one of `real` and `count` is set.
struct MetricField {
    const char* name;
    double Metrics::*real;
    uint64_t Metrics::*count;
};
/// Every field of Metrics, in the order tarsus-sim's report and tarsus-bench's JSON list them.
std::span<const MetricField> metricFields();

/// The stages of the frame, in order (docs/architecture.md).
inline constexpr size_t kFrameStageCount = 12;
/// Name of stage `index` of the frame: "controller", "gait", "support", "hazards",
/// "planner", "swing", "pelvis", "legs", "recovery", "ground", "metrics", "debug".
const char* frameStageName(size_t index);

/// Per-stage wall time, summed over worker threads (CPU time), and rays cast. The five
/// named totals group the frame's stages as the demo and the reports show them.
struct StageTimes {
    int64_t controller_ns = 0;  ///< controller. unit: nanosecond
    int64_t gait_ns = 0;        ///< gait and support. unit: nanosecond
    int64_t planner_ns = 0;     ///< hazards, planner requests and swing. unit: nanosecond
    int64_t pelvis_ns = 0;      ///< pelvis. unit: nanosecond
    int64_t ik_ns = 0;          ///< legs, recovery, ground contact, metrics. unit: nanosecond
    uint64_t rays = 0;          ///< rays cast (single, batched and clearance rays)
    int64_t step_ns = 0;        ///< wall time of whole steps. unit: nanosecond
    uint64_t steps = 0;         ///< number of crowd steps covered
    /// Each stage of the frame on its own (frameStageName). unit: nanosecond
    std::array<int64_t, kFrameStageCount> stage_ns{};
    std::array<uint64_t, kFrameStageCount> stage_rays{};  ///< rays cast by each stage
};

/// Plain, single-threaded metrics of one block of creatures within one step; merged
/// into a MetricsAccumulator at the end of the block.
struct MetricsBlock {
    static constexpr int kBins = 256;  ///< log2 bins of the IK error, 8 per octave of nm
    uint64_t slide_max_nm = 0, slide_sum_nm = 0, slide_count = 0;
    uint64_t pen_max_nm = 0, pen_vertical_max_nm = 0, ik_max_nm = 0;
    uint64_t overextension = 0, failures = 0, steps = 0, distance_um = 0, nan = 0;
    uint32_t ik_bins[kBins] = {};
    uint64_t recovery[kRecoveryRungs] = {};
    uint64_t recovery_wins[kRecoveryRungs] = {};
    uint64_t plans = 0, replans = 0, plan_rays = 0, plans_deferred = 0;
    bool any_ik = false;

    /// Plausibility sums (added) and maxima, in integers: counts, micro-degrees,
    /// nanometres, micro-g, microseconds, micrometres.
    enum Sum : int {
        kLimitLegFrames,
        kLimitLegFramesViolating,
        kLimitLegFramesBeyond2,
        kLimitBeyond2,
        kLimitCone,
        kLimitTwist,
        kLimitHinge,
        kContactFrames,
        kContactHit,
        kOrderHit,
        kBodyFrames,
        kAccelFrames,
        kAccelOver1g,
        kAccelOver3g,
        kSupportFrames,
        kFewPlanted,
        kBodyOverlap,
        kJointInsidePairs,
        kJointsInside,
        kFeetContact,
        kTasks,
        kReached,
        kMadeGoodGainUm,
        kMadeGoodLossUm,
        kAllowedUm,
        kStuckUs,
        kActiveUs,
        kSums
    };
    enum Max : int {
        kLimitConeUdeg,
        kLimitTwistUdeg,
        kLimitHingeUdeg,
        kContactNm,
        kOrderNm,
        kTiltMdegps,
        kAccelUg,
        kJumpNm,
        kBodyOverlapNm,
        kJointInsideNm,
        kMaxes
    };
    uint64_t sums[kSums] = {};
    uint64_t maxes[kMaxes] = {};
    uint32_t tilt_bins[kBins] = {};   ///< of the tilt rate in mdeg/s (binOf)
    uint32_t accel_bins[kBins] = {};  ///< of the vertical acceleration in micro-g (binOf)
    bool any_body = false;
    void max(Max k, uint64_t v) { maxes[k] = v > maxes[k] ? v : maxes[k]; }

    void stanceSlide(double mm);
    /// A joint `mm` inside (shortest way out) and `vertical_mm` below the surface above it.
    void penetration(double mm, double vertical_mm);
    void ikError(double mm);
    static int binOf(uint64_t nm);
    /// Upper edge of a bin. unit: nanometre
    static double binUpperNm(int bin);
};

/// Thread-safe accumulator behind Crowd::metrics(): integer counters and fixed-point
/// sums, so the result does not depend on how creatures were split among threads.
class MetricsAccumulator {
public:
    void merge(const MetricsBlock& block);
    Metrics snapshot() const;
    void reset();

private:
    static void atomicMax(std::atomic<uint64_t>& a, uint64_t v);
    std::atomic<uint64_t> slide_max_nm_{0}, slide_sum_nm_{0}, slide_count_{0};
    std::atomic<uint64_t> pen_max_nm_{0}, pen_vertical_max_nm_{0};
    std::atomic<uint64_t> ik_max_nm_{0};
    std::array<std::atomic<uint64_t>, MetricsBlock::kBins> ik_bins_{};
    std::atomic<uint64_t> overext_{0}, failures_{0}, steps_{0}, distance_um_{0}, nan_{0};
    std::array<std::atomic<uint64_t>, kRecoveryRungs> recovery_{};
    std::array<std::atomic<uint64_t>, kRecoveryRungs> recovery_wins_{};
    std::atomic<uint64_t> plans_{0}, replans_{0}, plan_rays_{0}, plans_deferred_{0};
    std::array<std::atomic<uint64_t>, MetricsBlock::kSums> sums_{};
    std::array<std::atomic<uint64_t>, MetricsBlock::kMaxes> maxes_{};
    std::array<std::atomic<uint64_t>, MetricsBlock::kBins> tilt_bins_{}, accel_bins_{};
};

}  // namespace tarsus::loco
