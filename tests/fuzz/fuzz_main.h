#pragma once
// The body of every fuzz target: run one oracle of oracles.h on the input and trap (so
// that libFuzzer saves the input as a crash) when it reports a broken promise.

#include <cstdio>
#include <string>

#include "tarsus/core/log.h"

namespace tarsus::fuzz {

inline void quietLogs() {
    static const bool once = (setLogLevel(LogLevel::kOff), true);
    (void)once;
}

inline void trapOn(const std::string& failure) {
    if (failure.empty()) return;
    std::fprintf(stderr, "tarsus fuzz oracle: %s\n", failure.c_str());
    __builtin_trap();
}

}  // namespace tarsus::fuzz
