#pragma once
// Shared vocabulary of the file loaders: warnings, size limits, and path helpers.
// Every loader reports errors in one line, "FILE: json.path: expected what, got what",
// and non-fatal findings (unknown keys, repaired values) as warnings in the same form.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace tarsus::scene {

/// The JSON document type of every file tarsus reads and writes (keys keep their order).
using Json = nlohmann::ordered_json;

/// Pretty JSON: two-space indentation; arrays of scalars, and objects holding only
/// scalars and such arrays, on one line when it fits in 100 columns; final newline.
std::string prettyJson(const Json& j);

/// Non-fatal findings of a load, one line each ("FILE: body.colour: unknown key, ignored").
using Warnings = std::vector<std::string>;

/// Largest creature, gait or scene file accepted. unit: byte
inline constexpr size_t kMaxJsonFileBytes = size_t(16) << 20;
/// Deepest nesting of arrays and objects accepted in a file.
inline constexpr int kMaxJsonDepth = 64;

/// Where a loader's warnings go: appended to `*warnings` when given, otherwise logged
/// through tarsus::logWarning.
void emitWarning(Warnings* warnings, std::string line);

/// The folder holding `file` ("" becomes "."), for resolving relative paths in it.
std::string parentDir(const std::string& file);
/// `path` if absolute, else `base_dir`/`path` (lexically normalised).
std::string resolvePath(const std::string& base_dir, const std::string& path);
/// File name without folder and extension: "assets/creatures/ant.json" → "ant".
std::string fileStem(const std::string& file);

}  // namespace tarsus::scene
