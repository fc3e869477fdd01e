#pragma once
// Gait files (assets/gaits/*.json): JSON ⇄ loco::GaitDesc. Keys are the struct's field
// names (docs/file-formats.md); lengths are multiples of the creature's leg span, so a
// gait suits any creature. Loading checks types at their JSON path, then runs
// loco::validateGait; errors are "FILE: path: expected, got".

#include <string>
#include <string_view>

#include "tarsus/core/result.h"
#include "tarsus/scene/json_file.h"
#include "tarsus/locomotion/gait_desc.h"

namespace tarsus::scene {

/// Parses gait JSON text; `label` names the source in messages, and its stem is the
/// name when the file has none.
Result<loco::GaitDesc> parseGait(std::string_view json_text, const std::string& label,
                                 Warnings* warnings = nullptr);
/// Reads and parses a gait file (at most kMaxJsonFileBytes).
Result<loco::GaitDesc> loadGait(const std::string& path, Warnings* warnings = nullptr);

/// The file text of a gait (pretty JSON, final newline).
std::string gaitToJson(const loco::GaitDesc& desc);
/// Saves atomically; refuses (leaving the old file) a gait that would not load again.
Status saveGait(const loco::GaitDesc& desc, const std::string& path);

/// Field-by-field equality (floats compared with ==).
bool sameGait(const loco::GaitDesc& a, const loco::GaitDesc& b);

}  // namespace tarsus::scene
