#pragma once
// Internal. What a loaded rig and a binding hold.

#include <tiny_gltf.h>

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "recording.h"
#include "tarsus/gltf/rig.h"

namespace tarsus::gltf {

struct Rig::Data {
    std::string path;
    std::string label;      ///< the file name, for messages
    tinygltf::Model model;  ///< as loaded (images kept encoded)
    /// The nodes of the scene, parents first; SkelNode::mesh / skin are the model's
    /// indices. Every index the public API takes is into this list.
    std::vector<SkelNode> nodes;
    std::vector<int> source;       ///< model node index of each node
    std::vector<int> ordered;      ///< node index of each model node (-1: not in the scene)
    std::vector<mat4> rest_world;  ///< scene-space rest transform of each node
    std::vector<uint8_t> joint;    ///< 1 for skin joints
    std::unordered_map<std::string, size_t> by_name;  ///< first node of each name
    /// Skinned vertices at rest in scene space, each with its heaviest joint (node).
    struct Vertex {
        vec3 p_ws{0.0f};
        int node = -1;
    };
    std::vector<Vertex> vertices;
};

struct RigBinding::Data {
    std::shared_ptr<const Rig::Data> rig;
    loco::CreatureDesc creature;
    std::vector<std::string> notes;
    int body = -1;                             ///< body node
    quat body_offset{1.0f, 0.0f, 0.0f, 0.0f};  ///< conj(body frame) * rig body rotation
    struct Leg {
        std::vector<int> bones;     ///< driven nodes, hip first
        std::vector<quat> offsets;  ///< conj(tarsus-convention rest frame) * rig rotation
    };
    std::vector<Leg> legs;
};

/// World rotation (columns normalised) and uniform scale of a rest transform; false
/// when the scale is not uniform (within 1e-3) or the matrix is degenerate.
bool rotationScale(const mat4& m, quat& r, float& s);

}  // namespace tarsus::gltf

namespace tarsus::gltf {

/// Reads accessor `index` as floats (normalised integers scaled as glTF says), `comps`
/// per element, checking every bound. Errors say what is wrong with it.
Status readAccessor(const tinygltf::Model& m, int index, std::vector<float>& out, int& comps);

}  // namespace tarsus::gltf
