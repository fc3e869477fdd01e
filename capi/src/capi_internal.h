#pragma once
// What the C API's source files share: the handle structs behind the opaque pointers of
// tarsus/c/tarsus.h, the error channel (a thread-local message and a status code), the
// guard that keeps every C++ exception on this side of the boundary, and the rules for
// structs that carry a struct_size.

#include <cstddef>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "tarsus/c/tarsus.h"
#include "tarsus/core/math.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/gait_desc.h"
#include "tarsus/locomotion/morphology.h"
#include "tarsus/world/world.h"

namespace tarsus::capi {

/// A world and whether it changed since its last commit. Shared by the tarsus_world
/// handle and every crowd on it, so that the world lives as long as the last of them.
struct WorldState {
    world::World world;
    bool dirty = true;  ///< changed (terrain, obstacles, motion) since the last commit
    /// Makes the changes visible to queries; every query path (spawn, step, raycast)
    /// calls it, so the C API has no commit of its own.
    void commitIfDirty() {
        if (dirty) world.commit();
        dirty = false;
    }
};

}  // namespace tarsus::capi

struct tarsus_world {
    std::shared_ptr<tarsus::capi::WorldState> state;
};

struct tarsus_creature {
    tarsus::loco::CreatureDesc desc;  ///< validated
    // The C view of desc that tarsus_creature_get_desc hands out (pointers into desc).
    std::vector<tarsus_body_part_desc> parts;
    std::vector<std::vector<tarsus_segment_desc>> segments;
    std::vector<tarsus_leg_desc> legs;
};

struct tarsus_gait {
    tarsus::loco::GaitDesc desc;  ///< validated
};

struct tarsus_crowd {
    std::shared_ptr<tarsus::capi::WorldState> world;
    std::unique_ptr<tarsus::loco::Crowd> crowd;
};

namespace tarsus::capi {

/// Records "FUNCTION: message" as this thread's last error and returns `status`.
/// Never throws (out of memory leaves a fixed message).
tarsus_status fail(tarsus_status status, const char* function, const std::string& message) noexcept;

/// Runs `body` (returning a tarsus_status), turning any exception into an error status.
template <class Body>
tarsus_status guard(const char* function, Body&& body) noexcept {
    try {
        return body();
    } catch (const std::bad_alloc&) {
        return fail(TARSUS_ERROR_OUT_OF_MEMORY, function, "out of memory");
    } catch (const std::exception& e) {
        return fail(TARSUS_ERROR_INTERNAL, function, e.what());
    } catch (...) {
        return fail(TARSUS_ERROR_INTERNAL, function, "unknown exception");
    }
}

/// The size of T through `field`: the smallest struct_size accepted for a struct whose
/// first version ended with `field`. Fields appended later keep this minimum as it is.
#define TARSUS_SIZE_THROUGH(T, field) (offsetof(T, field) + sizeof(T::field))

/// "(1, nan, 3)" for messages.
std::string formatVec(const float* v, int n);
/// "0.25", "nan" for messages.
std::string formatFloat(float v);

/// Reads the caller's versioned input struct over `out`, which holds the defaults: the
/// first in->struct_size bytes, so fields the caller's header lacks keep them.
template <class T>
tarsus_status readSized(const char* function, const char* what, const T* in, size_t min_size,
                        T& out) {
    if (in == nullptr)
        return fail(TARSUS_ERROR_NULL_ARGUMENT, function, std::string(what) + " is NULL");
    if (in->struct_size < min_size)
        return fail(TARSUS_ERROR_INVALID_ARGUMENT, function,
                    std::string(what) + ".struct_size: must be at least " +
                        std::to_string(min_size) + " (set it to sizeof the struct), got " +
                        std::to_string(in->struct_size));
    std::memcpy(static_cast<void*>(&out), in,
                in->struct_size < sizeof(T) ? in->struct_size : sizeof(T));
    out.struct_size = sizeof(T);
    return TARSUS_OK;
}

/// Writes `full` into the caller's versioned output struct: at most out->struct_size
/// bytes; bytes of fields this library does not know (a newer header) are zeroed;
/// struct_size becomes the number of bytes filled.
template <class T>
tarsus_status writeSized(const char* function, const char* what, T* out, size_t min_size, T full) {
    if (out == nullptr)
        return fail(TARSUS_ERROR_NULL_ARGUMENT, function, std::string(what) + " is NULL");
    const size_t size = out->struct_size;
    if (size < min_size)
        return fail(TARSUS_ERROR_INVALID_ARGUMENT, function,
                    std::string(what) + ".struct_size: must be at least " +
                        std::to_string(min_size) + " (set it to sizeof the struct), got " +
                        std::to_string(size));
    const size_t filled = size < sizeof(T) ? size : sizeof(T);
    full.struct_size = filled;
    std::memcpy(static_cast<void*>(out), &full, filled);
    if (size > sizeof(T))
        std::memset(reinterpret_cast<char*>(out) + sizeof(T), 0, size - sizeof(T));
    return TARSUS_OK;
}

/// Fills the defaults `full` into a struct of the caller's struct_size (an init call).
template <class T>
tarsus_status initSized(const char* function, T* out, size_t struct_size, size_t min_size, T full) {
    if (out == nullptr) return fail(TARSUS_ERROR_NULL_ARGUMENT, function, "desc is NULL");
    out->struct_size = struct_size;
    const tarsus_status s = writeSized(function, "desc", out, min_size, full);
    if (s == TARSUS_OK) out->struct_size = struct_size;
    return s;
}

inline vec3 toVec3(const float* v) { return vec3(v[0], v[1], v[2]); }
inline void fromVec3(const vec3& v, float* out) {
    out[0] = v.x;
    out[1] = v.y;
    out[2] = v.z;
}
inline void fromQuat(const quat& q, float* out) {
    out[0] = q.x;
    out[1] = q.y;
    out[2] = q.z;
    out[3] = q.w;
}
inline bool finite(const float* v, int n) {
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) return false;
    return true;
}

/// Fills a creature handle's C view from its (validated) description.
void buildCreatureView(tarsus_creature& creature);

}  // namespace tarsus::capi
