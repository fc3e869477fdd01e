#pragma once
// Private helpers of the loaders: a JSON parser front end that knows the path of every
// value (through nlohmann's SAX interface, so that even a syntax error or a number
// overflow is reported at its JSON path), typed field readers whose errors carry that
// path, and a writer that keeps short arrays of numbers on one line.
//
// Field readers throw FieldError, which never leaves the scene library: every public load
// function catches it and returns Error{"FILE: " + message}.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tarsus/core/math.h"
#include "tarsus/core/result.h"
#include "tarsus/scene/json_file.h"

namespace tarsus::scene::detail {

using Json = scene::Json;

/// A bad value at a JSON path. message: "path: expected what, got what".
struct FieldError {
    std::string message;
};

[[noreturn]] void fail(const std::string& path, const std::string& what);

/// Parses text; errors are "LABEL: path: what" (label is the file name).
Result<Json> parseJson(std::string_view text, const std::string& label);
/// readFile (bounded by kMaxJsonFileBytes) then parseJson; an empty file is an error.
Result<Json> readJsonFile(const std::string& path);

/// A short description of a JSON value for messages: `string "NaN"`, `array`, `-2`.
std::string describe(const Json& v);
/// Shortest text that reads back as the same float.
std::string formatNumber(double v);

/// True when `s` holds a control character (U+0000 to U+001F): such text would break a
/// one-line message, so keys are shown escaped and string values are refused.
bool hasControlCharacter(const std::string& s);
/// Fails "path: must not contain control characters, got string ..." when it does.
void requireNoControlCharacter(const std::string& s, const std::string& path, const Json& v);

/// "a.b" from "a" and "b"; "b" when the prefix is empty. A key with a control character
/// is written as a JSON string ("a.\"x\\ny\"") so that the path stays on one line.
std::string joinPath(const std::string& prefix, const std::string& key);
/// "a[3]".
std::string indexPath(const std::string& prefix, size_t index);

/// Reads the members of one JSON object; remembers which keys were read so that
/// finish() can warn about the others (typos must not pass silently).
class ObjectReader {
public:
    ObjectReader(const Json& value, std::string path, const std::string& file, Warnings* warnings);

    const std::string& path() const { return path_; }
    std::string childPath(const char* key) const { return joinPath(path_, key); }
    bool has(const char* key) const;
    /// The member, or nullptr when absent; marks it as read.
    const Json* find(const char* key);
    /// The member; fails "key: required field missing" when absent.
    const Json& require(const char* key);

    /// A finite number (fits a float). Optional form: `fallback` when absent.
    float number(const char* key);
    float number(const char* key, float fallback);
    /// An angle given in degrees in the file, returned in radians.
    float degrees(const char* key);
    float degrees(const char* key, float fallback_rad);
    /// Numbers with a range check; the message names the bound ("must be > 0, got -2").
    float positive(const char* key);
    float positive(const char* key, float fallback);
    float nonNegative(const char* key, float fallback);
    /// An integer in [lo, hi].
    int64_t integer(const char* key, int64_t lo, int64_t hi);
    int64_t integer(const char* key, int64_t lo, int64_t hi, int64_t fallback);
    bool boolean(const char* key, bool fallback);
    std::string string(const char* key);
    std::string string(const char* key, const std::string& fallback);
    /// An array of 3 finite numbers.
    vec3 vector3(const char* key);
    vec3 vector3(const char* key, const vec3& fallback);
    /// A non-zero direction; normalised when it is not unit length already (warned).
    vec3 direction(const char* key, const vec3& fallback);
    /// An array of 2 finite numbers.
    vec2 vector2(const char* key);
    vec2 vector2(const char* key, const vec2& fallback);
    /// A member that must be an array (any length when min_size is 0).
    const Json& array(const char* key, size_t min_size = 0);

    /// Warns about every member that was never read.
    void finish();

private:
    const Json& value_;
    std::string path_;
    const std::string& file_;
    Warnings* warnings_;
    std::vector<std::string> read_;
};

/// Element readers for values that are not object members.
float numberAt(const Json& v, const std::string& path);
vec3 vector3At(const Json& v, const std::string& path);
vec2 vector2At(const Json& v, const std::string& path);

/// A float as the JSON number that reads back to exactly it: the shortest decimal d
/// with float(d * scale) == value (scale = 1 for plain values, pi/180 for degrees).
Json encodeNumber(float value, double scale = 1.0);
Json encodeDegrees(float radians);
Json encodeVec3(const vec3& v);
Json encodeVec2(const vec2& v);
/// Degrees → radians as the loaders do it (exactly inverted by encodeDegrees).
float radiansFromDegrees(double degrees);

}  // namespace tarsus::scene::detail
