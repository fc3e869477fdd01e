#pragma once
// The readers tarsus did not write, for the glTF tests: the Khronos glTF-Validator (run
// through node, see validate.mjs) and assimp (linked), with a sampler of a node's world
// position at a time from assimp's copy of the animation.

#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <catch2/catch.hpp>

#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "tarsus/core/math.h"

namespace tarsus::gltf::test {

struct Validation {
    int errors = -1;
    int warnings = -1;
    int animations = 0;
    bool skins = false;
    std::string text;  ///< the validator's line, for failure messages
};

/// Runs the Khronos validator on `path`. A missing node or validator fails the test
/// (CI installs both); it is never skipped.
inline Validation khronosValidate(const std::string& path) {
    const std::string cmd = std::string("\"") + TARSUS_NODE_EXECUTABLE + "\" \"" +
                            TARSUS_SOURCE_DIR + "/tests/gltf/validate.mjs\" \"" +
                            TARSUS_SOURCE_DIR + "/scripts/npm/node_modules/gltf-validator\" \"" +
                            path + "\" 2>&1";
    Validation v;
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p != nullptr);
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) v.text += buf;
    pclose(p);
    auto j = nlohmann::json::parse(v.text, nullptr, false);
    INFO("validator: " << v.text);
    REQUIRE(!j.is_discarded());
    REQUIRE(!j.contains("error"));
    v.errors = j.value("errors", -1);
    v.warnings = j.value("warnings", -1);
    v.animations = j.value("animationCount", 0);
    v.skins = j.value("hasSkins", false);
    return v;
}

/// A file read by assimp (no post-processing), with its nodes by name.
struct AssimpFile {
    std::unique_ptr<Assimp::Importer> importer;
    const aiScene* scene = nullptr;
    std::map<std::string, const aiNode*> nodes;
    std::map<std::string, const aiNodeAnim*> channels;
    size_t node_count = 0;  ///< every aiNode
    size_t bone_count = 0;  ///< bones summed over the meshes

    explicit AssimpFile(const std::string& path) : importer(std::make_unique<Assimp::Importer>()) {
        scene = importer->ReadFile(path, 0);
        INFO("assimp: " << importer->GetErrorString());
        REQUIRE(scene != nullptr);
        walk(scene->mRootNode);
        for (unsigned m = 0; m < scene->mNumMeshes; ++m) bone_count += scene->mMeshes[m]->mNumBones;
        if (scene->mNumAnimations > 0) {
            const aiAnimation* a = scene->mAnimations[0];
            for (unsigned c = 0; c < a->mNumChannels; ++c)
                channels[a->mChannels[c]->mNodeName.C_Str()] = a->mChannels[c];
        }
    }
    void walk(const aiNode* n) {
        ++node_count;
        nodes[n->mName.C_Str()] = n;
        for (unsigned i = 0; i < n->mNumChildren; ++i) walk(n->mChildren[i]);
    }
    double ticksPerSecond() const {
        const double t = scene->mNumAnimations ? scene->mAnimations[0]->mTicksPerSecond : 0.0;
        return t > 0.0 ? t : 1.0;
    }

    // The node's local transform at time t_s from assimp's keys (lerp, slerp).
    aiMatrix4x4 local(const aiNode* n, double t_s) const {
        const auto it = channels.find(n->mName.C_Str());
        if (it == channels.end()) return n->mTransformation;
        const aiNodeAnim* c = it->second;
        aiVector3D s0, p0;
        aiQuaternion r0;
        n->mTransformation.Decompose(s0, r0, p0);
        const double t = t_s * ticksPerSecond();
        auto vec = [&](const aiVectorKey* k, unsigned count, aiVector3D fallback) {
            if (count == 0) return fallback;
            if (t <= k[0].mTime) return k[0].mValue;
            for (unsigned i = 0; i + 1 < count; ++i)
                if (t < k[i + 1].mTime) {
                    const float u = float((t - k[i].mTime) / (k[i + 1].mTime - k[i].mTime));
                    return k[i].mValue + (k[i + 1].mValue - k[i].mValue) * u;
                }
            return k[count - 1].mValue;
        };
        auto rot = [&](const aiQuatKey* k, unsigned count, aiQuaternion fallback) {
            if (count == 0) return fallback;
            if (t <= k[0].mTime) return k[0].mValue;
            for (unsigned i = 0; i + 1 < count; ++i)
                if (t < k[i + 1].mTime) {
                    const float u = float((t - k[i].mTime) / (k[i + 1].mTime - k[i].mTime));
                    aiQuaternion q;
                    aiQuaternion::Interpolate(q, k[i].mValue, k[i + 1].mValue, u);
                    return q.Normalize();
                }
            return k[count - 1].mValue;
        };
        const aiVector3D p = vec(c->mPositionKeys, c->mNumPositionKeys, p0);
        const aiQuaternion r = rot(c->mRotationKeys, c->mNumRotationKeys, r0);
        const aiVector3D s = vec(c->mScalingKeys, c->mNumScalingKeys, s0);
        return aiMatrix4x4(s, r, p);
    }

    /// World transform of a node at time t_s.
    aiMatrix4x4 transform(const std::string& name, double t_s) const {
        const auto it = nodes.find(name);
        INFO("node " << name);
        REQUIRE(it != nodes.end());
        aiMatrix4x4 m;
        for (const aiNode* n = it->second; n; n = n->mParent) m = local(n, t_s) * m;
        return m;
    }
    /// World position of a node's point `p_ls` (default its origin) at time t_s. unit: meter
    vec3 position(const std::string& name, double t_s, const vec3& p_ls = vec3(0.0f)) const {
        const aiVector3D p = transform(name, t_s) * aiVector3D(p_ls.x, p_ls.y, p_ls.z);
        return vec3(p.x, p.y, p.z);
    }
};

}  // namespace tarsus::gltf::test
