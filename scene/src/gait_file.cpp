#include "tarsus/scene/gait_file.h"

#include "json_reader.h"
#include "tarsus/core/atomic_file.h"

namespace tarsus::scene {
namespace {

using detail::encodeNumber;
using detail::fail;
using detail::Json;
using detail::ObjectReader;

constexpr int kFormatVersion = 1;

loco::GaitDesc readGait(const Json& root, const std::string& label, Warnings* warnings) {
    ObjectReader o(root, "", label, warnings);
    loco::GaitDesc g;
    if (o.has("format_version")) {
        const int64_t v = o.integer("format_version", 1, 1000000);
        if (v != kFormatVersion)
            fail("format_version", "must be " + std::to_string(kFormatVersion) +
                                       " (this build reads version 1), got " + std::to_string(v));
    }
    g.name = o.string("name", fileStem(label));
    const std::string pattern = o.string("pattern");
    if (!loco::parseGaitPattern(pattern, &g.pattern))
        fail("pattern",
             "must be \"tripod\", \"tetrapod\", \"ripple\", \"wave\", \"metachronal\" or "
             "\"explicit\", got " +
                 detail::describe(o.require("pattern")));
    if (o.has("phase_offsets")) {
        const Json& a = o.array("phase_offsets");
        for (size_t i = 0; i < a.size(); ++i)
            g.phase_offsets.push_back(
                detail::numberAt(a[i], detail::indexPath("phase_offsets", i)));
    }
    g.duty_factor_slow = o.number("duty_factor_slow", g.duty_factor_slow);
    g.duty_factor_fast = o.number("duty_factor_fast", g.duty_factor_fast);
    g.stride_scale = o.number("stride_scale", g.stride_scale);
    g.step_height_scale = o.number("step_height_scale", g.step_height_scale);
    g.tempo_min_hz = o.number("tempo_min_hz", g.tempo_min_hz);
    g.tempo_max_hz = o.number("tempo_max_hz", g.tempo_max_hz);
    g.feet_spacing_scale = o.number("feet_spacing_scale", g.feet_spacing_scale);
    g.stand_speed_mps = o.number("stand_speed_mps", g.stand_speed_mps);
    o.finish();
    if (g.pattern != loco::GaitPattern::kExplicit && !g.phase_offsets.empty()) {
        // Dropped, not kept: a kept list would be saved back and warn again on every load.
        emitWarning(warnings, label +
                                  ": phase_offsets: used only by the \"explicit\" pattern, "
                                  "ignored by \"" +
                                  pattern + "\" (dropped)");
        g.phase_offsets.clear();
    }
    // validateGait names the struct's fields, which are the file's keys.
    if (Status s = loco::validateGait(g); !s) throw detail::FieldError{s.error()};
    return g;
}

}  // namespace

Result<loco::GaitDesc> parseGait(std::string_view json_text, const std::string& label,
                                 Warnings* warnings) {
    auto root = detail::parseJson(json_text, label);
    if (!root.ok()) return Error{root.error()};
    try {
        return readGait(*root, label, warnings);
    } catch (const detail::FieldError& e) {
        return Error{label + ": " + e.message};
    }
}

Result<loco::GaitDesc> loadGait(const std::string& path, Warnings* warnings) {
    auto text = readFile(path, kMaxJsonFileBytes);
    if (!text.ok()) return Error{text.error()};
    return parseGait(*text, path, warnings);
}

std::string gaitToJson(const loco::GaitDesc& g) {
    Json o = Json::object();
    o["format_version"] = kFormatVersion;
    o["name"] = g.name;
    o["pattern"] = loco::gaitPatternName(g.pattern);
    if (!g.phase_offsets.empty()) {
        Json a = Json::array();
        for (float x : g.phase_offsets) a.push_back(encodeNumber(x));
        o["phase_offsets"] = std::move(a);
    }
    o["duty_factor_slow"] = encodeNumber(g.duty_factor_slow);
    o["duty_factor_fast"] = encodeNumber(g.duty_factor_fast);
    o["stride_scale"] = encodeNumber(g.stride_scale);
    o["step_height_scale"] = encodeNumber(g.step_height_scale);
    o["tempo_min_hz"] = encodeNumber(g.tempo_min_hz);
    o["tempo_max_hz"] = encodeNumber(g.tempo_max_hz);
    o["feet_spacing_scale"] = encodeNumber(g.feet_spacing_scale);
    o["stand_speed_mps"] = encodeNumber(g.stand_speed_mps);
    return prettyJson(o);
}

Status saveGait(const loco::GaitDesc& desc, const std::string& path) {
    const std::string text = gaitToJson(desc);
    Warnings ignored;
    auto back = parseGait(text, path, &ignored);
    if (!back.ok()) return Error{"not saved: " + back.error()};
    return writeFileAtomic(path, text);
}

bool sameGait(const loco::GaitDesc& a, const loco::GaitDesc& b) {
    return a.name == b.name && a.pattern == b.pattern && a.phase_offsets == b.phase_offsets &&
           a.duty_factor_slow == b.duty_factor_slow && a.duty_factor_fast == b.duty_factor_fast &&
           a.stride_scale == b.stride_scale && a.step_height_scale == b.step_height_scale &&
           a.tempo_min_hz == b.tempo_min_hz && a.tempo_max_hz == b.tempo_max_hz &&
           a.feet_spacing_scale == b.feet_spacing_scale && a.stand_speed_mps == b.stand_speed_mps;
}

}  // namespace tarsus::scene
