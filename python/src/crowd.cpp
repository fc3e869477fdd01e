// The Python module's crowds, poses and metrics. Poses are numpy arrays the C API writes
// into directly: crowd.pose(id) allocates them once, crowd.pose(id, out=pose) refills
// the same arrays without allocating (one copy, from the crowd's state into numpy).

#include <algorithm>
#include <array>
#include <optional>
#include <utility>

#include "bindings.h"

namespace tarsus::python {
namespace {

struct Crowd {
    CrowdHandle handle;
    py::object world;  ///< the World object, for Python's sake (the C API keeps it alive too)
};

// One creature's pose as numpy arrays (see tarsus_pose for each field).
struct Pose {
    py::array_t<float> body_positions_ws, body_rotations_ws;   // (S, 3), (S, 4)
    py::array_t<float> joint_positions_ws;                     // (J, 3)
    py::array_t<float> bone_rotations_ws, bone_rotations_ls;   // (B, 4)
    py::array_t<uint32_t> leg_joint_counts;                    // (L,)
    py::array_t<float> leg_root_rotations_ws, leg_targets_ws;  // (L, 4), (L, 3)
    py::array_t<float> leg_phases, leg_swing_progress;         // (L,)
    py::array_t<bool> leg_in_stance;                           // (L,)
};

tarsus_pose_layout layoutOf(const Crowd& c, tarsus_creature_id id) {
    tarsus_pose_layout l{};
    l.struct_size = sizeof l;
    check(tarsus_crowd_pose_layout(c.handle.get(), id, &l));
    return l;
}

Pose newPose(const tarsus_pose_layout& l) {
    Pose p;
    p.body_positions_ws = floatArray(l.body_segment_count, 3);
    p.body_rotations_ws = floatArray(l.body_segment_count, 4);
    p.joint_positions_ws = floatArray(l.joint_count, 3);
    p.bone_rotations_ws = floatArray(l.bone_count, 4);
    p.bone_rotations_ls = floatArray(l.bone_count, 4);
    p.leg_joint_counts = py::array_t<uint32_t>(py::ssize_t(l.leg_count));
    p.leg_root_rotations_ws = floatArray(l.leg_count, 4);
    p.leg_targets_ws = floatArray(l.leg_count, 3);
    p.leg_phases = py::array_t<float>(py::ssize_t(l.leg_count));
    p.leg_swing_progress = py::array_t<float>(py::ssize_t(l.leg_count));
    p.leg_in_stance = py::array_t<bool>(py::ssize_t(l.leg_count));
    return p;
}

// True when every array of `p` still has the shape `l` asks for (the caller may have
// replaced one).
bool fits(const Pose& p, const tarsus_pose_layout& l) {
    auto rows = [](const py::array& a, uint32_t n, py::ssize_t k) {
        return a.ndim() == (k ? 2 : 1) && a.shape(0) == py::ssize_t(n) && (!k || a.shape(1) == k) &&
               (a.flags() & py::array::c_style) && a.writeable();
    };
    return rows(p.body_positions_ws, l.body_segment_count, 3) &&
           rows(p.body_rotations_ws, l.body_segment_count, 4) &&
           rows(p.joint_positions_ws, l.joint_count, 3) &&
           rows(p.bone_rotations_ws, l.bone_count, 4) &&
           rows(p.bone_rotations_ls, l.bone_count, 4) && rows(p.leg_joint_counts, l.leg_count, 0) &&
           rows(p.leg_root_rotations_ws, l.leg_count, 4) &&
           rows(p.leg_targets_ws, l.leg_count, 3) && rows(p.leg_phases, l.leg_count, 0) &&
           rows(p.leg_swing_progress, l.leg_count, 0) && rows(p.leg_in_stance, l.leg_count, 0);
}

void readPose(const Crowd& c, tarsus_creature_id id, Pose& p, const tarsus_pose_layout& l) {
    tarsus_pose o{};
    o.struct_size = sizeof o;
    o.body_positions_ws = p.body_positions_ws.mutable_data();
    o.body_rotations_ws = p.body_rotations_ws.mutable_data();
    o.body_capacity = l.body_segment_count;
    o.joint_positions_ws = p.joint_positions_ws.mutable_data();
    o.joint_capacity = l.joint_count;
    o.bone_rotations_ws = p.bone_rotations_ws.mutable_data();
    o.bone_rotations_ls = p.bone_rotations_ls.mutable_data();
    o.bone_capacity = l.bone_count;
    o.leg_joint_counts = p.leg_joint_counts.mutable_data();
    o.leg_root_rotations_ws = p.leg_root_rotations_ws.mutable_data();
    o.leg_targets_ws = p.leg_targets_ws.mutable_data();
    o.leg_phases = p.leg_phases.mutable_data();
    o.leg_swing_progress = p.leg_swing_progress.mutable_data();
    // numpy's bool is one byte holding 0 or 1, which is what the C API writes.
    static_assert(sizeof(bool) == sizeof(uint8_t));
    o.leg_in_stance = reinterpret_cast<uint8_t*>(p.leg_in_stance.mutable_data());
    o.leg_capacity = l.leg_count;
    check(tarsus_crowd_read_pose(c.handle.get(), id, &o));
}

// The C API's NULL-handle error for a None creature or gait, raised by the C API itself.
const tarsus_creature* creatureOrNull(const py::object& o) {
    return o.is_none() ? nullptr : py::cast<const Creature&>(o).handle.get();
}
const tarsus_gait* gaitOrNull(const py::object& o) {
    return o.is_none() ? nullptr : py::cast<const Gait&>(o).handle.get();
}

template <size_t N>
std::array<float, N> vec(const py::object& v, const char* what) {
    float f[N];
    toFloats(v, f, what);
    std::array<float, N> a;
    std::copy(f, f + N, a.begin());
    return a;
}

}  // namespace

void bindCrowd(py::module_& m) {
    // Every metric once, by type: a field appended to tarsus_metrics is one line here.
    static constexpr std::pair<const char*, double tarsus_metrics::*> kReal[] = {
        {"stance_slide_mm_max", &tarsus_metrics::stance_slide_mm_max},
        {"stance_slide_mm_mean", &tarsus_metrics::stance_slide_mm_mean},
        {"penetration_mm_max", &tarsus_metrics::penetration_mm_max},
        {"penetration_vertical_mm_max", &tarsus_metrics::penetration_vertical_mm_max},
        {"ik_error_mm_p99", &tarsus_metrics::ik_error_mm_p99},
        {"ik_error_mm_max", &tarsus_metrics::ik_error_mm_max},
        {"distance_m", &tarsus_metrics::distance_m},
        {"joint_limit_beyond_2deg_share", &tarsus_metrics::joint_limit_beyond_2deg_share},
        {"joint_limit_deg_max", &tarsus_metrics::joint_limit_deg_max},
        {"leg_contact_share", &tarsus_metrics::leg_contact_share},
        {"foot_order_swap_share", &tarsus_metrics::foot_order_swap_share},
        {"vertical_accel_g_max", &tarsus_metrics::vertical_accel_g_max},
        {"goal_reached_share", &tarsus_metrics::goal_reached_share},
        {"progress_share", &tarsus_metrics::progress_share},
    };
    static constexpr std::pair<const char*, uint64_t tarsus_metrics::*> kCount[] = {
        {"overextension_count", &tarsus_metrics::overextension_count},
        {"footstep_failures", &tarsus_metrics::footstep_failures},
        {"steps_taken", &tarsus_metrics::steps_taken},
        {"nan_count", &tarsus_metrics::nan_count},
        {"body_overlap_pair_frames", &tarsus_metrics::body_overlap_pair_frames},
    };
    auto metrics = py::class_<tarsus_metrics>(m, "Metrics",
                                              "Quality metrics since the crowd's start or last "
                                              "reset (see tarsus_metrics for units).");
    for (const auto& [name, member] : kReal) metrics.def_readonly(name, member);
    for (const auto& [name, member] : kCount) metrics.def_readonly(name, member);
    metrics.def("to_dict", [](const tarsus_metrics& mt) {
        py::dict d;
        for (const auto& [name, member] : kReal) d[name] = mt.*member;
        for (const auto& [name, member] : kCount) d[name] = mt.*member;
        return d;
    });

    py::class_<Pose>(m, "Pose",
                     "A creature's pose as numpy arrays (legs in the creature's order, each "
                     "leg's joints hip first); quaternions are (x, y, z, w).")
        .def_readonly("body_positions_ws", &Pose::body_positions_ws)
        .def_readonly("body_rotations_ws", &Pose::body_rotations_ws)
        .def_readonly("joint_positions_ws", &Pose::joint_positions_ws)
        .def_readonly("bone_rotations_ws", &Pose::bone_rotations_ws)
        .def_readonly("bone_rotations_ls", &Pose::bone_rotations_ls)
        .def_readonly("leg_joint_counts", &Pose::leg_joint_counts)
        .def_readonly("leg_root_rotations_ws", &Pose::leg_root_rotations_ws)
        .def_readonly("leg_targets_ws", &Pose::leg_targets_ws)
        .def_readonly("leg_phases", &Pose::leg_phases)
        .def_readonly("leg_swing_progress", &Pose::leg_swing_progress)
        .def_readonly("leg_in_stance", &Pose::leg_in_stance)
        .def(
            "leg_joints",
            [](const Pose& p, size_t leg) {
                const auto counts = p.leg_joint_counts.unchecked<1>();
                if (leg >= size_t(counts.shape(0))) throw py::index_error("leg out of range");
                py::ssize_t first = 0;
                for (size_t i = 0; i < leg; ++i) first += counts(py::ssize_t(i));
                py::slice rows(first, first + counts(py::ssize_t(leg)), 1);
                return p.joint_positions_ws[py::make_tuple(rows, py::slice(0, 3, 1))];
            },
            py::arg("leg"), "The joints of one leg: a view into joint_positions_ws (no copy).");

    py::class_<Crowd>(m, "Crowd", "Creatures on a world, stepped together (in parallel).")
        .def(py::init([](py::object world, const py::kwargs& kwargs) {
                 const tarsus_crowd_desc d = crowdDesc(kwargs);
                 tarsus_world* w = world.is_none() ? nullptr : py::cast<World&>(world).handle.get();
                 tarsus_crowd* c = nullptr;
                 check(tarsus_crowd_create(w, &d, &c));
                 return Crowd{CrowdHandle(c), world};
             }),
             py::arg("world"),
             "Keywords are tarsus_crowd_desc's fields: seed, ik_iterations, ik_solver, "
             "trajectory_tests, quality_metrics, separation_gain, block_size, lod_*.")
        .def(
            "spawn",
            [](Crowd& c, const py::object& creature, const py::object& gait,
               const py::kwargs& kwargs) {
                const tarsus_spawn_desc at = spawnDesc(kwargs);
                tarsus_creature_id id = TARSUS_NO_CREATURE;
                check(tarsus_crowd_spawn(c.handle.get(), creatureOrNull(creature), gaitOrNull(gait),
                                         &at, &id));
                return id;
            },
            py::arg("creature"), py::arg("gait"),
            "Spawns a creature standing on the ground (keywords: position_ws, heading_rad, "
            "up_ws); returns its id.")
        .def(
            "remove",
            [](Crowd& c, tarsus_creature_id id) { check(tarsus_crowd_remove(c.handle.get(), id)); })
        .def(
            "set_goal",
            [](Crowd& c, tarsus_creature_id id, const py::object& goal) {
                check(tarsus_crowd_set_goal(c.handle.get(), id, vec<3>(goal, "goal_ws").data()));
            },
            py::arg("id"), py::arg("goal_ws"))
        .def(
            "set_path",
            [](Crowd& c, tarsus_creature_id id, const py::object& waypoints) {
                const auto a =
                    py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(
                        waypoints);
                if (!a || (a.size() > 0 && (a.ndim() != 2 || a.shape(1) != 3)))
                    throw py::value_error("waypoints_ws: expected an (n, 3) array of numbers");
                check(tarsus_crowd_set_path(c.handle.get(), id, a.size() ? a.data() : nullptr,
                                            a.size() ? uint32_t(a.shape(0)) : 0));
            },
            py::arg("id"), py::arg("waypoints_ws"))
        .def(
            "set_velocity",
            [](Crowd& c, tarsus_creature_id id, const py::object& velocity, float heading) {
                check(tarsus_crowd_set_velocity(c.handle.get(), id,
                                                vec<3>(velocity, "velocity_ws").data(), heading));
            },
            py::arg("id"), py::arg("velocity_ws"), py::arg("heading_rad"))
        .def("stop",
             [](Crowd& c, tarsus_creature_id id) { check(tarsus_crowd_stop(c.handle.get(), id)); })
        .def(
            "set_gait",
            [](Crowd& c, tarsus_creature_id id, const py::object& gait) {
                check(tarsus_crowd_set_gait(c.handle.get(), id, gaitOrNull(gait)));
            },
            py::arg("id"), py::arg("gait"))
        .def(
            "set_camera",
            [](Crowd& c, const py::object& camera) {
                check(tarsus_crowd_set_camera(c.handle.get(), vec<3>(camera, "camera_ws").data()));
            },
            py::arg("camera_ws"))
        .def(
            "step",
            [](Crowd& c, float dt_s, int frames) {
                if (frames < 0) throw py::value_error("frames: must be >= 0");
                tarsus_status s = TARSUS_OK;
                {
                    py::gil_scoped_release release;  // the step runs on TBB's workers
                    for (int i = 0; i < frames && s == TARSUS_OK; ++i)
                        s = tarsus_crowd_step(c.handle.get(), dt_s);
                }
                check(s);
            },
            py::arg("dt_s") = 1.0f / 60.0f, py::arg("frames") = 1,
            "Steps every creature `frames` times by dt_s seconds.")
        .def("__len__",
             [](const Crowd& c) {
                 uint32_t n = 0;
                 check(tarsus_crowd_count(c.handle.get(), &n));
                 return n;
             })
        .def("ids",
             [](const Crowd& c) {
                 uint32_t n = 0;
                 check(tarsus_crowd_ids(c.handle.get(), nullptr, 0, &n));
                 py::array_t<uint32_t> ids(n);
                 check(tarsus_crowd_ids(c.handle.get(), ids.mutable_data(), n, &n));
                 return ids;
             })
        .def(
            "bodies",
            [](const Crowd& c) {
                uint32_t n = 0;
                check(tarsus_crowd_count(c.handle.get(), &n));
                py::array_t<float> positions = floatArray(n, 3), rotations = floatArray(n, 4);
                check(tarsus_crowd_read_bodies(c.handle.get(), positions.mutable_data(),
                                               rotations.mutable_data(), n, &n));
                return py::make_tuple(positions, rotations);
            },
            "(positions (n, 3), rotations (n, 4)) of every creature's front body segment, "
            "in the order of ids().")
        .def(
            "state",
            [](const Crowd& c, tarsus_creature_id id) {
                tarsus_creature_state s{};
                s.struct_size = sizeof s;
                check(tarsus_crowd_creature_state(c.handle.get(), id, &s));
                static const char* kLod[] = {"full", "reduced", "coarse", "offscreen"};
                py::dict d;
                d["position_ws"] =
                    py::make_tuple(s.position_ws[0], s.position_ws[1], s.position_ws[2]);
                d["heading_rad"] = s.heading_rad;
                d["velocity_ws"] =
                    py::make_tuple(s.velocity_ws[0], s.velocity_ws[1], s.velocity_ws[2]);
                d["duty_factor"] = s.duty_factor;
                d["tempo_hz"] = s.tempo_hz;
                d["lod"] = s.lod >= 0 && s.lod <= 3 ? kLod[s.lod] : "?";
                d["steps_taken"] = s.steps_taken;
                return d;
            },
            py::arg("id"))
        .def(
            "pose",
            [](const Crowd& c, tarsus_creature_id id, std::optional<Pose*> out) -> py::object {
                const tarsus_pose_layout l = layoutOf(c, id);
                if (out && *out) {
                    if (!fits(**out, l))
                        throw py::value_error("out: its arrays do not have this creature's shapes");
                    readPose(c, id, **out, l);
                    return py::cast(*out, py::return_value_policy::reference);
                }
                Pose p = newPose(l);
                readPose(c, id, p, l);
                return py::cast(std::move(p));
            },
            py::arg("id"), py::arg("out") = py::none(),
            "The creature's pose; with out=pose (of the same creature) its arrays are "
            "filled again instead of new ones.")
        .def("metrics",
             [](const Crowd& c) {
                 tarsus_metrics m{};
                 m.struct_size = sizeof m;
                 check(tarsus_crowd_metrics(c.handle.get(), &m));
                 return m;
             })
        .def("reset_metrics", [](Crowd& c) { check(tarsus_crowd_reset_metrics(c.handle.get())); })
        .def("pose_hash", [](const Crowd& c) {
            uint64_t h = 0;
            check(tarsus_crowd_pose_hash(c.handle.get(), &h));
            return h;
        });
}

}  // namespace tarsus::python
