#pragma once
// Shared by the Python module's sources: the handle wrappers, the error conversion and
// the dict <-> C struct conversions. The module binds the C API (tarsus/c/tarsus.h), so
// Python and C callers get the same checks and the same one-line messages; every failed
// call raises tarsus.Error with that message and its status name.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "tarsus/c/tarsus.h"

namespace tarsus::python {

namespace py = pybind11;

/// Raises tarsus.Error (message tarsus_last_error(), attribute `status`, e.g.
/// "TARSUS_ERROR_BAD_FILE") unless `status` is TARSUS_OK.
void check(tarsus_status status);
/// Registers tarsus.Error (a RuntimeError) in the module.
void registerError(py::module_& m);

template <class T, void (*Destroy)(T*)>
struct HandleDeleter {
    void operator()(T* p) const { Destroy(p); }
};
using WorldHandle =
    std::unique_ptr<tarsus_world, HandleDeleter<tarsus_world, tarsus_world_destroy>>;
using CreatureHandle =
    std::unique_ptr<tarsus_creature, HandleDeleter<tarsus_creature, tarsus_creature_destroy>>;
using GaitHandle = std::unique_ptr<tarsus_gait, HandleDeleter<tarsus_gait, tarsus_gait_destroy>>;
using CrowdHandle =
    std::unique_ptr<tarsus_crowd, HandleDeleter<tarsus_crowd, tarsus_crowd_destroy>>;

struct World {
    WorldHandle handle;
};
struct Creature {
    CreatureHandle handle;
};
struct Gait {
    GaitHandle handle;
};

/// Keeps the strings and arrays a C struct points to alive while it is used.
struct Storage {
    std::deque<std::string> strings;
    std::deque<std::vector<float>> floats;
    std::deque<std::vector<uint32_t>> indices;
    std::vector<tarsus_body_part_desc> parts;
    std::deque<std::vector<tarsus_segment_desc>> segments;
    std::vector<tarsus_leg_desc> legs;
    const char* keep(std::string s) { return strings.emplace_back(std::move(s)).c_str(); }
};

// Keyword arguments named after the C struct fields (enums also as names: shape="box",
// motion="path", tag="forbidden", ik_solver="two-bone"); unknown ones raise TypeError.
tarsus_obstacle_desc obstacleDesc(const py::kwargs& kwargs, Storage& storage);
tarsus_crowd_desc crowdDesc(const py::kwargs& kwargs);
tarsus_spawn_desc spawnDesc(const py::kwargs& kwargs);

// Creatures and gaits as dicts of their C fields (nested: body_parts, legs, segments,
// joint), and back; keys left out take the C API's defaults.
py::dict creatureDict(const tarsus_creature* creature);
CreatureHandle creatureFromDict(const py::dict& dict);
py::dict gaitDict(const tarsus_gait* gait);
GaitHandle gaitFromDict(const py::dict& dict);

/// A (n, k) float32 array, C-contiguous.
py::array_t<float> floatArray(size_t n, size_t k);
/// A float[N] from any sequence of N numbers (`what` names it in the TypeError).
template <size_t N>
void toFloats(py::handle value, float (&out)[N], const char* what) {
    const auto v = py::cast<std::vector<float>>(value);
    if (v.size() != N)
        throw py::value_error(std::string(what) + ": expected " + std::to_string(N) +
                              " numbers, got " + std::to_string(v.size()));
    for (size_t i = 0; i < N; ++i) out[i] = v[i];
}

void bindWorld(py::module_& m);
void bindCreatureAndGait(py::module_& m);
void bindCrowd(py::module_& m);

}  // namespace tarsus::python
