#pragma once
// Internal. Packs arrays into the single buffer of a glTF model (4-byte aligned buffer
// views, accessors with the min/max the spec requires) and writes .glb or .gltf.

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

    tinygltf::Model model;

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
    size_t bufferBytes() const { return model.buffers[0].data.size(); }

    /// The file's bytes: binary glTF, or JSON with the buffer embedded as a data URI.
    std::string serialize(bool binary) const;
};

/// Writes `model` atomically: .glb binary, any other extension JSON (.gltf).
Status saveModel(const tinygltf::Model& model, const std::string& path, size_t* bytes_written);

/// glTF stores rotations as (x, y, z, w).
inline std::vector<double> quatToGltf(const quat& q) { return {q.x, q.y, q.z, q.w}; }
inline std::vector<double> vec3ToGltf(const vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace tarsus::gltf
