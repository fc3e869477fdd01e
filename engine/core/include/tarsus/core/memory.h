#pragma once
// Process memory as the operating system sees it (for reports and soak checks).

#include <cstdint>

namespace tarsus {

/// Current resident set size of this process in KiB (Linux: /proc/self/statm), or -1
/// where it cannot be read.
int64_t currentRssKb();
/// Peak resident set size of this process so far in KiB (getrusage), or -1.
int64_t peakRssKb();

}  // namespace tarsus
