// The Python module's conversions between keyword arguments or dicts and the C API's
// description structs. One table of fields per struct, read both ways; the defaults
// come from the C API's _init functions, so they are written in one place (C++).

#include <functional>

#include "bindings.h"

namespace tarsus::python {
namespace {

template <class S>
struct Field {
    const char* name;
    std::function<void(S&, py::handle)> set;
    std::function<py::object(const S&)> get;
};

template <class S, class T>
Field<S> scalar(const char* name, T S::*member) {
    return {name, [member](S& s, py::handle v) { s.*member = py::cast<T>(v); },
            [member](const S& s) { return py::cast(s.*member); }};
}

template <class S>
Field<S> flag(const char* name, int32_t S::*member) {
    return {name, [member](S& s, py::handle v) { s.*member = py::cast<bool>(v) ? 1 : 0; },
            [member](const S& s) { return py::cast(s.*member != 0); }};
}

template <class S, size_t N>
Field<S> floats(const char* name, float (S::*member)[N]) {
    return {name, [member, name](S& s, py::handle v) { toFloats(v, s.*member, name); },
            [member](const S& s) {
                py::tuple t(N);
                for (size_t i = 0; i < N; ++i) t[i] = (s.*member)[i];
                return py::object(t);
            }};
}

// An enum field given as a name ("box") or its number; read back as the name.
template <class S>
Field<S> named(const char* name, int32_t S::*member, std::vector<const char*> names,
               int32_t first = 0) {
    return {name,
            [member, name, names, first](S& s, py::handle v) {
                if (py::isinstance<py::str>(v)) {
                    const auto text = py::cast<std::string>(v);
                    for (size_t i = 0; i < names.size(); ++i)
                        if (text == names[i]) {
                            s.*member = first + int32_t(i);
                            return;
                        }
                    std::string known;
                    for (const char* n : names)
                        known += (known.empty() ? "" : ", ") + std::string(n);
                    throw py::value_error(std::string(name) + ": unknown value \"" + text +
                                          "\" (expected " + known + ")");
                }
                s.*member = py::cast<int32_t>(v);  // out of range: the C API says so
            },
            [member, names, first](const S& s) {
                const int32_t i = s.*member - first;
                return i >= 0 && i < int32_t(names.size()) ? py::object(py::str(names[size_t(i)]))
                                                           : py::object(py::int_(s.*member));
            }};
}

template <class S>
void apply(const std::vector<Field<S>>& fields, S& s, const py::dict& values, const char* what,
           const std::vector<std::string>& handled = {}) {
    for (const auto& [key, value] : values) {
        const auto k = py::cast<std::string>(key);
        if (std::find(handled.begin(), handled.end(), k) != handled.end()) continue;
        const Field<S>* f = nullptr;
        for (const Field<S>& field : fields)
            if (k == field.name) f = &field;
        if (!f) {
            std::string known;
            for (const Field<S>& field : fields)
                known += (known.empty() ? "" : ", ") + std::string(field.name);
            for (const std::string& h : handled) known += ", " + h;
            throw py::type_error(std::string(what) + ": unknown field \"" + k + "\" (expected " +
                                 known + ")");
        }
        try {
            f->set(s, value);
        } catch (const py::cast_error&) {
            throw py::type_error(std::string(what) + "." + k + ": cannot take " +
                                 py::cast<std::string>(py::repr(value)));
        }
    }
}

template <class S>
py::dict toDict(const std::vector<Field<S>>& fields, const S& s) {
    py::dict d;
    for (const Field<S>& f : fields) d[f.name] = f.get(s);
    return d;
}

py::dict asDict(py::handle value, const char* what) {
    if (!py::isinstance<py::dict>(value))
        throw py::type_error(std::string(what) + ": expected a dict");
    return py::reinterpret_borrow<py::dict>(value);
}

// (n, 3) numbers as a flat float vector kept in storage.
const float* points(Storage& storage, py::handle value, uint32_t& count, const char* what) {
    const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(value);
    if (!a || a.ndim() != 2 || a.shape(1) != 3)
        throw py::value_error(std::string(what) + ": expected an (n, 3) array of numbers");
    count = uint32_t(a.shape(0));
    auto& v = storage.floats.emplace_back(a.data(), a.data() + a.size());
    return v.data();
}

using Obstacle = tarsus_obstacle_desc;
const std::vector<Field<Obstacle>>& obstacleFields() {
    static const std::vector<Field<Obstacle>> f = {
        named("shape", &Obstacle::shape, {"box", "sphere", "capsule", "mesh"}),
        named("tag", &Obstacle::tag, {"walkable", "forbidden"}),
        named("motion", &Obstacle::motion,
              {"static", "back_and_forth", "rotation", "path", "user"}),
        floats("half_extents_m", &Obstacle::half_extents_m),
        scalar("radius_m", &Obstacle::radius_m),
        scalar("half_height_m", &Obstacle::half_height_m),
        floats("position_ws", &Obstacle::position_ws),
        floats("rotation_ws", &Obstacle::rotation_ws),
        floats("amplitude_ws", &Obstacle::amplitude_ws),
        scalar("period_s", &Obstacle::period_s),
        floats("axis_ws", &Obstacle::axis_ws),
        scalar("angular_speed_rad_s", &Obstacle::angular_speed_rad_s),
        scalar("speed_m_s", &Obstacle::speed_m_s),
        flag("loop", &Obstacle::loop),
    };
    return f;
}

using CrowdDesc = tarsus_crowd_desc;
const std::vector<Field<CrowdDesc>>& crowdFields() {
    static const std::vector<Field<CrowdDesc>> f = {
        scalar("seed", &CrowdDesc::seed),
        scalar("ik_iterations", &CrowdDesc::ik_iterations),
        named("ik_solver", &CrowdDesc::ik_solver, {"fabrik", "fabrik-unconstrained", "two-bone"}),
        flag("trajectory_tests", &CrowdDesc::trajectory_tests),
        flag("quality_metrics", &CrowdDesc::quality_metrics),
        scalar("separation_gain", &CrowdDesc::separation_gain),
        scalar("block_size", &CrowdDesc::block_size),
        flag("lod_enabled", &CrowdDesc::lod_enabled),
        scalar("lod_full_m", &CrowdDesc::lod_full_m),
        scalar("lod_reduced_m", &CrowdDesc::lod_reduced_m),
        scalar("lod_coarse_m", &CrowdDesc::lod_coarse_m),
        scalar("lod_hysteresis_m", &CrowdDesc::lod_hysteresis_m),
    };
    return f;
}

using Spawn = tarsus_spawn_desc;
const std::vector<Field<Spawn>>& spawnFields() {
    static const std::vector<Field<Spawn>> f = {
        floats("position_ws", &Spawn::position_ws),
        scalar("heading_rad", &Spawn::heading_rad),
        floats("up_ws", &Spawn::up_ws),
    };
    return f;
}

using Joint = tarsus_joint_desc;
const std::vector<Field<Joint>>& jointFields() {
    static const std::vector<Field<Joint>> f = {
        named("kind", &Joint::kind, {"free", "hinge", "cone"}),
        floats("axis_lf", &Joint::axis_lf),
        scalar("min_rad", &Joint::min_rad),
        scalar("max_rad", &Joint::max_rad),
        scalar("cone_x_rad", &Joint::cone_x_rad),
        scalar("cone_y_rad", &Joint::cone_y_rad),
        scalar("twist_min_rad", &Joint::twist_min_rad),
        scalar("twist_max_rad", &Joint::twist_max_rad),
    };
    return f;
}

using Segment = tarsus_segment_desc;
const std::vector<Field<Segment>>& segmentFields() {
    static const std::vector<Field<Segment>> f = {
        scalar("length_m", &Segment::length_m),
        scalar("radius_m", &Segment::radius_m),
    };
    return f;
}

using Leg = tarsus_leg_desc;
const std::vector<Field<Leg>>& legFields() {
    static const std::vector<Field<Leg>> f = {
        named("side", &Leg::side, {"left", "center", "right"}, TARSUS_SIDE_LEFT),
        scalar("body_segment", &Leg::body_segment),
        floats("hip_bs", &Leg::hip_bs),
        floats("rest_foot_bs", &Leg::rest_foot_bs),
        floats("bend_hint_bs", &Leg::bend_hint_bs),
        scalar("foot_radius_m", &Leg::foot_radius_m),
    };
    return f;
}

using Part = tarsus_body_part_desc;
const std::vector<Field<Part>>& partFields() {
    static const std::vector<Field<Part>> f = {
        floats("center_bs", &Part::center_bs),
        floats("radii_m", &Part::radii_m),
        scalar("body_segment", &Part::body_segment),
    };
    return f;
}

using CreatureDesc = tarsus_creature_desc;
const std::vector<Field<CreatureDesc>>& creatureFields() {
    static const std::vector<Field<CreatureDesc>> f = {
        scalar("body_segment_count", &CreatureDesc::body_segment_count),
        scalar("segment_spacing_m", &CreatureDesc::segment_spacing_m),
        scalar("standing_height_m", &CreatureDesc::standing_height_m),
        scalar("color_rgba", &CreatureDesc::color_rgba),
        scalar("max_speed_mps", &CreatureDesc::max_speed_mps),
        scalar("max_accel_mps2", &CreatureDesc::max_accel_mps2),
        scalar("max_turn_rate_radps", &CreatureDesc::max_turn_rate_radps),
        scalar("max_slope_rad", &CreatureDesc::max_slope_rad),
        floats("preferred_direction_bs", &CreatureDesc::preferred_direction_bs),
    };
    return f;
}

using GaitDesc = tarsus_gait_desc;
const std::vector<Field<GaitDesc>>& gaitFields() {
    static const std::vector<Field<GaitDesc>> f = {
        named("pattern", &GaitDesc::pattern,
              {"tripod", "tetrapod", "ripple", "wave", "metachronal", "explicit"}),
        scalar("duty_factor_slow", &GaitDesc::duty_factor_slow),
        scalar("duty_factor_fast", &GaitDesc::duty_factor_fast),
        scalar("stride_scale", &GaitDesc::stride_scale),
        scalar("step_height_scale", &GaitDesc::step_height_scale),
        scalar("tempo_min_hz", &GaitDesc::tempo_min_hz),
        scalar("tempo_max_hz", &GaitDesc::tempo_max_hz),
        scalar("feet_spacing_scale", &GaitDesc::feet_spacing_scale),
        scalar("stand_speed_mps", &GaitDesc::stand_speed_mps),
    };
    return f;
}

std::string text(const char* s) { return s ? s : ""; }

}  // namespace

tarsus_obstacle_desc obstacleDesc(const py::kwargs& kwargs, Storage& storage) {
    tarsus_obstacle_desc d;
    check(tarsus_obstacle_desc_init(&d, sizeof d));
    apply(obstacleFields(), d, kwargs, "add_obstacle",
          {"mesh_positions", "mesh_triangles", "path_ws"});
    if (kwargs.contains("mesh_positions"))
        d.mesh_positions =
            points(storage, kwargs["mesh_positions"], d.mesh_vertex_count, "mesh_positions");
    if (kwargs.contains("mesh_triangles")) {
        const auto a = py::array_t<uint32_t, py::array::c_style | py::array::forcecast>::ensure(
            kwargs["mesh_triangles"]);
        if (!a || a.ndim() != 2 || a.shape(1) != 3)
            throw py::value_error("mesh_triangles: expected an (m, 3) array of vertex indices");
        d.mesh_triangle_count = uint32_t(a.shape(0));
        d.mesh_indices = storage.indices.emplace_back(a.data(), a.data() + a.size()).data();
    }
    if (kwargs.contains("path_ws"))
        d.path_ws = points(storage, kwargs["path_ws"], d.path_point_count, "path_ws");
    return d;
}

tarsus_crowd_desc crowdDesc(const py::kwargs& kwargs) {
    tarsus_crowd_desc d;
    check(tarsus_crowd_desc_init(&d, sizeof d));
    apply(crowdFields(), d, kwargs, "Crowd");
    return d;
}

tarsus_spawn_desc spawnDesc(const py::kwargs& kwargs) {
    tarsus_spawn_desc d;
    check(tarsus_spawn_desc_init(&d, sizeof d));
    apply(spawnFields(), d, kwargs, "spawn");
    return d;
}

py::dict creatureDict(const tarsus_creature* creature) {
    tarsus_creature_desc c{};
    c.struct_size = sizeof c;
    check(tarsus_creature_get_desc(creature, &c));
    py::dict d = toDict(creatureFields(), c);
    d["name"] = text(c.name);
    d["default_gait"] = text(c.default_gait);
    py::list parts;
    for (uint32_t i = 0; i < c.body_part_count; ++i)
        parts.append(toDict(partFields(), c.body_parts[i]));
    d["body_parts"] = parts;
    py::list legs;
    for (uint32_t i = 0; i < c.leg_count; ++i) {
        const tarsus_leg_desc& l = c.legs[i];
        py::dict leg = toDict(legFields(), l);
        leg["name"] = text(l.name);
        py::list segments;
        for (uint32_t k = 0; k < l.segment_count; ++k) {
            py::dict s = toDict(segmentFields(), l.segments[k]);
            s["joint"] = toDict(jointFields(), l.segments[k].joint);
            segments.append(s);
        }
        leg["segments"] = segments;
        legs.append(leg);
    }
    d["legs"] = legs;
    return d;
}

CreatureHandle creatureFromDict(const py::dict& dict) {
    Storage storage;
    tarsus_creature_desc c;
    check(tarsus_creature_desc_init(&c, sizeof c));
    apply(creatureFields(), c, dict, "creature", {"name", "default_gait", "body_parts", "legs"});
    if (dict.contains("name")) c.name = storage.keep(py::cast<std::string>(dict["name"]));
    if (dict.contains("default_gait"))
        c.default_gait = storage.keep(py::cast<std::string>(dict["default_gait"]));
    if (dict.contains("body_parts")) {
        for (py::handle p : py::reinterpret_borrow<py::list>(dict["body_parts"])) {
            tarsus_body_part_desc part;
            tarsus_body_part_desc_init(&part);
            apply(partFields(), part, asDict(p, "body_parts[]"), "body_parts[]");
            storage.parts.push_back(part);
        }
        c.body_parts = storage.parts.data();
        c.body_part_count = uint32_t(storage.parts.size());
    }
    if (dict.contains("legs")) {
        for (py::handle l : py::reinterpret_borrow<py::list>(dict["legs"])) {
            const py::dict ld = asDict(l, "legs[]");
            tarsus_leg_desc leg;
            tarsus_leg_desc_init(&leg);
            apply(legFields(), leg, ld, "legs[]", {"name", "segments"});
            if (ld.contains("name")) leg.name = storage.keep(py::cast<std::string>(ld["name"]));
            auto& segments = storage.segments.emplace_back();
            if (ld.contains("segments"))
                for (py::handle s : py::reinterpret_borrow<py::list>(ld["segments"])) {
                    const py::dict sd = asDict(s, "legs[].segments[]");
                    tarsus_segment_desc seg;
                    tarsus_segment_desc_init(&seg);
                    apply(segmentFields(), seg, sd, "legs[].segments[]", {"joint"});
                    if (sd.contains("joint"))
                        apply(jointFields(), seg.joint, asDict(sd["joint"], "joint"),
                              "legs[].segments[].joint");
                    segments.push_back(seg);
                }
            leg.segments = segments.data();
            leg.segment_count = uint32_t(segments.size());
            storage.legs.push_back(leg);
        }
        c.legs = storage.legs.data();
        c.leg_count = uint32_t(storage.legs.size());
    }
    tarsus_creature* out = nullptr;
    check(tarsus_creature_create(&c, &out));
    return CreatureHandle(out);
}

py::dict gaitDict(const tarsus_gait* gait) {
    tarsus_gait_desc g{};
    g.struct_size = sizeof g;
    check(tarsus_gait_get_desc(gait, &g));
    py::dict d = toDict(gaitFields(), g);
    d["name"] = text(g.name);
    py::list offsets;
    for (uint32_t i = 0; i < g.phase_offset_count; ++i) offsets.append(g.phase_offsets[i]);
    d["phase_offsets"] = offsets;
    return d;
}

GaitHandle gaitFromDict(const py::dict& dict) {
    tarsus_gait_desc g;
    check(tarsus_gait_desc_init(&g, sizeof g));
    apply(gaitFields(), g, dict, "gait", {"name", "phase_offsets"});
    std::string name;
    std::vector<float> offsets;
    if (dict.contains("name")) {
        name = py::cast<std::string>(dict["name"]);
        g.name = name.c_str();
    }
    if (dict.contains("phase_offsets")) {
        offsets = py::cast<std::vector<float>>(dict["phase_offsets"]);
        g.phase_offsets = offsets.data();
        g.phase_offset_count = uint32_t(offsets.size());
    }
    tarsus_gait* out = nullptr;
    check(tarsus_gait_create(&g, &out));
    return GaitHandle(out);
}

}  // namespace tarsus::python
