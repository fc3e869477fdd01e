// Parsing goes through nlohmann's SAX interface rather than json::parse so that the
// handler knows the JSON path of the value being read when anything goes wrong: a
// syntax error, a number too large for a double (1e999), a duplicate key or nesting
// deeper than kMaxJsonDepth are all reported as "FILE: legs[3].hip: ..." with the
// line and column. The DOM it builds is an ordered_json, so warnings about unknown
// keys come in file order.

#include "json_reader.h"

#include <algorithm>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "tarsus/core/atomic_file.h"
#include "tarsus/core/log.h"

namespace tarsus::scene {

void emitWarning(Warnings* warnings, std::string line) {
    if (warnings) {
        warnings->push_back(std::move(line));
    } else {
        logWarning(line);
    }
}

std::string parentDir(const std::string& file) {
    const std::filesystem::path p = std::filesystem::path(file).parent_path();
    return p.empty() ? std::string(".") : p.string();
}

std::string resolvePath(const std::string& base_dir, const std::string& path) {
    const std::filesystem::path p(path);
    if (p.is_absolute() || base_dir.empty()) return p.lexically_normal().string();
    return (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

std::string fileStem(const std::string& file) {
    return std::filesystem::path(file).stem().string();
}

}  // namespace tarsus::scene

namespace tarsus::scene::detail {

void fail(const std::string& path, const std::string& what) {
    throw FieldError{path.empty() ? what : path + ": " + what};
}

bool hasControlCharacter(const std::string& s) {
    return std::any_of(s.begin(), s.end(),
                       [](char c) { return static_cast<unsigned char>(c) < 0x20; });
}

std::string joinPath(const std::string& prefix, const std::string& key) {
    // A key holding "\r" or "\n" once split a message over two lines (a fuzzer finding).
    const std::string shown = hasControlCharacter(key)
                                  ? Json(key).dump(-1, ' ', false, Json::error_handler_t::replace)
                                  : key;
    return prefix.empty() ? shown : prefix + "." + shown;
}

std::string indexPath(const std::string& prefix, size_t index) {
    return prefix + "[" + std::to_string(index) + "]";
}

std::string formatNumber(double v) {
    char buf[64];
    const float f = float(v);
    const bool is_float = std::isfinite(v) && std::fabs(v) <= double(FLT_MAX) && double(f) == v;
    const auto r = is_float ? std::to_chars(buf, buf + sizeof buf, f)
                            : std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string describe(const Json& v) {
    switch (v.type()) {
        case Json::value_t::null: return "null";
        case Json::value_t::boolean: return v.get<bool>() ? "true" : "false";
        case Json::value_t::string: {
            std::string s = v.get<std::string>();
            if (s.size() > 40) s = s.substr(0, 40) + "...";
            return "string " + Json(s).dump(-1, ' ', false, Json::error_handler_t::replace);
        }
        case Json::value_t::number_integer: return std::to_string(v.get<int64_t>());
        case Json::value_t::number_unsigned: return std::to_string(v.get<uint64_t>());
        case Json::value_t::number_float: return formatNumber(v.get<double>());
        case Json::value_t::array: return "an array of " + std::to_string(v.size());
        case Json::value_t::object: return "an object";
        default: return v.type_name();
    }
}

void requireNoControlCharacter(const std::string& s, const std::string& path, const Json& v) {
    // Names and paths are echoed in messages; a newline in one would split the message.
    if (hasControlCharacter(s))
        fail(path, "must not contain control characters (tab, newline...), got " + describe(v));
}

namespace {

// Builds the DOM and tracks the path of the value being parsed.
class PathSax final : public nlohmann::json_sax<Json> {
public:
    explicit PathSax(std::string_view text) : text_(text) {}

    bool null() override { return add(Json(nullptr)); }
    bool boolean(bool v) override { return add(Json(v)); }
    bool number_integer(number_integer_t v) override { return add(Json(v)); }
    bool number_unsigned(number_unsigned_t v) override { return add(Json(v)); }
    bool number_float(number_float_t v, const string_t&) override { return add(Json(v)); }
    bool string(string_t& v) override { return add(Json(std::move(v))); }
    bool binary(binary_t& v) override { return add(Json::binary(std::move(v))); }
    bool start_object(std::size_t) override { return open(Json::object()); }
    bool start_array(std::size_t) override { return open(Json::array()); }
    bool end_object() override { return close(); }
    bool end_array() override { return close(); }
    bool key(string_t& k) override {
        Level& top = levels_.back();
        if (top.container->contains(k)) {
            error_ = joinPath(pathNow(), k) + ": duplicate key (each key may appear once)";
            return false;
        }
        top.key = k;
        return true;
    }
    bool parse_error(std::size_t position, const std::string& last_token,
                     const nlohmann::detail::exception& ex) override {
        std::string msg = ex.what();
        if (const size_t p = msg.find("] "); msg.rfind("[json.exception.", 0) == 0 && p != msg.npos)
            msg = msg.substr(p + 2);
        if (msg.rfind("parse error", 0) == 0) {
            if (const size_t p = msg.find(": "); p != msg.npos) msg = msg.substr(p + 2);
        }
        const std::string path = pathNow();
        const std::string prefix = path.empty() ? "" : path + ": ";
        if (ex.id == 406) {  // number overflow: 1e999 and friends
            error_ = prefix + "must be a finite number, got " + last_token + where(position);
        } else {
            error_ = prefix + "invalid JSON" + where(position) + ": " + msg;
        }
        return false;
    }

    Json root;
    std::string error_;

private:
    struct Level {
        Json* container;
        std::string key;
    };

    std::string where(size_t position) const {
        position = std::min(position, text_.size());
        size_t line = 1, col = 1;
        for (size_t i = 0; i < position; ++i) {
            if (text_[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        // nlohmann reports the position after the offending character.
        if (col > 1) --col;
        return " (line " + std::to_string(line) + ", column " + std::to_string(col) + ")";
    }

    std::string pathNow() const {
        std::string path;
        for (size_t i = 0; i < levels_.size(); ++i) {
            const Level& l = levels_[i];
            if (l.container->is_object()) {
                if (!l.key.empty() || i + 1 < levels_.size()) path = joinPath(path, l.key);
            } else {
                const size_t n = l.container->size();
                path = indexPath(path, i + 1 < levels_.size() ? n - 1 : n);
            }
        }
        return path;
    }

    Json* place(Json v) {
        if (levels_.empty()) {
            root = std::move(v);
            return &root;
        }
        Level& top = levels_.back();
        if (top.container->is_array()) {
            top.container->push_back(std::move(v));
            return &top.container->back();
        }
        Json& slot = (*top.container)[top.key];
        slot = std::move(v);
        return &slot;
    }
    bool add(Json v) {
        place(std::move(v));
        if (!levels_.empty() && levels_.back().container->is_object()) levels_.back().key.clear();
        return true;
    }
    bool open(Json v) {
        if (int(levels_.size()) >= kMaxJsonDepth) {
            error_ = pathNow() + (levels_.empty() ? "" : ": ") + "nested deeper than " +
                     std::to_string(kMaxJsonDepth) + " levels";
            return false;
        }
        Json* c = place(std::move(v));
        levels_.push_back({c, {}});
        return true;
    }
    bool close() {
        levels_.pop_back();
        if (!levels_.empty() && levels_.back().container->is_object()) levels_.back().key.clear();
        return true;
    }

    std::string_view text_;
    std::vector<Level> levels_;
};

}  // namespace

Result<Json> parseJson(std::string_view text, const std::string& label) {
    const bool blank = std::all_of(text.begin(), text.end(), [](char c) {
        return c == ' ' || c == '\t' || c == '\n' || c == '\r';
    });
    if (blank) return Error{label + ": expected a JSON object, got an empty file"};
    PathSax sax(text);
    bool ok = false;
    try {
        ok = Json::sax_parse(text, &sax, nlohmann::detail::input_format_t::json, true);
    } catch (const std::exception& e) {  // the SAX handler returns false; this is a backstop
        return Error{label + ": invalid JSON: " + e.what()};
    }
    if (!ok) {
        const std::string& e = sax.error_.empty() ? std::string("invalid JSON") : sax.error_;
        return Error{label + ": " + e};
    }
    return std::move(sax.root);
}

Result<Json> readJsonFile(const std::string& path) {
    auto text = readFile(path, kMaxJsonFileBytes);
    if (!text.ok()) return Error{text.error()};
    return parseJson(*text, path);
}

// ---- field readers ---------------------------------------------------------------

float numberAt(const Json& v, const std::string& path) {
    if (!v.is_number()) fail(path, "must be a number, got " + describe(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, "must be a finite number, got " + formatNumber(d));
    if (std::fabs(d) > double(FLT_MAX))
        fail(path, "must fit a 32-bit float (|x| < 3.4e38), got " + formatNumber(d));
    return float(d);
}

vec3 vector3At(const Json& v, const std::string& path) {
    if (!v.is_array() || v.size() != 3)
        fail(path, "must be an array of 3 numbers [x, y, z], got " + describe(v));
    return vec3(numberAt(v[0], indexPath(path, 0)), numberAt(v[1], indexPath(path, 1)),
                numberAt(v[2], indexPath(path, 2)));
}

vec2 vector2At(const Json& v, const std::string& path) {
    if (!v.is_array() || v.size() != 2)
        fail(path, "must be an array of 2 numbers, got " + describe(v));
    return vec2(numberAt(v[0], indexPath(path, 0)), numberAt(v[1], indexPath(path, 1)));
}

float radiansFromDegrees(double degrees) {
    return float(degrees * (3.14159265358979323846 / 180.0));
}

ObjectReader::ObjectReader(const Json& value, std::string path, const std::string& file,
                           Warnings* warnings)
    : value_(value), path_(std::move(path)), file_(file), warnings_(warnings) {
    if (!value_.is_object()) fail(path_, "must be an object, got " + describe(value_));
}

bool ObjectReader::has(const char* key) const { return value_.contains(key); }

const Json* ObjectReader::find(const char* key) {
    auto it = value_.find(key);
    if (it == value_.end()) return nullptr;
    read_.emplace_back(key);
    return &*it;
}

const Json& ObjectReader::require(const char* key) {
    const Json* v = find(key);
    if (!v) fail(childPath(key), "required field missing");
    return *v;
}

float ObjectReader::number(const char* key) { return numberAt(require(key), childPath(key)); }

float ObjectReader::number(const char* key, float fallback) {
    const Json* v = find(key);
    return v ? numberAt(*v, childPath(key)) : fallback;
}

float ObjectReader::degrees(const char* key) {
    const Json& v = require(key);
    numberAt(v, childPath(key));
    return radiansFromDegrees(v.get<double>());
}

float ObjectReader::degrees(const char* key, float fallback_rad) {
    return has(key) ? degrees(key) : fallback_rad;
}

float ObjectReader::positive(const char* key) {
    const float x = number(key);
    if (!(x > 0.0f)) fail(childPath(key), "must be > 0, got " + formatNumber(x));
    return x;
}

float ObjectReader::positive(const char* key, float fallback) {
    return has(key) ? positive(key) : fallback;
}

float ObjectReader::nonNegative(const char* key, float fallback) {
    const float x = number(key, fallback);
    if (!(x >= 0.0f)) fail(childPath(key), "must be >= 0, got " + formatNumber(x));
    return x;
}

int64_t ObjectReader::integer(const char* key, int64_t lo, int64_t hi) {
    const Json& v = require(key);
    const std::string p = childPath(key);
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!v.is_number()) fail(p, "must be an integer in " + range + ", got " + describe(v));
    const double d = v.get<double>();
    if (!(d >= double(lo) && d <= double(hi)) || std::floor(d) != d)
        fail(p, "must be an integer in " + range + ", got " + describe(v));
    return v.is_number_float() ? int64_t(d) : v.get<int64_t>();
}

int64_t ObjectReader::integer(const char* key, int64_t lo, int64_t hi, int64_t fallback) {
    return has(key) ? integer(key, lo, hi) : fallback;
}

bool ObjectReader::boolean(const char* key, bool fallback) {
    const Json* v = find(key);
    if (!v) return fallback;
    if (!v->is_boolean()) fail(childPath(key), "must be true or false, got " + describe(*v));
    return v->get<bool>();
}

std::string ObjectReader::string(const char* key) {
    const Json& v = require(key);
    if (!v.is_string()) fail(childPath(key), "must be a string, got " + describe(v));
    const std::string& text = v.get_ref<const std::string&>();
    requireNoControlCharacter(text, childPath(key), v);
    return text;
}

std::string ObjectReader::string(const char* key, const std::string& fallback) {
    return has(key) ? string(key) : fallback;
}

vec3 ObjectReader::vector3(const char* key) { return vector3At(require(key), childPath(key)); }

vec3 ObjectReader::vector3(const char* key, const vec3& fallback) {
    return has(key) ? vector3(key) : fallback;
}

vec3 ObjectReader::direction(const char* key, const vec3& fallback) {
    if (!has(key)) return fallback;
    const vec3 v = vector3(key);
    const double len = std::sqrt(double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z);
    if (!(len > 1e-6))
        fail(childPath(key), "must be a non-zero direction, got [" + formatNumber(v.x) + ", " +
                                 formatNumber(v.y) + ", " + formatNumber(v.z) + "]");
    if (std::fabs(len - 1.0) <= 1e-5) return v;
    emitWarning(warnings_, file_ + ": " + childPath(key) + ": not unit length (" +
                               formatNumber(len) + "), normalised");
    return v / float(len);
}

vec2 ObjectReader::vector2(const char* key) { return vector2At(require(key), childPath(key)); }

vec2 ObjectReader::vector2(const char* key, const vec2& fallback) {
    return has(key) ? vector2(key) : fallback;
}

const Json& ObjectReader::array(const char* key, size_t min_size) {
    const Json& v = require(key);
    if (!v.is_array()) fail(childPath(key), "must be an array, got " + describe(v));
    if (v.size() < min_size)
        fail(childPath(key), "must have at least " + std::to_string(min_size) + " element" +
                                 (min_size == 1 ? "" : "s") + ", got " + std::to_string(v.size()));
    return v;
}

void ObjectReader::finish() {
    for (auto it = value_.begin(); it != value_.end(); ++it) {
        if (std::find(read_.begin(), read_.end(), it.key()) == read_.end())
            emitWarning(warnings_,
                        file_ + ": " + childPath(it.key().c_str()) + ": unknown key, ignored");
    }
}

// ---- writing -------------------------------------------------------------------------

namespace {
// Whole numbers are written without a fraction ("35", not "35.0"): files stay as people
// write them. -0 stays a float so that its sign survives.
Json numberJson(double d) {
    if (std::fabs(d) < 9.0e15 && std::floor(d) == d && !(d == 0.0 && std::signbit(d)))
        return Json(int64_t(d));
    return Json(d);
}
}  // namespace

Json encodeNumber(float value, double scale) {
    if (!std::isfinite(value)) return Json(nullptr);  // refused when the text is re-read
    if (scale == 1.0) {
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, value);
        double d = 0.0;
        std::from_chars(buf, r.ptr, d);
        if (float(d) == value) return numberJson(d);
        return numberJson(double(value));
    }
    const double candidate = double(value) / scale;
    char buf[40];
    for (int digits = 1; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, candidate);
        const double d = std::strtod(buf, nullptr);
        if (float(d * scale) == value) return numberJson(d);
    }
    // Not reached for finite floats in practice; search the neighbours to stay exact.
    double up = candidate, down = candidate;
    for (int i = 0; i < 64; ++i) {
        up = std::nextafter(up, HUGE_VAL);
        down = std::nextafter(down, -HUGE_VAL);
        if (float(up * scale) == value) return numberJson(up);
        if (float(down * scale) == value) return numberJson(down);
    }
    return numberJson(candidate);
}

Json encodeDegrees(float radians) { return encodeNumber(radians, 3.14159265358979323846 / 180.0); }

Json encodeVec3(const vec3& v) {
    return Json::array({encodeNumber(v.x), encodeNumber(v.y), encodeNumber(v.z)});
}

Json encodeVec2(const vec2& v) { return Json::array({encodeNumber(v.x), encodeNumber(v.y)}); }

namespace {

bool isScalar(const Json& j) { return !j.is_object() && !j.is_array(); }
bool isFlat(const Json& j) {  // a scalar or an array of scalars
    return isScalar(j) || (j.is_array() && std::all_of(j.begin(), j.end(), isScalar));
}

std::string dumpScalar(const Json& j) {
    return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// The one-line form of flat values and of objects of flat values ("" when not flat).
std::string inlineForm(const Json& j) {
    if (isScalar(j)) return dumpScalar(j);
    std::string line;
    if (j.is_array()) {
        if (!isFlat(j)) return "";
        line = "[";
        for (size_t i = 0; i < j.size(); ++i) line += (i ? ", " : "") + dumpScalar(j[i]);
        return line + "]";
    }
    if (j.empty()) return "{}";
    line = "{";
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (!isFlat(it.value())) return "";
        line += (line.size() > 1 ? ", " : "") + dumpScalar(Json(it.key())) + ": " +
                inlineForm(it.value());
    }
    return line + "}";
}

// Lines stay within kWidth columns where they can; `used` is the width already taken
// on the current line (indentation and key).
constexpr size_t kWidth = 100;

void print(const Json& j, int indent, size_t used, std::string& out) {
    const std::string pad(size_t(indent + 2), ' ');
    if (const std::string line = inlineForm(j); !line.empty() && used + line.size() <= kWidth) {
        out += line;
        return;
    }
    if (j.is_object()) {
        out += "{\n";
        size_t i = 0;
        for (auto it = j.begin(); it != j.end(); ++it, ++i) {
            const std::string key = pad + dumpScalar(Json(it.key())) + ": ";
            out += key;
            print(it.value(), indent + 2, key.size(), out);
            out += i + 1 < j.size() ? ",\n" : "\n";
        }
        out += std::string(size_t(indent), ' ') + "}";
        return;
    }
    if (j.is_array()) {
        out += "[\n";
        for (size_t i = 0; i < j.size(); ++i) {
            out += pad;
            print(j[i], indent + 2, pad.size(), out);
            out += i + 1 < j.size() ? ",\n" : "\n";
        }
        out += std::string(size_t(indent), ' ') + "]";
        return;
    }
    out += dumpScalar(j);
}

}  // namespace

}  // namespace tarsus::scene::detail

namespace tarsus::scene {

std::string prettyJson(const Json& j) {
    std::string out;
    detail::print(j, 0, 0, out);
    out += "\n";
    return out;
}

}  // namespace tarsus::scene
