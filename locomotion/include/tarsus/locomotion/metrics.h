#pragma once
// Quality metrics (DESIGN.md "Quality metrics", issue 5's report fields) and per-stage
// timers. Accumulation is thread-safe and order-independent: integer counters and
// fixed-point sums, so metrics do not depend on the number of threads either.

#include <array>
#include <atomic>
#include <cstdint>

namespace tarsus::loco {

/// The rungs of the leg solve's recovery ladder, in the order they are tried after the
/// constrained solve (docs/architecture.md). Metrics::recovery counts how often each ran.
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
    /// each frame the joints of one leg in four are probed (legs staggered), so every joint
    /// of a creature at full or reduced detail is probed every 4th frame; coarse creatures
    /// are not probed. unit: mm
    double penetration_mm_max = 0;
    /// The same joints' deepest distance below the surface straight above them, whatever
    /// the way out sideways (the measure before session 5; it counts a joint just behind a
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
    uint64_t plans = 0;       ///< footstep plans made (lift-offs, re-plans and relaxed retries)
    uint64_t replans = 0;     ///< of them, swings re-planned in flight
    uint64_t plan_rays = 0;   ///< rays cast by those plans
    /// Leg-frames in which each rung of the recovery ladder ran, by RecoveryRung.
    std::array<uint64_t, kRecoveryRungs> recovery{};
};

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
    uint64_t plans = 0, replans = 0, plan_rays = 0;
    bool any_ik = false;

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
    std::atomic<uint64_t> plans_{0}, replans_{0}, plan_rays_{0};
};

}  // namespace tarsus::loco
