#pragma once
// Minimal leveled logging to stderr. Libraries log warnings (repairs, clamped values);
// programs choose the level.

#include <string_view>

namespace tarsus {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kOff = 4 };

void setLogLevel(LogLevel level);
LogLevel logLevel();
/// Writes "tarsus: <level>: message" to stderr when level >= logLevel(). Thread-safe.
void log(LogLevel level, std::string_view message);

inline void logWarning(std::string_view m) { log(LogLevel::kWarning, m); }
inline void logInfo(std::string_view m) { log(LogLevel::kInfo, m); }

}  // namespace tarsus
