#include "native.h"

#include <cmath>

#include "solids.h"
#include "tarsus/locomotion/leg_ik.h"

namespace tarsus::gltf {

const char* legBoneName(size_t k, size_t n) {
    // Arthropod leg segments from the body out; fewer segments drop the small ones.
    static const char* const k2[] = {"femur", "tibia"};
    static const char* const k3[] = {"coxa", "femur", "tibia"};
    static const char* const k4[] = {"coxa", "femur", "tibia", "tarsus"};
    static const char* const k5[] = {"coxa", "trochanter", "femur", "tibia", "tarsus"};
    static const char* const k6[] = {"coxa", "trochanter", "femur", "patella", "tibia", "tarsus"};
    static const char* const* const kAll[] = {k2, k3, k4, k5, k6};
    if (n < 2 || n > 6 || k >= n) return "bone";
    return kAll[n - 2][k];
}

int addColorMaterial(GlbBuilder& b, const std::string& name, uint32_t rgba) {
    auto linear = [](uint32_t c) { return std::pow(double(c & 0xFFu) / 255.0, 2.2); };
    tinygltf::Material m;
    m.name = name;
    m.pbrMetallicRoughness.baseColorFactor = {linear(rgba), linear(rgba >> 8), linear(rgba >> 16),
                                              double((rgba >> 24) & 0xFFu) / 255.0};
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = 0.7;
    m.doubleSided = false;
    b.model.materials.push_back(m);
    return int(b.model.materials.size() - 1);
}

void alignFrames(std::span<const vec3> joints, std::span<const quat> frames, std::span<quat> out) {
    for (size_t k = 0; k < frames.size() && k + 1 < joints.size(); ++k) {
        const vec3 along = frames[k] * ik::kBoneAxis_ls;
        const vec3 d = joints[k + 1] - joints[k];
        const float len = glm::length(d);
        out[k] = len > kEpsilonLength ? glm::normalize(rotationBetween(along, d / len) * frames[k])
                                      : frames[k];
    }
}

namespace {

std::string cleanName(const std::string& s) {
    // '/' separates the levels of a node name.
    std::string out = s.empty() ? std::string("leg") : s;
    for (char& c : out)
        if (c == '/' || static_cast<unsigned char>(c) < 0x20) c = '_';
    return out;
}

class NativeTemplate final : public CreatureTemplate {
public:
    explicit NativeTemplate(const loco::CreatureDesc& d) : desc_(d) {
        const uint32_t ns = std::max<uint32_t>(1, d.body.segment_count);
        for (uint32_t k = 0; k < ns; ++k) {
            SkelNode n;
            n.name = ns == 1 ? "body" : "body_" + std::to_string(k);
            n.parent = k == 0 ? -1 : int(k - 1);
            if (k > 0) n.t = vec3(0.0f, 0.0f, -d.body.segment_spacing_m);
            nodes_.push_back(n);
        }
        for (const loco::LegDesc& leg : d.legs) {
            const size_t nb = leg.segments.size();
            std::vector<vec3> joints(nb + 1);
            std::vector<quat> frames(nb);
            loco::legRestPose(leg, joints, frames);
            const quat lf = loco::legFrame(leg);
            LegNodes ln;
            ln.hip = int(nodes_.size());
            const std::string leg_name = "leg_" + cleanName(leg.name);
            SkelNode hip;
            hip.name = leg_name;
            hip.parent = int(std::min<uint32_t>(leg.body_segment, ns - 1));
            hip.t = leg.hip_bs;
            hip.r = lf;
            nodes_.push_back(hip);
            for (size_t k = 0; k < nb; ++k) {
                SkelNode bone;
                bone.name = leg_name + "/" + legBoneName(k, nb);
                bone.parent = int(nodes_.size() - 1);
                bone.t = k == 0 ? vec3(0.0f) : vec3(0.0f, leg.segments[k - 1].length_m, 0.0f);
                bone.r = glm::normalize(glm::conjugate(k == 0 ? lf : frames[k - 1]) * frames[k]);
                nodes_.push_back(bone);
            }
            SkelNode tip;
            tip.name = leg_name + "/foot";
            tip.parent = int(nodes_.size() - 1);
            tip.t = vec3(0.0f, leg.segments.back().length_m, 0.0f);
            nodes_.push_back(tip);
            legs_.push_back(ln);
        }
    }

    void sample(const loco::PoseView& pose, std::span<vec3> t, std::span<quat> r) const override {
        for (size_t i = 0; i < nodes_.size(); ++i) {
            t[i] = nodes_[i].t;
            r[i] = nodes_[i].r;
        }
        const size_t ns =
            std::min<size_t>(pose.body.size(), std::max<uint32_t>(1, desc_.body.segment_count));
        for (size_t k = 0; k < ns; ++k) {
            const loco::BodyTransform& b = pose.body[k];
            if (k == 0) {
                t[0] = b.position_ws;
                r[0] = glm::normalize(b.orientation_ws);
            } else {
                const loco::BodyTransform& p = pose.body[k - 1];
                const quat inv = glm::conjugate(p.orientation_ws);
                t[k] = inv * (b.position_ws - p.position_ws);
                r[k] = glm::normalize(inv * b.orientation_ws);
            }
        }
        quat aligned[8];
        for (size_t i = 0; i < legs_.size() && i < pose.leg_count; ++i) {
            const loco::LegPoseView leg = pose.leg(i);
            const size_t nb = leg.frames_ws.size();
            if (nb == 0 || nb > 8 || leg.joints_ws.size() != nb + 1) continue;
            const uint32_t seg = std::min<uint32_t>(desc_.legs[i].body_segment, uint32_t(ns - 1));
            const loco::BodyTransform& b = pose.body[seg];
            const quat inv = glm::conjugate(b.orientation_ws);
            const int hip = legs_[i].hip;
            t[hip] = inv * (leg.joints_ws[0] - b.position_ws);
            r[hip] = glm::normalize(inv * leg.root_frame_ws);
            alignFrames(leg.joints_ws, leg.frames_ws, std::span<quat>(aligned, nb));
            for (size_t k = 0; k < nb; ++k) {
                const quat parent = k == 0 ? leg.root_frame_ws : aligned[k - 1];
                r[hip + 1 + k] = glm::normalize(glm::conjugate(parent) * aligned[k]);
                if (k > 0)
                    t[hip + 1 + k] =
                        vec3(0.0f, glm::length(leg.joints_ws[k] - leg.joints_ws[k - 1]), 0.0f);
            }
            t[hip + 1 + nb] =
                vec3(0.0f, glm::length(leg.joints_ws[nb] - leg.joints_ws[nb - 1]), 0.0f);
        }
    }

    size_t emit(GlbBuilder& b, EmitCache& cache, const std::string& prefix, int first_node,
                std::vector<int>& roots) const override {
        if (!cache.built) build(b, cache);
        // ids: [position, normal, joints, weights, indices, ibm, material]
        tinygltf::Primitive prim;
        prim.attributes["POSITION"] = cache.ids[0];
        prim.attributes["NORMAL"] = cache.ids[1];
        prim.attributes["JOINTS_0"] = cache.ids[2];
        prim.attributes["WEIGHTS_0"] = cache.ids[3];
        prim.indices = cache.ids[4];
        prim.material = cache.ids[6];
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        // One mesh object per instance (its data shared): readers that keep bones on the
        // mesh (assimp) would otherwise give every instance the last instance's skin.
        tinygltf::Mesh mesh;
        mesh.name = prefix + "/mesh";
        mesh.primitives.push_back(prim);
        b.model.meshes.push_back(mesh);
        tinygltf::Skin skin;
        skin.name = prefix + "/skin";
        skin.inverseBindMatrices = cache.ids[5];
        skin.skeleton = first_node;
        for (size_t i = 0; i < nodes_.size(); ++i) skin.joints.push_back(first_node + int(i));
        b.model.skins.push_back(skin);
        tinygltf::Node node;
        node.name = prefix + "/mesh";
        node.mesh = int(b.model.meshes.size() - 1);
        node.skin = int(b.model.skins.size() - 1);
        b.model.nodes.push_back(node);
        roots.push_back(int(b.model.nodes.size() - 1));
        return nodes_.size();
    }

private:
    struct LegNodes {
        int hip = 0;  ///< node of the hip frame; bones follow, then the foot's tip
    };

    void build(GlbBuilder& b, EmitCache& cache) const {
        const std::vector<mat4> globals = restGlobals(nodes_);
        SolidMesh m;
        for (const loco::BodyPartDesc& p : desc_.body.parts) {
            const uint32_t seg = std::min<uint32_t>(p.body_segment, uint32_t(globals.size() - 1));
            const mat4& g = globals[seg];
            m.addEllipsoid(vec3(g * vec4(p.center_bs, 1.0f)), mat3(g), p.radii_m, uint16_t(seg));
        }
        for (size_t i = 0; i < desc_.legs.size(); ++i) {
            const loco::LegDesc& leg = desc_.legs[i];
            const int hip = legs_[i].hip;
            for (size_t k = 0; k < leg.segments.size(); ++k) {
                const vec3 a = vec3(globals[hip + 1 + k][3]);
                const vec3 c = vec3(globals[hip + 2 + k][3]);
                m.addCapsule(a, c, leg.segments[k].radius_m, uint16_t(hip + 1 + k));
            }
        }
        std::vector<uint16_t> joints(m.vertexCount() * 4, 0);
        std::vector<vec4> weights(m.vertexCount(), vec4(1.0f, 0.0f, 0.0f, 0.0f));
        for (size_t v = 0; v < m.vertexCount(); ++v) joints[4 * v] = m.joints[v];
        std::vector<mat4> ibm(globals.size());
        for (size_t i = 0; i < globals.size(); ++i) ibm[i] = exactAffine(glm::inverse(globals[i]));
        cache.ids = {b.addVec3(m.positions, true),
                     b.addVec3(m.normals, false),
                     b.addJoints(joints),
                     b.addVec4(weights),
                     b.addIndices(m.indices),
                     b.addMat4(ibm),
                     addColorMaterial(b, desc_.name.empty() ? "creature" : desc_.name,
                                      desc_.body.color_rgba)};
        cache.built = true;
    }

    loco::CreatureDesc desc_;
    std::vector<LegNodes> legs_;
};

}  // namespace

std::shared_ptr<const CreatureTemplate> makeNativeTemplate(const loco::CreatureDesc& desc) {
    return std::make_shared<NativeTemplate>(desc);
}

}  // namespace tarsus::gltf
