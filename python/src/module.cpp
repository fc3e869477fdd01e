// tarsus._tarsus: the module, its error type, worlds, creatures and gaits.

#include "bindings.h"

namespace tarsus::python {
namespace {

// tarsus.Error; a plain pointer, never released: a static py::object would be released
// after the interpreter has gone.
PyObject* g_error_type = nullptr;

}  // namespace

void registerError(py::module_& m) {
    g_error_type = PyErr_NewExceptionWithDoc(
        "tarsus.Error",
        "A failed tarsus call: str(e) is the one-line message, e.status the C API's status name.",
        PyExc_RuntimeError, nullptr);
    if (!g_error_type) throw py::error_already_set();
    m.attr("Error") = py::reinterpret_borrow<py::object>(g_error_type);
}

void check(tarsus_status status) {
    if (status == TARSUS_OK) return;
    const auto type = py::reinterpret_borrow<py::object>(g_error_type);
    py::object error = type(std::string(tarsus_last_error()));
    error.attr("status") = tarsus_status_name(status);
    PyErr_SetObject(g_error_type, error.ptr());
    throw py::error_already_set();
}

py::array_t<float> floatArray(size_t n, size_t k) {
    return py::array_t<float>({py::ssize_t(n), py::ssize_t(k)});
}

namespace {

// (vertices, 3) float32 and (triangles, 3) uint32 arrays of any layout, as C arrays.
struct Triangles {
    py::array_t<float, py::array::c_style | py::array::forcecast> positions;
    py::array_t<uint32_t, py::array::c_style | py::array::forcecast> indices;
};

Triangles triangles(const py::object& positions, const py::object& indices) {
    Triangles t{py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(positions),
                py::array_t<uint32_t, py::array::c_style | py::array::forcecast>::ensure(indices)};
    if (!t.positions || t.positions.ndim() != 2 || t.positions.shape(1) != 3)
        throw py::value_error("positions: expected an (n, 3) array of numbers");
    if (!t.indices || t.indices.ndim() != 2 || t.indices.shape(1) != 3)
        throw py::value_error("triangles: expected an (m, 3) array of vertex indices");
    return t;
}

uint32_t count(py::ssize_t n, const char* what) {
    if (n > py::ssize_t(UINT32_MAX)) throw py::value_error(std::string(what) + ": too many");
    return uint32_t(n);
}

}  // namespace

void bindWorld(py::module_& m) {
    py::class_<World>(m, "World",
                      "The terrain and obstacles creatures walk on (world space: y up, meters).")
        .def_static(
            "from_triangles",
            [](const py::object& positions, const py::object& tris, const py::object& tags) {
                const Triangles t = triangles(positions, tris);
                py::array_t<uint8_t, py::array::c_style | py::array::forcecast> tag_array;
                if (!tags.is_none()) {
                    tag_array =
                        py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(
                            tags);
                    if (!tag_array || tag_array.ndim() != 1 ||
                        tag_array.shape(0) != t.indices.shape(0))
                        throw py::value_error("tags: expected one value per triangle");
                }
                tarsus_world* w = nullptr;
                check(tarsus_world_create(t.positions.data(),
                                          count(t.positions.shape(0), "positions"),
                                          t.indices.data(), count(t.indices.shape(0), "triangles"),
                                          tags.is_none() ? nullptr : tag_array.data(), &w));
                return World{WorldHandle(w)};
            },
            py::arg("positions"), py::arg("triangles"), py::arg("tags") = py::none(),
            "A world whose terrain is these triangles: positions (n, 3), triangles (m, 3) "
            "vertex indices, counter-clockwise seen from above; tags (m,) 0 walkable, 1 "
            "forbidden, or None.")
        .def_static(
            "load",
            [](const std::string& path, const std::string& up, float scale) {
                if (up != "y" && up != "z")
                    throw py::value_error("up: expected \"y\" or \"z\", got \"" + up + "\"");
                tarsus_world* w = nullptr;
                check(tarsus_world_load(path.c_str(), up == "z" ? TARSUS_UP_Z : TARSUS_UP_Y, scale,
                                        &w));
                return World{WorldHandle(w)};
            },
            py::arg("path"), py::arg("up") = "y", py::arg("scale") = 1.0f,
            "A world whose terrain is a mesh file (.obj .off .ply .stl).")
        .def_static(
            "generate",
            [](const std::string& kind, uint64_t seed, float size_m, int32_t cells) {
                tarsus_world* w = nullptr;
                check(tarsus_world_generate(kind.c_str(), seed, size_m, cells, &w));
                return World{WorldHandle(w)};
            },
            py::arg("kind") = "playground", py::arg("seed") = 1, py::arg("size_m") = 64.0f,
            py::arg("cells") = 256,
            "A procedural terrain: flat, hills, ramp, stairs, boulders, gaps or playground.")
        .def(
            "add_obstacle",
            [](World& w, const py::kwargs& kwargs) {
                Storage storage;
                const tarsus_obstacle_desc d = obstacleDesc(kwargs, storage);
                uint32_t id = 0;
                check(tarsus_world_add_obstacle(w.handle.get(), &d, &id));
                return id;
            },
            "Adds an obstacle; keywords are tarsus_obstacle_desc's fields (shape='box', "
            "half_extents_m=(1, 1, 1), position_ws=..., motion='path', path_ws=[...]...). "
            "Returns its id.")
        .def(
            "move_obstacle",
            [](World& w, uint32_t id, const py::object& position, const py::object& rotation) {
                float p[3], q[4];
                toFloats(position, p, "position_ws");
                toFloats(rotation, q, "rotation_ws");
                check(tarsus_world_move_obstacle(w.handle.get(), id, p, q));
            },
            py::arg("id"), py::arg("position_ws"),
            py::arg("rotation_ws") = py::make_tuple(0, 0, 0, 1),
            "Moves a moving obstacle to a position and a quaternion (x, y, z, w).")
        .def(
            "update", [](World& w, double t_s) { check(tarsus_world_update(w.handle.get(), t_s)); },
            py::arg("t_s"), "Evaluates every scripted motion at time t_s (seconds).")
        .def(
            "raycast",
            [](World& w, const py::object& origin, const py::object& direction,
               float max_distance_m) -> py::object {
                float o[3], d[3];
                toFloats(origin, o, "origin_ws");
                toFloats(direction, d, "direction_ws");
                tarsus_ray_hit hit{};
                hit.struct_size = sizeof hit;
                check(tarsus_world_raycast(w.handle.get(), o, d, max_distance_m, &hit));
                if (!hit.hit) return py::none();
                py::dict r;
                r["point_ws"] = py::make_tuple(hit.point_ws[0], hit.point_ws[1], hit.point_ws[2]);
                r["normal_ws"] =
                    py::make_tuple(hit.normal_ws[0], hit.normal_ws[1], hit.normal_ws[2]);
                r["distance_m"] = hit.distance_m;
                r["geometry_id"] = hit.geometry_id;
                r["tag"] = hit.tag == TARSUS_TAG_FORBIDDEN ? "forbidden" : "walkable";
                return py::object(std::move(r));
            },
            py::arg("origin_ws"), py::arg("direction_ws") = py::make_tuple(0, -1, 0),
            py::arg("max_distance_m") = 1e30f,
            "The first surface along a ray: a dict (point_ws, normal_ws, distance_m, "
            "geometry_id, tag), or None.");
}

void bindCreatureAndGait(py::module_& m) {
    py::class_<Creature>(m, "Creature", "A validated creature description (body, legs, limits).")
        .def_static(
            "load",
            [](const std::string& name_or_path) {
                tarsus_creature* c = nullptr;
                check(tarsus_creature_load(name_or_path.c_str(), &c));
                return Creature{CreatureHandle(c)};
            },
            py::arg("name_or_path"),
            "A creature file, or a shipped name ('spider') from the assets folder.")
        .def_static(
            "parse",
            [](const std::string& json, const std::string& label) {
                tarsus_creature* c = nullptr;
                check(tarsus_creature_parse(json.c_str(), label.c_str(), &c));
                return Creature{CreatureHandle(c)};
            },
            py::arg("json"), py::arg("label") = "creature", "A creature from JSON text.")
        .def_static(
            "from_dict", [](const py::dict& d) { return Creature{creatureFromDict(d)}; },
            py::arg("desc"), "A creature from a dict shaped as to_dict() returns.")
        .def(
            "to_dict", [](const Creature& c) { return creatureDict(c.handle.get()); },
            "Every field as a dict (C field names; nested legs, segments, joints).")
        .def(
            "save",
            [](const Creature& c, const std::string& path) {
                check(tarsus_creature_save(c.handle.get(), path.c_str()));
            },
            py::arg("path"), "Saves as a creature file, atomically.")
        .def_property_readonly(
            "name",
            [](const Creature& c) { return py::object(creatureDict(c.handle.get())["name"]); })
        .def_property_readonly("default_gait",
                               [](const Creature& c) {
                                   return py::object(creatureDict(c.handle.get())["default_gait"]);
                               })
        .def_property_readonly(
            "leg_span_m",
            [](const Creature& c) {
                float span = 0.0f;
                check(tarsus_creature_leg_span(c.handle.get(), &span));
                return span;
            },
            "Mean horizontal hip-to-rest-foot distance: the unit of gait lengths. unit: meter");

    py::class_<Gait>(m, "Gait", "A validated gait description (pattern, duty factor, stride...).")
        .def_static(
            "load",
            [](const std::string& name_or_path) {
                tarsus_gait* g = nullptr;
                check(tarsus_gait_load(name_or_path.c_str(), &g));
                return Gait{GaitHandle(g)};
            },
            py::arg("name_or_path"), "A gait file, or a shipped name ('tripod').")
        .def_static(
            "parse",
            [](const std::string& json, const std::string& label) {
                tarsus_gait* g = nullptr;
                check(tarsus_gait_parse(json.c_str(), label.c_str(), &g));
                return Gait{GaitHandle(g)};
            },
            py::arg("json"), py::arg("label") = "gait", "A gait from JSON text.")
        .def_static(
            "from_dict", [](const py::dict& d) { return Gait{gaitFromDict(d)}; }, py::arg("desc"),
            "A gait from a dict of tarsus_gait_desc's fields (missing ones: the defaults).")
        .def("to_dict", [](const Gait& g) { return gaitDict(g.handle.get()); })
        .def(
            "replace",
            [](const Gait& g, const py::kwargs& changes) {
                py::dict d = gaitDict(g.handle.get());
                for (const auto& [k, v] : changes) d[k] = v;
                return Gait{gaitFromDict(d)};
            },
            "A copy with some fields changed: gait.replace(stride_scale=1.0).")
        .def(
            "save",
            [](const Gait& g, const std::string& path) {
                check(tarsus_gait_save(g.handle.get(), path.c_str()));
            },
            py::arg("path"), "Saves as a gait file, atomically.");
}

}  // namespace tarsus::python

PYBIND11_MODULE(_tarsus, m) {
    using namespace tarsus::python;
    m.doc() = "tarsus: procedural locomotion of many-legged creatures (bindings of the C API)";
    registerError(m);
    m.attr("__version__") = tarsus_version();
    m.def(
        "assets_dir",
        []() {
            size_t length = 0;
            tarsus_status s = tarsus_assets_dir(nullptr, 0, &length);
            if (s != TARSUS_ERROR_BUFFER_TOO_SMALL) check(s);
            std::string dir(length + 1, '\0');
            check(tarsus_assets_dir(dir.data(), dir.size(), &length));
            dir.resize(length);
            return dir;
        },
        "The assets folder (creatures/, gaits/, scenes/, terrains/).");
    bindWorld(m);
    bindCreatureAndGait(m);
    bindCrowd(m);
}
