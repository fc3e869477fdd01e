#include "tarsus/core/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace tarsus {
namespace {
std::atomic<int> g_level{int(LogLevel::kWarning)};
std::mutex g_mutex;
const char* levelName(LogLevel l) {
    switch (l) {
        case LogLevel::kDebug: return "debug";
        case LogLevel::kInfo: return "info";
        case LogLevel::kWarning: return "warning";
        case LogLevel::kError: return "error";
        case LogLevel::kOff: return "off";
    }
    return "?";
}
}  // namespace

void setLogLevel(LogLevel level) { g_level.store(int(level)); }
LogLevel logLevel() { return LogLevel(g_level.load()); }

void log(LogLevel level, std::string_view message) {
    if (int(level) < g_level.load() || level == LogLevel::kOff) return;
    std::lock_guard<std::mutex> lock(g_mutex);
    std::fprintf(stderr, "tarsus: %s: %.*s\n", levelName(level), int(message.size()),
                 message.data());
}

}  // namespace tarsus
