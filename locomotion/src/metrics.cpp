#include "tarsus/locomotion/metrics.h"

#include <algorithm>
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
}  // namespace

int MetricsBlock::binOf(uint64_t nm) {
    if (nm < 1) return 0;
    const int b = 1 + int(std::floor(std::log2(double(nm)) * 8.0));
    return std::clamp(b, 0, kBins - 1);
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
    plans_.fetch_add(b.plans, r);
    replans_.fetch_add(b.replans, r);
    plan_rays_.fetch_add(b.plan_rays, r);
}

Metrics MetricsAccumulator::snapshot() const {
    Metrics m;
    m.stance_slide_mm_max = double(slide_max_nm_.load()) * 1e-6;
    const uint64_t n = slide_count_.load();
    m.stance_slide_mm_mean = n ? double(slide_sum_nm_.load()) * 1e-6 / double(n) : 0.0;
    m.penetration_mm_max = double(pen_max_nm_.load()) * 1e-6;
    m.penetration_vertical_mm_max = double(pen_vertical_max_nm_.load()) * 1e-6;
    m.ik_error_mm_max = double(ik_max_nm_.load()) * 1e-6;
    uint64_t total = 0;
    for (const auto& b : ik_bins_) total += b.load();
    if (total > 0) {
        // Smallest bin edge below which at least 99% of the samples lie, capped by the
        // exact maximum (the bins are 9% wide).
        const uint64_t want = (total * 99 + 99) / 100;
        uint64_t acc = 0;
        for (int i = 0; i < MetricsBlock::kBins; ++i) {
            acc += ik_bins_[size_t(i)].load();
            if (acc >= want) {
                m.ik_error_mm_p99 = std::min(MetricsBlock::binUpperNm(i) * 1e-6, m.ik_error_mm_max);
                break;
            }
        }
    }
    m.overextension_count = overext_.load();
    m.footstep_failures = failures_.load();
    m.steps_taken = steps_.load();
    m.distance_m = double(distance_um_.load()) * 1e-6;
    m.nan_count = nan_.load();
    for (size_t k = 0; k < kRecoveryRungs; ++k) m.recovery[k] = recovery_[k].load();
    m.plans = plans_.load();
    m.replans = replans_.load();
    m.plan_rays = plan_rays_.load();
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
    plans_ = replans_ = plan_rays_ = 0;
}

}  // namespace tarsus::loco
