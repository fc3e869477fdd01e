#pragma once
// Saving user files without ever losing them: write a temporary file beside the
// target, flush it, then rename it over the target. A failure at any point leaves
// the old file intact.

#include <string>
#include <string_view>

#include "tarsus/core/result.h"

namespace tarsus {

/// Writes `contents` to `path` atomically. Errors name the path and the cause.
Status writeFileAtomic(const std::string& path, std::string_view contents);

/// Reads a whole file. Errors name the path and the cause. Files larger than
/// `max_bytes` are refused rather than read.
Result<std::string> readFile(const std::string& path, size_t max_bytes = size_t(1) << 30);

}  // namespace tarsus
