#include "tarsus/scene/creature_file.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include "json_reader.h"
#include "tarsus/core/atomic_file.h"

namespace tarsus::scene {
namespace {

using detail::encodeDegrees;
using detail::encodeNumber;
using detail::encodeVec3;
using detail::fail;
using detail::formatNumber;
using detail::indexPath;
using detail::Json;
using detail::ObjectReader;

constexpr int kFormatVersion = 1;

// Where each expanded leg came from in the file, to translate validateCreature's
// struct paths ("legs[5].rest_foot_bs") back to the file's ("legs[2].rest_foot").
struct LegOrigin {
    size_t file_index = 0;
    bool mirrored = false;
};

const char* sideName(loco::Side s) {
    switch (s) {
        case loco::Side::kLeft: return "left";
        case loco::Side::kCenter: return "center";
        case loco::Side::kRight: return "right";
    }
    return "right";
}

const char* jointKindName(loco::JointKind k) {
    switch (k) {
        case loco::JointKind::kFree: return "free";
        case loco::JointKind::kHinge: return "hinge";
        case loco::JointKind::kCone: return "cone";
    }
    return "hinge";
}

std::string colorText(uint32_t abgr) {
    const unsigned r = abgr & 0xFF, g = (abgr >> 8) & 0xFF, b = (abgr >> 16) & 0xFF,
                   a = (abgr >> 24) & 0xFF;
    char buf[16];
    if (a == 0xFF) {
        std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
    } else {
        std::snprintf(buf, sizeof buf, "#%02x%02x%02x%02x", r, g, b, a);
    }
    return buf;
}

uint32_t parseColor(ObjectReader& o, const char* key, uint32_t fallback) {
    if (!o.has(key)) return fallback;
    const Json& v = o.require(key);
    const std::string expected = "must be a colour \"#rrggbb\" or \"#rrggbbaa\", got ";
    if (!v.is_string()) fail(o.childPath(key), expected + detail::describe(v));
    const std::string s = v.get<std::string>();
    const bool shape = (s.size() == 7 || s.size() == 9) && s[0] == '#' &&
                       s.find_first_not_of("0123456789abcdefABCDEF", 1) == std::string::npos;
    if (!shape) fail(o.childPath(key), expected + detail::describe(v));
    const unsigned long rgba = std::stoul(s.substr(1), nullptr, 16);
    const uint32_t x = s.size() == 7 ? uint32_t(rgba << 8 | 0xFF) : uint32_t(rgba);
    const uint32_t r = x >> 24, g = (x >> 16) & 0xFF, b = (x >> 8) & 0xFF, a = x & 0xFF;
    return r | g << 8 | b << 16 | a << 24;
}

// An angle as the file wrote it (the shortest degrees that give this float).
std::string degText(float rad) { return formatNumber(encodeDegrees(rad).get<double>()); }

void checkDegRange(ObjectReader& o, const char* key, float rad, float lo_deg, float hi_deg,
                   bool open_low) {
    const double deg = double(rad) * (180.0 / 3.14159265358979323846);
    const double lo = lo_deg, hi = hi_deg;
    // Compare in radians as stored, with a tolerance for the degree conversion.
    const double eps = 1e-9;
    const bool ok = (open_low ? deg > lo + eps : deg >= lo - 1e-4) && deg <= hi + 1e-4;
    if (!ok) {
        const std::string range =
            std::string(open_low ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) + "]";
        fail(o.childPath(key),
             "must be in " + range + " degrees, got " + formatNumber(o.require(key).get<double>()));
    }
}

loco::JointDesc readJoint(const Json& v, const std::string& path, const std::string& file,
                          Warnings* warnings) {
    ObjectReader o(v, path, file, warnings);
    loco::JointDesc j;
    const std::string kind = o.string("kind", "hinge");
    if (kind == "hinge") {
        j.kind = loco::JointKind::kHinge;
    } else if (kind == "cone") {
        j.kind = loco::JointKind::kCone;
    } else if (kind == "free") {
        j.kind = loco::JointKind::kFree;
    } else {
        fail(o.childPath("kind"),
             "must be \"hinge\", \"cone\" or \"free\", got " + detail::describe(o.require("kind")));
    }
    j.axis_lf = o.direction("axis", j.axis_lf);
    j.min_rad = o.degrees("min_deg", j.min_rad);
    j.max_rad = o.degrees("max_deg", j.max_rad);
    j.cone_x_rad = o.degrees("cone_x_deg", j.cone_x_rad);
    j.cone_y_rad = o.degrees("cone_y_deg", j.cone_y_rad);
    j.twist_min_rad = o.degrees("twist_min_deg", j.twist_min_rad);
    j.twist_max_rad = o.degrees("twist_max_deg", j.twist_max_rad);
    if (j.kind == loco::JointKind::kHinge) {
        if (o.has("min_deg")) checkDegRange(o, "min_deg", j.min_rad, -180, 180, false);
        if (o.has("max_deg")) checkDegRange(o, "max_deg", j.max_rad, -180, 180, false);
        if (j.min_rad > j.max_rad)
            fail(o.childPath("min_deg"),
                 "must be <= max_deg (" + degText(j.max_rad) + "), got " + degText(j.min_rad));
    } else if (j.kind == loco::JointKind::kCone) {
        if (o.has("cone_x_deg")) checkDegRange(o, "cone_x_deg", j.cone_x_rad, 0, 180, true);
        if (o.has("cone_y_deg")) checkDegRange(o, "cone_y_deg", j.cone_y_rad, 0, 180, true);
        if (o.has("twist_min_deg"))
            checkDegRange(o, "twist_min_deg", j.twist_min_rad, -180, 180, false);
        if (o.has("twist_max_deg"))
            checkDegRange(o, "twist_max_deg", j.twist_max_rad, -180, 180, false);
        if (j.twist_min_rad > j.twist_max_rad)
            fail(o.childPath("twist_min_deg"), "must be <= twist_max_deg (" +
                                                   degText(j.twist_max_rad) + "), got " +
                                                   degText(j.twist_min_rad));
    }
    o.finish();
    return j;
}

loco::SegmentDesc readSegment(const Json& v, const std::string& path, const std::string& file,
                              Warnings* warnings) {
    ObjectReader o(v, path, file, warnings);
    loco::SegmentDesc s;
    s.length_m = o.positive("length");
    s.radius_m = o.positive("radius", s.radius_m);
    if (const Json* j = o.find("joint"))
        s.joint = readJoint(*j, o.childPath("joint"), file, warnings);
    o.finish();
    return s;
}

loco::Side inferredSide(const vec3& hip) {
    return hip.x > 0.0f   ? loco::Side::kRight
           : hip.x < 0.0f ? loco::Side::kLeft
                          : loco::Side::kCenter;
}

loco::Side readSide(ObjectReader& o, const vec3& hip) {
    if (!o.has("side")) return inferredSide(hip);
    const std::string s = o.string("side");
    if (s == "right") return loco::Side::kRight;
    if (s == "left") return loco::Side::kLeft;
    if (s == "center") return loco::Side::kCenter;
    fail(o.childPath("side"),
         "must be \"right\", \"left\" or \"center\", got " + detail::describe(o.require("side")));
}

void readLeg(const Json& v, const std::string& path, const std::string& file, Warnings* warnings,
             uint32_t segment_count, size_t file_index, std::vector<loco::LegDesc>& legs,
             std::vector<LegOrigin>& origins) {
    ObjectReader o(v, path, file, warnings);
    loco::LegDesc leg;
    leg.name = o.string("name");
    if (leg.name.empty()) fail(o.childPath("name"), "must not be empty");
    leg.body_segment = uint32_t(o.integer("body_segment", 0, 255, 0));
    if (leg.body_segment >= segment_count)
        fail(o.childPath("body_segment"), "must be < body.segment_count (" +
                                              std::to_string(segment_count) + "), got " +
                                              std::to_string(leg.body_segment));
    leg.hip_bs = o.vector3("hip");
    leg.rest_foot_bs = o.vector3("rest_foot");
    leg.side = readSide(o, leg.hip_bs);
    leg.bend_hint_bs = o.direction("bend_hint", leg.bend_hint_bs);
    leg.foot_radius_m = o.positive("foot_radius", leg.foot_radius_m);
    const Json& segs = o.array("segments", 2);
    if (segs.size() > 6)
        fail(o.childPath("segments"),
             "must hold 2 to 6 segments, got " + std::to_string(segs.size()));
    for (size_t k = 0; k < segs.size(); ++k)
        leg.segments.push_back(
            readSegment(segs[k], indexPath(o.childPath("segments"), k), file, warnings));
    std::string mirror_name;
    if (const Json* m = o.find("mirror")) {
        if (m->is_boolean()) {
            if (m->get<bool>()) mirror_name = mirroredLegName(leg.name);
        } else if (m->is_string() && !m->get<std::string>().empty()) {
            mirror_name = m->get<std::string>();
            detail::requireNoControlCharacter(mirror_name, o.childPath("mirror"), *m);
        } else {
            fail(o.childPath("mirror"),
                 "must be true, false or the mirrored leg's name, got " + detail::describe(*m));
        }
    }
    o.finish();
    legs.push_back(leg);
    origins.push_back({file_index, false});
    if (!mirror_name.empty()) {
        legs.push_back(loco::mirrorLeg(leg, mirror_name));
        origins.push_back({file_index, true});
    }
}

// validateCreature names struct fields; the file's keys differ (no _bs/_m suffixes, and
// legs are counted before mirroring). Rewrites the path part of its message.
std::string filePathOfStructPath(const std::string& message, const std::vector<LegOrigin>& origins,
                                 const std::vector<loco::LegDesc>& legs) {
    const size_t colon = message.find(": ");
    std::string path = colon == std::string::npos ? message : message.substr(0, colon);
    const std::string rest = colon == std::string::npos ? "" : message.substr(colon);
    static const std::pair<const char*, const char*> kNames[] = {
        {"hip_bs", "hip"},
        {"rest_foot_bs", "rest_foot"},
        {"bend_hint_bs", "bend_hint"},
        {"foot_radius_m", "foot_radius"},
        {"length_m", "length"},
        {"radius_m", "radius"},
        {"axis_lf", "axis"},
        {"segment_spacing_m", "segment_spacing"},
        {"standing_height_m", "standing_height"},
        {"center_bs", "center"},
        {"radii_m", "radii"},
        {"preferred_direction_bs", "preferred_direction"},
        {"color_rgba", "color"},
    };
    std::string out, token;
    std::string note;
    size_t start = 0;
    while (start <= path.size()) {
        size_t dot = path.find('.', start);
        if (dot == std::string::npos) dot = path.size();
        token = path.substr(start, dot - start);
        const size_t bracket = token.find('[');
        std::string name = token.substr(0, bracket);
        std::string index = bracket == std::string::npos ? "" : token.substr(bracket);
        for (const auto& [from, to] : kNames)
            if (name == from) name = to;
        if (out.empty() && name == "legs" && !index.empty()) {
            const size_t i = std::strtoul(index.c_str() + 1, nullptr, 10);
            if (i < origins.size()) {
                index = "[" + std::to_string(origins[i].file_index) + "]";
                if (origins[i].mirrored) note = " (in the mirrored leg \"" + legs[i].name + "\")";
            }
        }
        out += (out.empty() ? "" : ".") + name + index;
        start = dot + 1;
    }
    return out + rest + note;
}

loco::CreatureDesc readCreature(const Json& root, const std::string& label, Warnings* warnings) {
    ObjectReader o(root, "", label, warnings);
    loco::CreatureDesc c;
    if (o.has("format_version")) {
        const int64_t v = o.integer("format_version", 1, 1000000);
        if (v != kFormatVersion)
            fail("format_version", "must be " + std::to_string(kFormatVersion) +
                                       " (this build reads version 1), got " + std::to_string(v));
    }
    c.name = o.string("name", fileStem(label));
    if (c.name.empty()) fail("name", "must not be empty");
    c.default_gait = o.string("default_gait", c.default_gait);

    ObjectReader b(o.require("body"), "body", label, warnings);
    c.body.segment_count = uint32_t(b.integer("segment_count", 1, 256, 1));
    c.body.segment_spacing_m = b.nonNegative("segment_spacing", 0.0f);
    if (c.body.segment_count > 1 && !(c.body.segment_spacing_m > 0.0f))
        fail(b.childPath("segment_spacing"),
             "must be > 0 when segment_count > 1, got " + formatNumber(c.body.segment_spacing_m));
    c.body.standing_height_m = b.positive("standing_height");
    c.body.color_rgba = parseColor(b, "color", c.body.color_rgba);
    const Json& parts = b.array("parts", 1);
    for (size_t i = 0; i < parts.size(); ++i) {
        ObjectReader p(parts[i], indexPath("body.parts", i), label, warnings);
        loco::BodyPartDesc part;
        part.center_bs = p.vector3("center", part.center_bs);
        part.radii_m = p.vector3("radii");
        for (int a = 0; a < 3; ++a)
            if (!(part.radii_m[a] > 0.0f))
                fail(indexPath(p.childPath("radii"), size_t(a)),
                     "must be > 0, got " + formatNumber(part.radii_m[a]));
        part.body_segment = uint32_t(p.integer("body_segment", 0, 255, 0));
        if (part.body_segment >= c.body.segment_count)
            fail(p.childPath("body_segment"), "must be < body.segment_count (" +
                                                  std::to_string(c.body.segment_count) + "), got " +
                                                  std::to_string(part.body_segment));
        p.finish();
        c.body.parts.push_back(part);
    }
    b.finish();

    if (const Json* lv = o.find("limits")) {
        ObjectReader l(*lv, "limits", label, warnings);
        loco::MotionLimits& m = c.limits;
        m.max_speed_mps = l.positive("max_speed_mps", m.max_speed_mps);
        m.max_accel_mps2 = l.positive("max_accel_mps2", m.max_accel_mps2);
        m.max_turn_rate_radps = l.degrees("max_turn_rate_degps", m.max_turn_rate_radps);
        if (!(m.max_turn_rate_radps > 0.0f))
            fail(
                l.childPath("max_turn_rate_degps"),
                "must be > 0, got " + formatNumber(l.require("max_turn_rate_degps").get<double>()));
        m.max_slope_rad = l.degrees("max_slope_deg", m.max_slope_rad);
        if (l.has("max_slope_deg")) checkDegRange(l, "max_slope_deg", m.max_slope_rad, 0, 90, true);
        m.preferred_direction_bs = l.direction("preferred_direction", m.preferred_direction_bs);
        l.finish();
    }

    const Json& legs = o.array("legs", 1);
    std::vector<LegOrigin> origins;
    for (size_t i = 0; i < legs.size(); ++i)
        readLeg(legs[i], indexPath("legs", i), label, warnings, c.body.segment_count, i, c.legs,
                origins);
    o.finish();

    if (Status s = loco::validateCreature(c); !s)
        throw detail::FieldError{filePathOfStructPath(s.error(), origins, c.legs)};
    return c;
}

Json jointJson(const loco::JointDesc& j) {
    const loco::JointDesc d;
    Json o = Json::object();
    o["kind"] = jointKindName(j.kind);
    const bool hinge = j.kind == loco::JointKind::kHinge;
    const bool cone = j.kind == loco::JointKind::kCone;
    // The fields of the joint's kind always; the others only when they were changed, so
    // that switching a joint's kind back and forth in the demo loses nothing.
    if (hinge || j.axis_lf != d.axis_lf) o["axis"] = encodeVec3(j.axis_lf);
    if (hinge || j.min_rad != d.min_rad) o["min_deg"] = encodeDegrees(j.min_rad);
    if (hinge || j.max_rad != d.max_rad) o["max_deg"] = encodeDegrees(j.max_rad);
    if (cone || j.cone_x_rad != d.cone_x_rad) o["cone_x_deg"] = encodeDegrees(j.cone_x_rad);
    if (cone || j.cone_y_rad != d.cone_y_rad) o["cone_y_deg"] = encodeDegrees(j.cone_y_rad);
    if (cone || j.twist_min_rad != d.twist_min_rad)
        o["twist_min_deg"] = encodeDegrees(j.twist_min_rad);
    if (cone || j.twist_max_rad != d.twist_max_rad)
        o["twist_max_deg"] = encodeDegrees(j.twist_max_rad);
    return o;
}

Json legJson(const loco::LegDesc& leg, const loco::LegDesc* mirror) {
    Json o = Json::object();
    o["name"] = leg.name;
    if (mirror) {
        if (mirroredLegName(leg.name) == mirror->name) {
            o["mirror"] = true;
        } else {
            o["mirror"] = mirror->name;
        }
    }
    // The side is implied by the hip's x (right > 0, left < 0, centre 0) unless it differs.
    if (leg.side != inferredSide(leg.hip_bs)) o["side"] = sideName(leg.side);
    if (leg.body_segment != 0) o["body_segment"] = leg.body_segment;
    o["hip"] = encodeVec3(leg.hip_bs);
    o["rest_foot"] = encodeVec3(leg.rest_foot_bs);
    o["bend_hint"] = encodeVec3(leg.bend_hint_bs);
    o["foot_radius"] = encodeNumber(leg.foot_radius_m);
    Json segs = Json::array();
    for (const loco::SegmentDesc& s : leg.segments) {
        Json so = Json::object();
        so["length"] = encodeNumber(s.length_m);
        so["radius"] = encodeNumber(s.radius_m);
        so["joint"] = jointJson(s.joint);
        segs.push_back(std::move(so));
    }
    o["segments"] = std::move(segs);
    return o;
}

}  // namespace

std::string mirroredLegName(const std::string& name) {
    if (name.rfind("right", 0) == 0) return "left" + name.substr(5);
    if (name.rfind("left", 0) == 0) return "right" + name.substr(4);
    if (!name.empty()) {
        const char swap = name[0] == 'R'   ? 'L'
                          : name[0] == 'L' ? 'R'
                          : name[0] == 'r' ? 'l'
                          : name[0] == 'l' ? 'r'
                                           : '\0';
        if (swap) return std::string(1, swap) + name.substr(1);
    }
    return name + "_mirror";
}

Result<loco::CreatureDesc> parseCreature(std::string_view json_text, const std::string& label,
                                         Warnings* warnings) {
    auto root = detail::parseJson(json_text, label);
    if (!root.ok()) return Error{root.error()};
    try {
        return readCreature(*root, label, warnings);
    } catch (const detail::FieldError& e) {
        return Error{label + ": " + e.message};
    }
}

Result<loco::CreatureDesc> loadCreature(const std::string& path, Warnings* warnings) {
    auto text = readFile(path, kMaxJsonFileBytes);
    if (!text.ok()) return Error{text.error()};
    return parseCreature(*text, path, warnings);
}

std::string creatureToJson(const loco::CreatureDesc& c) {
    Json o = Json::object();
    o["format_version"] = kFormatVersion;
    o["name"] = c.name;
    o["default_gait"] = c.default_gait;
    Json body = Json::object();
    body["segment_count"] = c.body.segment_count;
    if (c.body.segment_count > 1 || c.body.segment_spacing_m != 0.0f)
        body["segment_spacing"] = encodeNumber(c.body.segment_spacing_m);
    body["standing_height"] = encodeNumber(c.body.standing_height_m);
    body["color"] = colorText(c.body.color_rgba);
    Json parts = Json::array();
    for (const loco::BodyPartDesc& p : c.body.parts) {
        Json po = Json::object();
        po["center"] = encodeVec3(p.center_bs);
        po["radii"] = encodeVec3(p.radii_m);
        if (p.body_segment != 0) po["body_segment"] = p.body_segment;
        parts.push_back(std::move(po));
    }
    body["parts"] = std::move(parts);
    o["body"] = std::move(body);
    Json lim = Json::object();
    lim["max_speed_mps"] = encodeNumber(c.limits.max_speed_mps);
    lim["max_accel_mps2"] = encodeNumber(c.limits.max_accel_mps2);
    lim["max_turn_rate_degps"] = encodeDegrees(c.limits.max_turn_rate_radps);
    lim["max_slope_deg"] = encodeDegrees(c.limits.max_slope_rad);
    lim["preferred_direction"] = encodeVec3(c.limits.preferred_direction_bs);
    o["limits"] = std::move(lim);
    Json legs = Json::array();
    for (size_t i = 0; i < c.legs.size(); ++i) {
        const loco::LegDesc& leg = c.legs[i];
        const bool pair = i + 1 < c.legs.size() &&
                          sameLeg(c.legs[i + 1], loco::mirrorLeg(leg, c.legs[i + 1].name));
        legs.push_back(legJson(leg, pair ? &c.legs[i + 1] : nullptr));
        if (pair) ++i;
    }
    o["legs"] = std::move(legs);
    return prettyJson(o);
}

Status saveCreature(const loco::CreatureDesc& desc, const std::string& path) {
    const std::string text = creatureToJson(desc);
    Warnings ignored;
    auto back = parseCreature(text, path, &ignored);
    if (!back.ok()) return Error{"not saved: " + back.error()};
    return writeFileAtomic(path, text);
}

namespace {

bool sameJoint(const loco::JointDesc& a, const loco::JointDesc& b) {
    return a.kind == b.kind && a.axis_lf == b.axis_lf && a.min_rad == b.min_rad &&
           a.max_rad == b.max_rad && a.cone_x_rad == b.cone_x_rad && a.cone_y_rad == b.cone_y_rad &&
           a.twist_min_rad == b.twist_min_rad && a.twist_max_rad == b.twist_max_rad;
}

}  // namespace

bool sameLeg(const loco::LegDesc& a, const loco::LegDesc& b) {
    if (a.name != b.name || a.side != b.side || a.body_segment != b.body_segment ||
        a.hip_bs != b.hip_bs || a.rest_foot_bs != b.rest_foot_bs ||
        a.bend_hint_bs != b.bend_hint_bs || a.foot_radius_m != b.foot_radius_m ||
        a.segments.size() != b.segments.size())
        return false;
    for (size_t i = 0; i < a.segments.size(); ++i) {
        const loco::SegmentDesc &x = a.segments[i], &y = b.segments[i];
        if (x.length_m != y.length_m || x.radius_m != y.radius_m || !sameJoint(x.joint, y.joint))
            return false;
    }
    return true;
}

bool sameCreature(const loco::CreatureDesc& a, const loco::CreatureDesc& b) {
    if (a.name != b.name || a.default_gait != b.default_gait) return false;
    const loco::BodyDesc &x = a.body, &y = b.body;
    if (x.segment_count != y.segment_count || x.segment_spacing_m != y.segment_spacing_m ||
        x.standing_height_m != y.standing_height_m || x.color_rgba != y.color_rgba ||
        x.parts.size() != y.parts.size())
        return false;
    for (size_t i = 0; i < x.parts.size(); ++i) {
        if (x.parts[i].center_bs != y.parts[i].center_bs ||
            x.parts[i].radii_m != y.parts[i].radii_m ||
            x.parts[i].body_segment != y.parts[i].body_segment)
            return false;
    }
    const loco::MotionLimits &m = a.limits, &n = b.limits;
    if (m.max_speed_mps != n.max_speed_mps || m.max_accel_mps2 != n.max_accel_mps2 ||
        m.max_turn_rate_radps != n.max_turn_rate_radps || m.max_slope_rad != n.max_slope_rad ||
        m.preferred_direction_bs != n.preferred_direction_bs)
        return false;
    if (a.legs.size() != b.legs.size()) return false;
    for (size_t i = 0; i < a.legs.size(); ++i)
        if (!sameLeg(a.legs[i], b.legs[i])) return false;
    return true;
}

}  // namespace tarsus::scene
