#pragma once
// Wall-clock timing for profiling scopes and benchmarks.

#include <chrono>
#include <cstdint>

namespace tarsus {

class Stopwatch {
public:
    Stopwatch() : start_(Clock::now()) {}
    void reset() { start_ = Clock::now(); }
    /// unit: nanosecond
    int64_t elapsedNs() const {
        return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start_).count();
    }
    double elapsedMs() const { return double(elapsedNs()) * 1e-6; }
    double elapsedS() const { return double(elapsedNs()) * 1e-9; }

private:
    using Clock = std::chrono::steady_clock;
    Clock::time_point start_;
};

/// Adds the lifetime of the scope to `*accumulator_ns` (if not null).
class ScopedTimer {
public:
    explicit ScopedTimer(int64_t* accumulator_ns) : acc_(accumulator_ns) {}
    ~ScopedTimer() {
        if (acc_) *acc_ += watch_.elapsedNs();
    }
    ScopedTimer(const ScopedTimer&) = delete;
    ScopedTimer& operator=(const ScopedTimer&) = delete;

private:
    int64_t* acc_;
    Stopwatch watch_;
};

}  // namespace tarsus
