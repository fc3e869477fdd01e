#pragma once
// A rigged spider in another convention than tarsus's, written with tinygltf: Z-up
// armature in centimetres under a root node that turns it Y-up and scales it to metres
// (as exporters from other tools do), its front toward scene -Z, every bone's +Z (not
// +Y) along the bone, a twist bone on each leg's chain (coxa → coxa_twist → femur) and
// a roll bone beside it (tibia → tibia_roll, beside the toe), a head branch, and boxes
// skinned rigidly to each bone.

#include <tiny_gltf.h>

#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "tarsus/core/atomic_file.h"
#include "tarsus/core/math.h"

namespace tarsus::gltf::test {

struct TestRigOptions {
    bool skin = true;         ///< false: no skin at all
    bool zero_femur = false;  ///< the femur's head on the coxa's (a zero-length coxa)
};

class TestRigBuilder {
public:
    struct Bone {
        std::string name;
        int parent = -1;
        vec3 head_as{0.0f};  ///< armature space. unit: cm
        quat rot_as{1, 0, 0, 0};
        bool joint = true;
        bool boxed = false;  ///< a box skinned to it, from its head to `tail_as`
        vec3 tail_as{0.0f};
    };
    std::vector<Bone> bones;

    int add(const std::string& name, int parent, const vec3& head, const vec3& dir, float twist_rad,
            bool boxed, const vec3& tail) {
        Bone b;
        b.name = name;
        b.parent = parent;
        b.head_as = head;
        const vec3 z = glm::normalize(dir);
        const vec3 ref = std::abs(z.z) < 0.9f ? vec3(0, 0, 1) : vec3(0, 1, 0);
        const vec3 x = glm::normalize(glm::cross(ref, z));
        const vec3 y = glm::cross(z, x);
        b.rot_as = glm::normalize(glm::quat_cast(mat3(x, y, z)) *
                                  glm::angleAxis(twist_rad, vec3(0, 0, 1)));
        b.boxed = boxed;
        b.tail_as = tail;
        bones.push_back(b);
        return int(bones.size() - 1);
    }
};

/// The test rig's glTF bytes (.glb); empty if tinygltf could not write it.
inline std::string testRigGlb(const TestRigOptions& opt = {}) {
    TestRigBuilder r;
    const vec3 up(0, 0, 1);
    const int pelvis = r.add("Pelvis", -1, vec3(0, 0, 8), vec3(0, 1, 0), 0.3f, true, vec3(0, 3, 8));
    const int head =
        r.add("Head", pelvis, vec3(0, 3, 8.5f), vec3(0, 1, 0), 0.0f, true, vec3(0, 5, 8.5f));
    r.add("Head_end", head, vec3(0, 5, 8.5f), vec3(0, 1, 0), 0.0f, false, vec3(0));
    const float ys[4] = {3.0f, 1.0f, -1.0f, -3.0f};
    for (int i = 0; i < 4; ++i)
        for (int side = 0; side < 2; ++side) {
            const float sx = side == 0 ? 1.0f : -1.0f;
            const std::string id = std::string(side == 0 ? "A" : "B") + std::to_string(i + 1);
            const float y = ys[i];
            const vec3 h(sx * 2.5f, y, 8.0f);
            const vec3 cdir = glm::normalize(vec3(sx, 0.0f, 0.35f));
            const vec3 c = opt.zero_femur ? h : h + cdir * 3.0f;
            const vec3 k = c + vec3(sx * 4.5f, 0.5f * y, 4.0f);
            const vec3 f(sx * 14.0f, 2.2f * y, 0.0f);
            const int coxa = r.add("coxa_" + id, pelvis, h, cdir, 0.2f * float(i), true, c);
            const int twist =
                r.add("coxa_twist_" + id, coxa, h + cdir * 1.5f, cdir, 0.7f, false, vec3(0));
            const int femur = r.add("femur_" + id, twist, c, k - c, -0.4f, true, k);
            const int tibia = r.add("tibia_" + id, femur, k, f - k, 1.1f, true, f);
            r.add("tibia_roll_" + id, tibia, k + (f - k) * 0.5f, f - k, 0.5f, false, vec3(0));
            r.add("toe_" + id, tibia, f, f - k, 1.1f, false, vec3(0));
        }
    (void)up;
    // Scene transform of the armature: Z-up cm → Y-up m (-90 degrees about x, 0.01).
    const quat arm_r = glm::angleAxis(-kPi / 2, vec3(1, 0, 0));
    const float arm_s = 0.01f;
    auto toScene = [&](const vec3& p) { return arm_r * (p * arm_s); };

    tinygltf::Model m;
    m.asset.version = "2.0";
    m.asset.generator = "tarsus tests";
    m.buffers.emplace_back();
    tinygltf::Node arm;
    arm.name = "Armature";
    arm.rotation = {arm_r.x, arm_r.y, arm_r.z, arm_r.w};
    arm.scale = {arm_s, arm_s, arm_s};
    m.nodes.push_back(arm);
    const int base = 1;
    for (size_t i = 0; i < r.bones.size(); ++i) {
        const auto& b = r.bones[i];
        tinygltf::Node n;
        n.name = b.name;
        quat pr(1, 0, 0, 0);
        vec3 ph(0.0f);
        if (b.parent >= 0) {
            pr = r.bones[size_t(b.parent)].rot_as;
            ph = r.bones[size_t(b.parent)].head_as;
        }
        const vec3 t = glm::conjugate(pr) * (b.head_as - ph);
        const quat q = glm::normalize(glm::conjugate(pr) * b.rot_as);
        n.translation = {t.x, t.y, t.z};
        n.rotation = {q.x, q.y, q.z, q.w};
        m.nodes.push_back(n);
        if (b.parent >= 0)
            m.nodes[size_t(base + b.parent)].children.push_back(base + int(i));
        else
            m.nodes[0].children.push_back(base + int(i));
    }
    // Boxes skinned to their bones, in scene space at rest.
    std::vector<float> pos;
    std::vector<uint8_t> joints;
    std::vector<float> weights;
    std::vector<uint16_t> idx;
    for (size_t i = 0; i < r.bones.size(); ++i) {
        const auto& b = r.bones[i];
        if (!b.boxed) continue;
        const vec3 a = b.head_as, e = b.tail_as;
        const vec3 z = safeNormalize(e - a, vec3(0, 0, 1));
        const vec3 x = anyPerpendicular(z) * 0.4f, y = glm::cross(z, anyPerpendicular(z)) * 0.4f;
        const uint16_t v0 = uint16_t(pos.size() / 3);
        for (int c = 0; c < 8; ++c) {
            const vec3 p = ((c & 4) ? e : a) + ((c & 1) ? x : -x) + ((c & 2) ? y : -y);
            const vec3 s = toScene(p);
            pos.insert(pos.end(), {s.x, s.y, s.z});
            joints.insert(joints.end(), {uint8_t(i), 0, 0, 0});
            weights.insert(weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
        }
        const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                  {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
        for (const auto& f : faces)
            for (int k = 0; k < 3; ++k) idx.push_back(uint16_t(v0 + f[k]));
    }
    std::vector<float> ibm;
    for (size_t i = 0; i < r.bones.size(); ++i) {
        mat4 w = glm::mat4_cast(arm_r) * glm::scale(mat4(1.0f), vec3(arm_s)) *
                 glm::translate(mat4(1.0f), r.bones[i].head_as) * glm::mat4_cast(r.bones[i].rot_as);
        const mat4 inv = glm::inverse(w);
        for (int c = 0; c < 4; ++c)
            for (int k = 0; k < 4; ++k) ibm.push_back(inv[c][k]);
    }
    auto& buf = m.buffers[0].data;
    auto view = [&](const void* p, size_t bytes, int target) {
        buf.resize((buf.size() + 3) & ~size_t(3));
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = buf.size();
        v.byteLength = bytes;
        v.target = target;
        buf.insert(buf.end(), static_cast<const unsigned char*>(p),
                   static_cast<const unsigned char*>(p) + bytes);
        m.bufferViews.push_back(v);
        return int(m.bufferViews.size() - 1);
    };
    auto accessor = [&](int v, int ct, int type, size_t count, std::vector<double> lo = {},
                        std::vector<double> hi = {}) {
        tinygltf::Accessor a;
        a.bufferView = v;
        a.componentType = ct;
        a.type = type;
        a.count = count;
        a.minValues = lo;
        a.maxValues = hi;
        m.accessors.push_back(a);
        return int(m.accessors.size() - 1);
    };
    std::vector<double> lo(3, 1e30), hi(3, -1e30);
    for (size_t i = 0; i < pos.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], double(pos[i]));
        hi[i % 3] = std::max(hi[i % 3], double(pos[i]));
    }
    const size_t nv = pos.size() / 3;
    tinygltf::Primitive prim;
    prim.attributes["POSITION"] =
        accessor(view(pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv, lo, hi);
    if (opt.skin) {
        prim.attributes["JOINTS_0"] =
            accessor(view(joints.data(), joints.size(), TINYGLTF_TARGET_ARRAY_BUFFER),
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, nv);
        prim.attributes["WEIGHTS_0"] =
            accessor(view(weights.data(), weights.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, nv);
    }
    prim.indices =
        accessor(view(idx.data(), idx.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, idx.size());
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Material mat;
    mat.name = "chitin";
    mat.pbrMetallicRoughness.baseColorFactor = {0.3, 0.2, 0.1, 1.0};
    m.materials.push_back(mat);
    prim.material = 0;
    tinygltf::Mesh mesh;
    mesh.name = "spider_body";
    mesh.primitives.push_back(prim);
    m.meshes.push_back(mesh);
    tinygltf::Node mesh_node;
    mesh_node.name = "SpiderMesh";
    mesh_node.mesh = 0;
    if (opt.skin) {
        tinygltf::Skin skin;
        skin.name = "SpiderSkin";
        for (size_t i = 0; i < r.bones.size(); ++i) skin.joints.push_back(base + int(i));
        skin.inverseBindMatrices =
            accessor(view(ibm.data(), ibm.size() * 4, 0), TINYGLTF_COMPONENT_TYPE_FLOAT,
                     TINYGLTF_TYPE_MAT4, r.bones.size());
        skin.skeleton = 0;
        m.skins.push_back(skin);
        mesh_node.skin = 0;
    }
    m.nodes.push_back(mesh_node);
    tinygltf::Scene scene;
    scene.nodes = {0, int(m.nodes.size() - 1)};
    m.scenes.push_back(scene);
    m.defaultScene = 0;
    tinygltf::TinyGLTF w;
    std::ostringstream out;
    if (!w.WriteGltfSceneToStream(&m, out, false, true)) return {};
    return out.str();
}

/// The map of the test rig: body Pelvis, legs coxa > femur > tibia, foot toe.
inline std::string testRigMapJson() {
    std::string legs;
    for (int i = 0; i < 4; ++i)
        for (const char* s : {"A", "B"}) {
            const std::string id = s + std::to_string(i + 1);
            if (!legs.empty()) legs += ",\n";
            legs += "    {\"bones\": [\"coxa_" + id + "\", \"femur_" + id + "\", \"tibia_" + id +
                    "\"], \"foot\": \"toe_" + id + "\"}";
        }
    return "{\n  \"name\": \"rigspider\",\n  \"body\": \"Pelvis\",\n  \"up\": [0, 1, 0],\n"
           "  \"forward\": [0, 0, -1],\n  \"legs\": [\n" +
           legs + "\n  ]\n}\n";
}

}  // namespace tarsus::gltf::test
