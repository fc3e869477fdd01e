#pragma once
// Internal. What the recorder keeps per creature: a template (how a kind of creature
// becomes glTF nodes, meshes and skins, and its nodes' local transforms for a pose) and
// one track per node, whose channels store samples only once they start to vary.

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "glb_builder.h"
#include "tarsus/core/math.h"
#include "tarsus/locomotion/crowd.h"

namespace tarsus::gltf {

/// A node of a creature instance, at rest (the bind pose).
struct SkelNode {
    std::string name;                ///< without the instance's prefix
    int parent = -1;                 ///< index in the same list (parents come first); -1: a root
    vec3 t{0.0f};                    ///< local translation. unit: meter
    quat r{1.0f, 0.0f, 0.0f, 0.0f};  ///< local rotation
    vec3 s{1.0f};                    ///< local scale
    int mesh = -1;                   ///< template mesh slot drawn at this node (rig copies), or -1
    int skin = -1;                   ///< template skin slot of that mesh, or -1
};

/// Data a template builds once per file and shares between its instances.
struct EmitCache {
    bool built = false;
    std::vector<int> ids;  ///< accessor, material or mesh indices, as the template lays out
};

class CreatureTemplate {
public:
    virtual ~CreatureTemplate() = default;
    /// The nodes of one instance, parents first.
    const std::vector<SkelNode>& nodes() const { return nodes_; }
    /// Local translation and rotation of every node for this pose (t and r sized like
    /// nodes()); nodes the walk does not move get their rest values.
    virtual void sample(const loco::PoseView& pose, std::span<vec3> t, std::span<quat> r) const = 0;
    /// Adds one instance's meshes, skins and mesh-only nodes; its skeleton nodes are
    /// already in the model from `first_node` on, in nodes() order. New scene roots go
    /// to `roots`. Returns the number of skin joints it added.
    virtual size_t emit(GlbBuilder& b, EmitCache& cache, const std::string& prefix, int first_node,
                        std::vector<int>& roots) const = 0;

protected:
    std::vector<SkelNode> nodes_;
};

/// Samples of one channel, stored only once a sample differs from the first (a still
/// channel costs nothing per frame). Rotations are kept sign-continuous.
template <class T>
struct Channel {
    T first{};
    std::vector<T> values;  ///< every sample since the first, once it varies; else empty
    uint32_t count = 0;

    bool varying() const { return !values.empty(); }
    T at(uint32_t i) const { return values.empty() ? first : values[i]; }
    void push(T v);
    /// Capacity reserved when the channel starts to vary (0: grow as needed).
    uint32_t hint = 0;
    size_t bytes() const { return values.capacity() * sizeof(T); }
};

/// Samples closer than this to the first are "the same": 10 µm, 10 µrad. A bone's
/// length as measured between solved joints wanders by a few µm (float rounding in the
/// solver); keeping that noise would double the file for nothing.
inline constexpr float kStillEpsilon = 1e-5f;

template <>
inline void Channel<vec3>::push(vec3 v) {
    if (count > 0 && values.empty() && glm::length(v - first) > kStillEpsilon) {
        values.reserve(std::max<size_t>(hint, count + 1));
        values.assign(count, first);
    }
    if (count == 0) first = v;
    if (!values.empty()) values.push_back(v);
    ++count;
}

template <>
inline void Channel<quat>::push(quat v) {
    if (count > 0) {
        const quat& prev = values.empty() ? first : values.back();
        if (glm::dot(prev, v) < 0.0f) v = -v;
        const quat d = v - first;
        if (values.empty() && glm::dot(d, d) > kStillEpsilon * kStillEpsilon) {
            values.reserve(std::max<size_t>(hint, count + 1));
            values.assign(count, first);
        }
    } else {
        first = v;
    }
    if (!values.empty()) values.push_back(v);
    ++count;
}

/// A creature's recorded samples: one translation and one rotation channel per node.
struct CreatureTrack {
    loco::CreatureId id = loco::kNoCreature;
    std::string name;  ///< instance prefix, e.g. "spider_3"
    std::shared_ptr<const CreatureTemplate> tmpl;
    uint32_t first_frame = 0;  ///< index of its first frame in the recording
    uint32_t frames = 0;       ///< frames recorded (consecutive)
    std::vector<Channel<vec3>> t;
    std::vector<Channel<quat>> r;
};

/// Rest transforms of nodes (parents first) composed into model space.
std::vector<mat4> restGlobals(const std::vector<SkelNode>& nodes);
mat4 composeTrs(const vec3& t, const quat& r, const vec3& s);
/// `m` with its last row exactly (0, 0, 0, 1), as glTF requires of skin matrices.
inline mat4 exactAffine(mat4 m) {
    m[0][3] = m[1][3] = m[2][3] = 0.0f;
    m[3][3] = 1.0f;
    return m;
}

}  // namespace tarsus::gltf
