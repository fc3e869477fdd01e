#include "tarsus/locomotion/metrics.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>

namespace tarsus::loco {

const char* recoveryRungName(RecoveryRung rung) {
    switch (rung) {
        case RecoveryRung::kFreeFallback: return "free_fallback";
        case RecoveryRung::kColdRestart: return "cold_restart";
        case RecoveryRung::kLongStance: return "long_stance";
        case RecoveryRung::kLiftOver: return "lift_over";
        case RecoveryRung::kStandShin: return "stand_shin";
        case RecoveryRung::kSidePlanes: return "side_planes";
        case RecoveryRung::kSwingRise: return "swing_rise";
        case RecoveryRung::kFirstOnTarget: return "first_on_target";
        case RecoveryRung::kBlocked: return "blocked";
        case RecoveryRung::kNanRepair: return "nan_repair";
    }
    return "unknown";
}

namespace {
uint64_t toNm(double mm) {
    if (!(mm > 0.0)) return 0;
    return uint64_t(std::min(mm * 1e6, 1e15));
}

using Bins = std::array<std::atomic<uint64_t>, MetricsBlock::kBins>;

// Smallest bin edge below which at least 99% of the samples lie, in the bins' unit, capped
// by the exact maximum (the bins are 9% wide); 0 when empty.
double p99Of(const Bins& bins, double max) {
    uint64_t total = 0;
    for (const auto& b : bins) total += b.load();
    if (total == 0) return 0.0;
    const uint64_t want = (total * 99 + 99) / 100;
    uint64_t acc = 0;
    for (int i = 0; i < MetricsBlock::kBins; ++i) {
        acc += bins[size_t(i)].load();
        if (acc >= want) return std::min(MetricsBlock::binUpperNm(i), max);
    }
    return max;
}

double share(uint64_t part, uint64_t whole) { return whole ? double(part) / double(whole) : 0.0; }
}  // namespace

std::span<const MetricField> metricFields() {
    static const MetricField kFields[] = {
        {"stance_slide_mm_max", &Metrics::stance_slide_mm_max, nullptr},
        {"stance_slide_mm_mean", &Metrics::stance_slide_mm_mean, nullptr},
        {"penetration_mm_max", &Metrics::penetration_mm_max, nullptr},
        {"penetration_vertical_mm_max", &Metrics::penetration_vertical_mm_max, nullptr},
        {"ik_error_mm_p99", &Metrics::ik_error_mm_p99, nullptr},
        {"ik_error_mm_max", &Metrics::ik_error_mm_max, nullptr},
        {"overextension_count", nullptr, &Metrics::overextension_count},
        {"footstep_failures", nullptr, &Metrics::footstep_failures},
        {"steps_taken", nullptr, &Metrics::steps_taken},
        {"distance_m", &Metrics::distance_m, nullptr},
        {"nan_count", nullptr, &Metrics::nan_count},
        {"plans", nullptr, &Metrics::plans},
        {"replans", nullptr, &Metrics::replans},
        {"plan_rays", nullptr, &Metrics::plan_rays},
        {"plans_deferred", nullptr, &Metrics::plans_deferred},
        {"joint_limit_leg_frames", nullptr, &Metrics::joint_limit_leg_frames},
        {"joint_limit_violations", nullptr, &Metrics::joint_limit_violations},
        {"joint_limit_violation_share", &Metrics::joint_limit_violation_share, nullptr},
        {"joint_limit_beyond_2deg_share", &Metrics::joint_limit_beyond_2deg_share, nullptr},
        {"joint_limit_beyond_2deg_count", nullptr, &Metrics::joint_limit_beyond_2deg_count},
        {"joint_limit_deg_max", &Metrics::joint_limit_deg_max, nullptr},
        {"joint_limit_cone_violations", nullptr, &Metrics::joint_limit_cone_violations},
        {"joint_limit_cone_deg_max", &Metrics::joint_limit_cone_deg_max, nullptr},
        {"joint_limit_twist_violations", nullptr, &Metrics::joint_limit_twist_violations},
        {"joint_limit_twist_deg_max", &Metrics::joint_limit_twist_deg_max, nullptr},
        {"joint_limit_hinge_violations", nullptr, &Metrics::joint_limit_hinge_violations},
        {"joint_limit_hinge_deg_max", &Metrics::joint_limit_hinge_deg_max, nullptr},
        {"leg_contact_creature_frames", nullptr, &Metrics::leg_contact_creature_frames},
        {"leg_contact_share", &Metrics::leg_contact_share, nullptr},
        {"leg_contact_depth_mm_max", &Metrics::leg_contact_depth_mm_max, nullptr},
        {"foot_order_swap_share", &Metrics::foot_order_swap_share, nullptr},
        {"foot_order_swap_mm_max", &Metrics::foot_order_swap_mm_max, nullptr},
        {"body_frames", nullptr, &Metrics::body_frames},
        {"tilt_rate_degps_p99", &Metrics::tilt_rate_degps_p99, nullptr},
        {"tilt_rate_degps_max", &Metrics::tilt_rate_degps_max, nullptr},
        {"vertical_accel_g_p99", &Metrics::vertical_accel_g_p99, nullptr},
        {"vertical_accel_g_max", &Metrics::vertical_accel_g_max, nullptr},
        {"vertical_accel_over_1g", nullptr, &Metrics::vertical_accel_over_1g},
        {"vertical_accel_over_3g", nullptr, &Metrics::vertical_accel_over_3g},
        {"height_jump_mm_max", &Metrics::height_jump_mm_max, nullptr},
        {"support_creature_frames", nullptr, &Metrics::support_creature_frames},
        {"few_planted_share", &Metrics::few_planted_share, nullptr},
        {"body_overlap_pair_frames", nullptr, &Metrics::body_overlap_pair_frames},
        {"body_overlap_depth_mm_max", &Metrics::body_overlap_depth_mm_max, nullptr},
        {"joint_inside_pair_frames", nullptr, &Metrics::joint_inside_pair_frames},
        {"joints_inside", nullptr, &Metrics::joints_inside},
        {"joint_inside_depth_mm_max", &Metrics::joint_inside_depth_mm_max, nullptr},
        {"feet_contact_pair_frames", nullptr, &Metrics::feet_contact_pair_frames},
        {"goal_tasks", nullptr, &Metrics::goal_tasks},
        {"goals_reached", nullptr, &Metrics::goals_reached},
        {"goal_reached_share", &Metrics::goal_reached_share, nullptr},
        {"progress_share", &Metrics::progress_share, nullptr},
        {"stuck_s", &Metrics::stuck_s, nullptr},
        {"stuck_share", &Metrics::stuck_share, nullptr},
    };
    return kFields;
}

namespace {

// The bin's definition: 1 + floor(8 log2(nm)), clamped to the bins; 0 below 1 nm.
int binByLog(uint64_t nm) {
    if (nm < 1) return 0;
    const int b = 1 + int(std::floor(std::log2(double(nm)) * 8.0));
    return std::clamp(b, 0, MetricsBlock::kBins - 1);
}

// The smallest value of every bin by that definition, found once with it, so that binOf
// costs a few integer comparisons instead of a logarithm (it runs for every leg's IK error
// every frame). Bin 1 + 8e starts at 2^e exactly (log2 is exact there), so the eight bins
// from it hold every value of that octave, and three comparisons pick one; the edges past
// the last bin never compare below a value.
struct BinEdges {
    uint64_t lo[MetricsBlock::kBins + 8] = {};
    BinEdges() {
        lo[0] = 0;
        lo[1] = 1;
        for (int b = 2; b < MetricsBlock::kBins; ++b) {
            uint64_t x = uint64_t(std::ceil(std::exp2(double(b - 1) / 8.0)));
            while (x > lo[b - 1] && binByLog(x - 1) >= b) --x;
            while (binByLog(x) < b) ++x;
            lo[b] = x;
        }
        for (int b = MetricsBlock::kBins; b < MetricsBlock::kBins + 8; ++b) lo[b] = ~uint64_t(0);
        for (int e = 0; 1 + 8 * e < MetricsBlock::kBins; ++e)
            assert(lo[1 + 8 * e] == uint64_t(1) << e && "bin 1 + 8e must start at 2^e");
    }
};
const BinEdges kEdges;

}  // namespace

int MetricsBlock::binOf(uint64_t nm) {
    if (nm < 1) return 0;
    if (nm >= kEdges.lo[kBins - 1]) return kBins - 1;
    int b = 1 + 8 * (63 - std::countl_zero(nm));
    b += nm >= kEdges.lo[b + 4] ? 4 : 0;
    b += nm >= kEdges.lo[b + 2] ? 2 : 0;
    b += nm >= kEdges.lo[b + 1] ? 1 : 0;
    return b;
}

double MetricsBlock::binUpperNm(int bin) {
    if (bin <= 0) return 1.0;
    return std::exp2(double(bin) / 8.0);
}

void MetricsBlock::stanceSlide(double mm) {
    const uint64_t nm = toNm(mm);
    slide_max_nm = std::max(slide_max_nm, nm);
    slide_sum_nm += nm;
    ++slide_count;
}

void MetricsBlock::penetration(double mm, double vertical_mm) {
    pen_max_nm = std::max(pen_max_nm, toNm(mm));
    pen_vertical_max_nm = std::max(pen_vertical_max_nm, toNm(vertical_mm));
}

void MetricsBlock::ikError(double mm) {
    const uint64_t nm = toNm(mm);
    ik_max_nm = std::max(ik_max_nm, nm);
    ++ik_bins[binOf(nm)];
    any_ik = true;
}

void MetricsAccumulator::atomicMax(std::atomic<uint64_t>& a, uint64_t v) {
    uint64_t cur = a.load(std::memory_order_relaxed);
    while (v > cur && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
    }
}

void MetricsAccumulator::merge(const MetricsBlock& b) {
    constexpr auto r = std::memory_order_relaxed;
    atomicMax(slide_max_nm_, b.slide_max_nm);
    slide_sum_nm_.fetch_add(b.slide_sum_nm, r);
    slide_count_.fetch_add(b.slide_count, r);
    atomicMax(pen_max_nm_, b.pen_max_nm);
    atomicMax(pen_vertical_max_nm_, b.pen_vertical_max_nm);
    atomicMax(ik_max_nm_, b.ik_max_nm);
    if (b.any_ik)
        for (int i = 0; i < MetricsBlock::kBins; ++i)
            if (b.ik_bins[i]) ik_bins_[size_t(i)].fetch_add(b.ik_bins[i], r);
    overext_.fetch_add(b.overextension, r);
    failures_.fetch_add(b.failures, r);
    steps_.fetch_add(b.steps, r);
    distance_um_.fetch_add(b.distance_um, r);
    nan_.fetch_add(b.nan, r);
    for (size_t k = 0; k < kRecoveryRungs; ++k)
        if (b.recovery[k]) recovery_[k].fetch_add(b.recovery[k], r);
    for (size_t k = 0; k < kRecoveryRungs; ++k)
        if (b.recovery_wins[k]) recovery_wins_[k].fetch_add(b.recovery_wins[k], r);
    plans_.fetch_add(b.plans, r);
    replans_.fetch_add(b.replans, r);
    plan_rays_.fetch_add(b.plan_rays, r);
    plans_deferred_.fetch_add(b.plans_deferred, r);
    for (int i = 0; i < MetricsBlock::kSums; ++i)
        if (b.sums[i]) sums_[size_t(i)].fetch_add(b.sums[i], r);
    for (int i = 0; i < MetricsBlock::kMaxes; ++i) atomicMax(maxes_[size_t(i)], b.maxes[i]);
    if (b.any_body)
        for (int i = 0; i < MetricsBlock::kBins; ++i) {
            if (b.tilt_bins[i]) tilt_bins_[size_t(i)].fetch_add(b.tilt_bins[i], r);
            if (b.accel_bins[i]) accel_bins_[size_t(i)].fetch_add(b.accel_bins[i], r);
        }
}

Metrics MetricsAccumulator::snapshot() const {
    Metrics m;
    m.stance_slide_mm_max = double(slide_max_nm_.load()) * 1e-6;
    const uint64_t n = slide_count_.load();
    m.stance_slide_mm_mean = n ? double(slide_sum_nm_.load()) * 1e-6 / double(n) : 0.0;
    m.penetration_mm_max = double(pen_max_nm_.load()) * 1e-6;
    m.penetration_vertical_mm_max = double(pen_vertical_max_nm_.load()) * 1e-6;
    m.ik_error_mm_max = double(ik_max_nm_.load()) * 1e-6;
    m.ik_error_mm_p99 = p99Of(ik_bins_, double(ik_max_nm_.load())) * 1e-6;
    m.overextension_count = overext_.load();
    m.footstep_failures = failures_.load();
    m.steps_taken = steps_.load();
    m.distance_m = double(distance_um_.load()) * 1e-6;
    m.nan_count = nan_.load();
    for (size_t k = 0; k < kRecoveryRungs; ++k) m.recovery[k] = recovery_[k].load();
    for (size_t k = 0; k < kRecoveryRungs; ++k) m.recovery_wins[k] = recovery_wins_[k].load();
    m.plans = plans_.load();
    m.replans = replans_.load();
    m.plan_rays = plan_rays_.load();
    m.plans_deferred = plans_deferred_.load();

    using B = MetricsBlock;
    auto sum = [&](B::Sum k) { return sums_[size_t(k)].load(); };
    auto max = [&](B::Max k) { return double(maxes_[size_t(k)].load()); };
    m.joint_limit_leg_frames = sum(B::kLimitLegFrames);
    m.joint_limit_cone_violations = sum(B::kLimitCone);
    m.joint_limit_twist_violations = sum(B::kLimitTwist);
    m.joint_limit_hinge_violations = sum(B::kLimitHinge);
    m.joint_limit_violations = m.joint_limit_cone_violations + m.joint_limit_twist_violations +
                               m.joint_limit_hinge_violations;
    m.joint_limit_violation_share =
        share(sum(B::kLimitLegFramesViolating), m.joint_limit_leg_frames);
    m.joint_limit_beyond_2deg_share =
        share(sum(B::kLimitLegFramesBeyond2), m.joint_limit_leg_frames);
    m.joint_limit_beyond_2deg_count = sum(B::kLimitBeyond2);
    m.joint_limit_cone_deg_max = max(B::kLimitConeUdeg) * 1e-6;
    m.joint_limit_twist_deg_max = max(B::kLimitTwistUdeg) * 1e-6;
    m.joint_limit_hinge_deg_max = max(B::kLimitHingeUdeg) * 1e-6;
    m.joint_limit_deg_max = std::max(
        {m.joint_limit_cone_deg_max, m.joint_limit_twist_deg_max, m.joint_limit_hinge_deg_max});
    m.leg_contact_creature_frames = sum(B::kContactFrames);
    m.leg_contact_share = share(sum(B::kContactHit), m.leg_contact_creature_frames);
    m.leg_contact_depth_mm_max = max(B::kContactNm) * 1e-6;
    m.foot_order_swap_share = share(sum(B::kOrderHit), m.leg_contact_creature_frames);
    m.foot_order_swap_mm_max = max(B::kOrderNm) * 1e-6;
    m.body_frames = sum(B::kBodyFrames);
    m.tilt_rate_degps_max = max(B::kTiltMdegps) * 1e-3;
    m.tilt_rate_degps_p99 = p99Of(tilt_bins_, max(B::kTiltMdegps)) * 1e-3;
    m.vertical_accel_g_max = max(B::kAccelUg) * 1e-6;
    m.vertical_accel_g_p99 = p99Of(accel_bins_, max(B::kAccelUg)) * 1e-6;
    m.vertical_accel_over_1g = sum(B::kAccelOver1g);
    m.vertical_accel_over_3g = sum(B::kAccelOver3g);
    m.height_jump_mm_max = max(B::kJumpNm) * 1e-6;
    m.support_creature_frames = sum(B::kSupportFrames);
    m.few_planted_share = share(sum(B::kFewPlanted), m.support_creature_frames);
    m.body_overlap_pair_frames = sum(B::kBodyOverlap);
    m.body_overlap_depth_mm_max = max(B::kBodyOverlapNm) * 1e-6;
    m.joint_inside_pair_frames = sum(B::kJointInsidePairs);
    m.joints_inside = sum(B::kJointsInside);
    m.joint_inside_depth_mm_max = max(B::kJointInsideNm) * 1e-6;
    m.feet_contact_pair_frames = sum(B::kFeetContact);
    m.goal_tasks = sum(B::kTasks);
    m.goals_reached = sum(B::kReached);
    m.goal_reached_share = share(m.goals_reached, m.goal_tasks);
    const uint64_t allowed = sum(B::kAllowedUm);
    m.progress_share =
        allowed
            ? (double(sum(B::kMadeGoodGainUm)) - double(sum(B::kMadeGoodLossUm))) / double(allowed)
            : 0.0;
    m.stuck_s = double(sum(B::kStuckUs)) * 1e-6;
    m.stuck_share = share(sum(B::kStuckUs), sum(B::kActiveUs));
    return m;
}

void MetricsAccumulator::reset() {
    slide_max_nm_ = 0;
    slide_sum_nm_ = 0;
    slide_count_ = 0;
    pen_max_nm_ = 0;
    pen_vertical_max_nm_ = 0;
    ik_max_nm_ = 0;
    for (auto& b : ik_bins_) b = 0;
    overext_ = 0;
    failures_ = 0;
    steps_ = 0;
    distance_um_ = 0;
    nan_ = 0;
    for (auto& a : recovery_) a = 0;
    for (auto& a : recovery_wins_) a = 0;
    plans_ = replans_ = plan_rays_ = plans_deferred_ = 0;
    for (auto& v : sums_) v = 0;
    for (auto& v : maxes_) v = 0;
    for (auto& v : tilt_bins_) v = 0;
    for (auto& v : accel_bins_) v = 0;
}

}  // namespace tarsus::loco
