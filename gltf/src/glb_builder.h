#pragma once
// Internal. Packs arrays into the single buffer of a glTF model (4-byte aligned buffer
// views, accessors with the min/max the spec requires) and writes .glb or .gltf.
// The buffer's bytes are kept apart from the model until save(): tinygltf's GLB writer
// copies the buffer three times (into its own vector, a string stream, then out of it),
// which cost 0.7 s of a 0.9 s save of 34 MB here; save() lets tinygltf write the JSON
// only and puts the GLB container (header, JSON chunk, BIN chunk) around it itself.

#include <tiny_gltf.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tarsus/core/math.h"
#include "tarsus/core/result.h"

namespace tarsus::gltf {

class GlbBuilder {
public:
    GlbBuilder();

    tinygltf::Model model;           ///< everything but the buffer's bytes (see bin)
    std::vector<unsigned char> bin;  ///< the bytes of buffer 0

    /// Appends raw bytes as a buffer view (target 0, ARRAY_BUFFER or ELEMENT_ARRAY_BUFFER).
    int addView(const void* data, size_t bytes, int target = 0, int byte_stride = 0);
    int addAccessor(int view, size_t byte_offset, int component_type, int type, size_t count,
                    std::vector<double> min = {}, std::vector<double> max = {},
                    bool normalized = false);

    /// Vertex positions (with min/max), normals, tangents-free data.
    int addVec3(std::span<const vec3> v, bool min_max, int target = TINYGLTF_TARGET_ARRAY_BUFFER);
    /// Animation translations (no target, no min/max).
    int addVec3Output(std::span<const vec3> v) { return addVec3(v, false, 0); }
    /// Rotations as glTF (x, y, z, w).
    int addQuats(std::span<const quat> q);
    int addVec4(std::span<const vec4> v, int target = TINYGLTF_TARGET_ARRAY_BUFFER);
    /// Animation input times (min/max required). unit: second
    int addTimes(std::span<const float> t);
    int addMat4(std::span<const mat4> m);
    int addIndices(std::span<const uint32_t> indices);
    int addJoints(std::span<const uint16_t> joints4);  ///< 4 per vertex

    /// Bytes of the buffer so far.
    size_t bufferBytes() const { return bin.size(); }
    void reserve(size_t bytes) { bin.reserve(bytes); }

    /// Writes the file atomically: .glb binary, any other extension JSON (.gltf, the
    /// buffer embedded as a data URI). Consumes the buffer. Errors name the path.
    Status save(const std::string& path, size_t* bytes_written);
};

/// glTF stores rotations as (x, y, z, w).
inline std::vector<double> quatToGltf(const quat& q) { return {q.x, q.y, q.z, q.w}; }
inline std::vector<double> vec3ToGltf(const vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace tarsus::gltf
