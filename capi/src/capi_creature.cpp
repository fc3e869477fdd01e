// The C API's creatures and gaits: defined from plain structs, loaded from files or
// JSON text through tarsus::scene, read back and saved (tarsus/c/tarsus.h). A handle
// holds a validated description; the crowd copies it at spawn.

#include <filesystem>
#include <system_error>

#include "capi_internal.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/scene/assets.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"

using namespace tarsus;
using capi::fail;
using capi::guard;

namespace {

static_assert(TARSUS_JOINT_CONE == int(loco::JointKind::kCone));
static_assert(TARSUS_SIDE_LEFT == int(loco::Side::kLeft) &&
              TARSUS_SIDE_RIGHT == int(loco::Side::kRight));
static_assert(TARSUS_GAIT_EXPLICIT == int(loco::GaitPattern::kExplicit));

constexpr size_t kCreatureDescMin = TARSUS_SIZE_THROUGH(tarsus_creature_desc, default_gait);
constexpr size_t kGaitDescMin = TARSUS_SIZE_THROUGH(tarsus_gait_desc, stand_speed_mps);

// ---- C structs <-> descriptions ---------------------------------------------------------

tarsus_joint_desc toC(const loco::JointDesc& j) {
    tarsus_joint_desc c{};
    c.kind = int32_t(j.kind);
    capi::fromVec3(j.axis_lf, c.axis_lf);
    c.min_rad = j.min_rad;
    c.max_rad = j.max_rad;
    c.cone_x_rad = j.cone_x_rad;
    c.cone_y_rad = j.cone_y_rad;
    c.twist_min_rad = j.twist_min_rad;
    c.twist_max_rad = j.twist_max_rad;
    return c;
}

tarsus_segment_desc toC(const loco::SegmentDesc& s) {
    return {s.length_m, s.radius_m, toC(s.joint)};
}

tarsus_body_part_desc toC(const loco::BodyPartDesc& p) {
    tarsus_body_part_desc c{};
    capi::fromVec3(p.center_bs, c.center_bs);
    capi::fromVec3(p.radii_m, c.radii_m);
    c.body_segment = p.body_segment;
    return c;
}

// The scalar fields of a creature (the arrays are the handle's, see buildCreatureView).
tarsus_creature_desc toCScalars(const loco::CreatureDesc& d) {
    tarsus_creature_desc c{};
    c.struct_size = sizeof c;
    c.name = d.name.c_str();
    c.body_segment_count = d.body.segment_count;
    c.segment_spacing_m = d.body.segment_spacing_m;
    c.standing_height_m = d.body.standing_height_m;
    c.color_rgba = d.body.color_rgba;
    c.max_speed_mps = d.limits.max_speed_mps;
    c.max_accel_mps2 = d.limits.max_accel_mps2;
    c.max_turn_rate_radps = d.limits.max_turn_rate_radps;
    c.max_slope_rad = d.limits.max_slope_rad;
    capi::fromVec3(d.limits.preferred_direction_bs, c.preferred_direction_bs);
    c.default_gait = d.default_gait.c_str();
    return c;
}

// The defaults handed out by tarsus_creature_desc_init: the C++ defaults, no legs or
// parts; its strings are static.
tarsus_creature_desc defaultCreatureDesc() {
    static const loco::CreatureDesc kDefault = [] {
        loco::CreatureDesc d;
        d.name = "creature";
        return d;
    }();
    return toCScalars(kDefault);
}

// An error message for a bad enum value, or "".
std::string checkRange(const std::string& field, int32_t value, int32_t lo, int32_t hi) {
    if (value >= lo && value <= hi) return {};
    return field + ": must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           std::to_string(value);
}

tarsus_status toDesc(const char* fn, const tarsus_creature_desc& c, loco::CreatureDesc& d) {
    auto null = [&](const std::string& field) {
        return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "desc." + field + " is NULL");
    };
    auto bad = [&](const std::string& m) {
        return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, "desc." + m);
    };
    d.name = c.name ? c.name : "";
    d.default_gait = c.default_gait ? c.default_gait : "";
    if (!c.body_parts && c.body_part_count > 0) return null("body_parts");
    for (uint32_t i = 0; i < c.body_part_count; ++i) {
        const tarsus_body_part_desc& p = c.body_parts[i];
        d.body.parts.push_back(
            {capi::toVec3(p.center_bs), capi::toVec3(p.radii_m), p.body_segment});
    }
    d.body.segment_count = c.body_segment_count;
    d.body.segment_spacing_m = c.segment_spacing_m;
    d.body.standing_height_m = c.standing_height_m;
    d.body.color_rgba = c.color_rgba;
    if (!c.legs && c.leg_count > 0) return null("legs");
    for (uint32_t i = 0; i < c.leg_count; ++i) {
        const tarsus_leg_desc& l = c.legs[i];
        const std::string at = "legs[" + std::to_string(i) + "]";
        if (std::string m = checkRange(at + ".side", l.side, -1, 1); !m.empty()) return bad(m);
        loco::LegDesc leg;
        leg.name = l.name ? l.name : "";
        leg.side = loco::Side(l.side);
        leg.body_segment = l.body_segment;
        leg.hip_bs = capi::toVec3(l.hip_bs);
        leg.rest_foot_bs = capi::toVec3(l.rest_foot_bs);
        leg.bend_hint_bs = capi::toVec3(l.bend_hint_bs);
        leg.foot_radius_m = l.foot_radius_m;
        if (!l.segments && l.segment_count > 0) return null(at + ".segments");
        for (uint32_t k = 0; k < l.segment_count; ++k) {
            const tarsus_segment_desc& s = l.segments[k];
            const std::string sat = at + ".segments[" + std::to_string(k) + "].joint.kind";
            if (std::string m = checkRange(sat, s.joint.kind, 0, 2); !m.empty()) return bad(m);
            loco::SegmentDesc seg;
            seg.length_m = s.length_m;
            seg.radius_m = s.radius_m;
            seg.joint.kind = loco::JointKind(s.joint.kind);
            seg.joint.axis_lf = capi::toVec3(s.joint.axis_lf);
            seg.joint.min_rad = s.joint.min_rad;
            seg.joint.max_rad = s.joint.max_rad;
            seg.joint.cone_x_rad = s.joint.cone_x_rad;
            seg.joint.cone_y_rad = s.joint.cone_y_rad;
            seg.joint.twist_min_rad = s.joint.twist_min_rad;
            seg.joint.twist_max_rad = s.joint.twist_max_rad;
            leg.segments.push_back(seg);
        }
        d.legs.push_back(std::move(leg));
    }
    d.limits.max_speed_mps = c.max_speed_mps;
    d.limits.max_accel_mps2 = c.max_accel_mps2;
    d.limits.max_turn_rate_radps = c.max_turn_rate_radps;
    d.limits.max_slope_rad = c.max_slope_rad;
    d.limits.preferred_direction_bs = capi::toVec3(c.preferred_direction_bs);
    if (Status s = loco::validateCreature(d); !s) return bad(s.error());
    return TARSUS_OK;
}

tarsus_gait_desc toC(const loco::GaitDesc& d) {
    tarsus_gait_desc c{};
    c.struct_size = sizeof c;
    c.name = d.name.c_str();
    c.pattern = int32_t(d.pattern);
    c.phase_offsets = d.phase_offsets.empty() ? nullptr : d.phase_offsets.data();
    c.phase_offset_count = uint32_t(d.phase_offsets.size());
    c.duty_factor_slow = d.duty_factor_slow;
    c.duty_factor_fast = d.duty_factor_fast;
    c.stride_scale = d.stride_scale;
    c.step_height_scale = d.step_height_scale;
    c.tempo_min_hz = d.tempo_min_hz;
    c.tempo_max_hz = d.tempo_max_hz;
    c.feet_spacing_scale = d.feet_spacing_scale;
    c.stand_speed_mps = d.stand_speed_mps;
    return c;
}

tarsus_gait_desc defaultGaitDesc() {
    static const loco::GaitDesc kDefault;
    return toC(kDefault);
}

// Loads a creature or gait by name (in the assets folder) or by file.
template <class Desc, class LoadFile, class LoadRef>
tarsus_status loadNamed(const char* fn, const char* name_or_path, const char* folder, Desc& out,
                        LoadFile load_file, LoadRef load_ref) {
    if (!name_or_path) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "name_or_path is NULL");
    const std::string ref = name_or_path;
    if (ref.empty())
        return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, "name_or_path: must not be empty");
    if (scene::isFileReference(ref)) {
        auto d = load_file(ref);
        if (!d) return fail(TARSUS_ERROR_BAD_FILE, fn, d.error());
        out = std::move(*d);
        return TARSUS_OK;
    }
    const auto assets = scene::findAssetsDir();
    if (!assets) return fail(TARSUS_ERROR_NOT_FOUND, fn, assets.error());
    auto d = load_ref(ref, *assets);
    std::error_code ec;
    const std::filesystem::path file = std::filesystem::path(*assets) / folder / (ref + ".json");
    if (!d)
        return fail(
            std::filesystem::exists(file, ec) ? TARSUS_ERROR_BAD_FILE : TARSUS_ERROR_NOT_FOUND, fn,
            d.error());
    out = std::move(*d);
    return TARSUS_OK;
}

tarsus_status newCreature(loco::CreatureDesc desc, tarsus_creature** out) {
    auto c = std::make_unique<tarsus_creature>();
    c->desc = std::move(desc);
    capi::buildCreatureView(*c);
    *out = c.release();
    return TARSUS_OK;
}

}  // namespace

void tarsus::capi::buildCreatureView(tarsus_creature& c) {
    c.parts.clear();
    for (const loco::BodyPartDesc& p : c.desc.body.parts) c.parts.push_back(toC(p));
    c.segments.assign(c.desc.legs.size(), {});
    c.legs.clear();
    for (size_t i = 0; i < c.desc.legs.size(); ++i) {
        const loco::LegDesc& l = c.desc.legs[i];
        for (const loco::SegmentDesc& s : l.segments) c.segments[i].push_back(toC(s));
        tarsus_leg_desc leg{};
        leg.name = l.name.c_str();
        leg.side = int32_t(l.side);
        leg.body_segment = l.body_segment;
        fromVec3(l.hip_bs, leg.hip_bs);
        fromVec3(l.rest_foot_bs, leg.rest_foot_bs);
        fromVec3(l.bend_hint_bs, leg.bend_hint_bs);
        leg.foot_radius_m = l.foot_radius_m;
        leg.segments = c.segments[i].data();
        leg.segment_count = uint32_t(c.segments[i].size());
        c.legs.push_back(leg);
    }
}

extern "C" {

tarsus_status tarsus_creature_desc_init(tarsus_creature_desc* desc, size_t struct_size) {
    constexpr const char* fn = "tarsus_creature_desc_init";
    return guard(fn, [&] {
        return capi::initSized(fn, desc, struct_size, kCreatureDescMin, defaultCreatureDesc());
    });
}

void tarsus_leg_desc_init(tarsus_leg_desc* leg) {
    if (!leg) return;
    const loco::LegDesc d;
    *leg = tarsus_leg_desc{};
    leg->name = "";
    leg->side = int32_t(d.side);
    leg->body_segment = d.body_segment;
    capi::fromVec3(d.hip_bs, leg->hip_bs);
    capi::fromVec3(d.rest_foot_bs, leg->rest_foot_bs);
    capi::fromVec3(d.bend_hint_bs, leg->bend_hint_bs);
    leg->foot_radius_m = d.foot_radius_m;
}

void tarsus_segment_desc_init(tarsus_segment_desc* segment) {
    if (segment) *segment = toC(loco::SegmentDesc{});
}

void tarsus_body_part_desc_init(tarsus_body_part_desc* part) {
    if (part) *part = toC(loco::BodyPartDesc{});
}

tarsus_status tarsus_creature_create(const tarsus_creature_desc* desc, tarsus_creature** out) {
    constexpr const char* fn = "tarsus_creature_create";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        tarsus_creature_desc c = defaultCreatureDesc();
        if (tarsus_status s = capi::readSized(fn, "desc", desc, kCreatureDescMin, c); s) return s;
        loco::CreatureDesc d;
        if (tarsus_status s = toDesc(fn, c, d); s) return s;
        return newCreature(std::move(d), out);
    });
}

tarsus_status tarsus_creature_load(const char* name_or_path, tarsus_creature** out) {
    constexpr const char* fn = "tarsus_creature_load";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        loco::CreatureDesc d;
        tarsus_status s = loadNamed(
            fn, name_or_path, "creatures", d,
            [](const std::string& p) { return scene::loadCreature(p); },
            [](const std::string& ref, const std::string& assets) {
                return scene::loadCreatureRef(ref, ".", assets);
            });
        if (s) return s;
        return newCreature(std::move(d), out);
    });
}

tarsus_status tarsus_creature_parse(const char* json, const char* label, tarsus_creature** out) {
    constexpr const char* fn = "tarsus_creature_parse";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        if (!json) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "json is NULL");
        auto d = scene::parseCreature(json, label ? label : "creature");
        if (!d) return fail(TARSUS_ERROR_BAD_FILE, fn, d.error());
        return newCreature(std::move(*d), out);
    });
}

tarsus_status tarsus_creature_get_desc(const tarsus_creature* creature, tarsus_creature_desc* out) {
    constexpr const char* fn = "tarsus_creature_get_desc";
    return guard(fn, [&]() -> tarsus_status {
        if (!creature) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "creature is NULL");
        tarsus_creature_desc c = toCScalars(creature->desc);
        c.body_parts = creature->parts.data();
        c.body_part_count = uint32_t(creature->parts.size());
        c.legs = creature->legs.data();
        c.leg_count = uint32_t(creature->legs.size());
        return capi::writeSized(fn, "out", out, kCreatureDescMin, c);
    });
}

tarsus_status tarsus_creature_leg_span(const tarsus_creature* creature, float* out_span_m) {
    constexpr const char* fn = "tarsus_creature_leg_span";
    return guard(fn, [&]() -> tarsus_status {
        if (!creature) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "creature is NULL");
        if (!out_span_m) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out_span_m is NULL");
        *out_span_m = loco::legSpan(creature->desc);
        return TARSUS_OK;
    });
}

tarsus_status tarsus_creature_save(const tarsus_creature* creature, const char* path) {
    constexpr const char* fn = "tarsus_creature_save";
    return guard(fn, [&]() -> tarsus_status {
        if (!creature) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "creature is NULL");
        if (!path) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "path is NULL");
        if (Status s = scene::saveCreature(creature->desc, path); !s)
            return fail(TARSUS_ERROR_BAD_FILE, fn, s.error());
        return TARSUS_OK;
    });
}

void tarsus_creature_destroy(tarsus_creature* creature) { delete creature; }

tarsus_status tarsus_gait_desc_init(tarsus_gait_desc* desc, size_t struct_size) {
    constexpr const char* fn = "tarsus_gait_desc_init";
    return guard(fn, [&] {
        return capi::initSized(fn, desc, struct_size, kGaitDescMin, defaultGaitDesc());
    });
}

tarsus_status tarsus_gait_create(const tarsus_gait_desc* desc, tarsus_gait** out) {
    constexpr const char* fn = "tarsus_gait_create";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        tarsus_gait_desc c = defaultGaitDesc();
        if (tarsus_status s = capi::readSized(fn, "desc", desc, kGaitDescMin, c); s) return s;
        if (std::string m = checkRange("desc.pattern", c.pattern, 0, TARSUS_GAIT_EXPLICIT);
            !m.empty())
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, m);
        if (!c.phase_offsets && c.phase_offset_count > 0)
            return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "desc.phase_offsets is NULL");
        loco::GaitDesc d;
        d.name = c.name ? c.name : "";
        d.pattern = loco::GaitPattern(c.pattern);
        d.phase_offsets.assign(c.phase_offsets, c.phase_offsets + c.phase_offset_count);
        d.duty_factor_slow = c.duty_factor_slow;
        d.duty_factor_fast = c.duty_factor_fast;
        d.stride_scale = c.stride_scale;
        d.step_height_scale = c.step_height_scale;
        d.tempo_min_hz = c.tempo_min_hz;
        d.tempo_max_hz = c.tempo_max_hz;
        d.feet_spacing_scale = c.feet_spacing_scale;
        d.stand_speed_mps = c.stand_speed_mps;
        if (Status s = loco::validateGait(d); !s)
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, "desc." + s.error());
        *out = new tarsus_gait{std::move(d)};
        return TARSUS_OK;
    });
}

tarsus_status tarsus_gait_load(const char* name_or_path, tarsus_gait** out) {
    constexpr const char* fn = "tarsus_gait_load";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        loco::GaitDesc d;
        tarsus_status s = loadNamed(
            fn, name_or_path, "gaits", d, [](const std::string& p) { return scene::loadGait(p); },
            [](const std::string& ref, const std::string& assets) {
                return scene::loadGaitRef(ref, ".", assets);
            });
        if (s) return s;
        *out = new tarsus_gait{std::move(d)};
        return TARSUS_OK;
    });
}

tarsus_status tarsus_gait_parse(const char* json, const char* label, tarsus_gait** out) {
    constexpr const char* fn = "tarsus_gait_parse";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        if (!json) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "json is NULL");
        auto d = scene::parseGait(json, label ? label : "gait");
        if (!d) return fail(TARSUS_ERROR_BAD_FILE, fn, d.error());
        *out = new tarsus_gait{std::move(*d)};
        return TARSUS_OK;
    });
}

tarsus_status tarsus_gait_get_desc(const tarsus_gait* gait, tarsus_gait_desc* out) {
    constexpr const char* fn = "tarsus_gait_get_desc";
    return guard(fn, [&]() -> tarsus_status {
        if (!gait) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "gait is NULL");
        return capi::writeSized(fn, "out", out, kGaitDescMin, toC(gait->desc));
    });
}

tarsus_status tarsus_gait_save(const tarsus_gait* gait, const char* path) {
    constexpr const char* fn = "tarsus_gait_save";
    return guard(fn, [&]() -> tarsus_status {
        if (!gait) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "gait is NULL");
        if (!path) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "path is NULL");
        if (Status s = scene::saveGait(gait->desc, path); !s)
            return fail(TARSUS_ERROR_BAD_FILE, fn, s.error());
        return TARSUS_OK;
    });
}

void tarsus_gait_destroy(tarsus_gait* gait) { delete gait; }

}  // extern "C"
