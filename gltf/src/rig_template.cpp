// A creature written with its rig's own nodes and meshes: the rig's buffers, images,
// materials and meshes are copied into the file once; every instance gets copies of
// the nodes, of the mesh objects (their data shared) and of the skins. Per frame, the
// driven bones get their world rotation from tarsus's frames (rig.h) and everything
// else its rest local transform.

#include "rig_template.h"

#include <algorithm>
#include <cstring>

#include "native.h"
#include "rig_data.h"

namespace tarsus::gltf {

namespace {

class RigTemplate final : public CreatureTemplate {
public:
    explicit RigTemplate(std::shared_ptr<const RigBinding> binding) : binding_(std::move(binding)) {
        const RigBinding::Data& b = binding_->data();
        nodes_ = b.rig->nodes;
        leg_.assign(nodes_.size(), -1);
        bone_.assign(nodes_.size(), -1);
        for (size_t l = 0; l < b.legs.size(); ++l)
            for (size_t k = 0; k < b.legs[l].bones.size(); ++k) {
                leg_[size_t(b.legs[l].bones[k])] = int(l);
                bone_[size_t(b.legs[l].bones[k])] = int(k);
            }
        world_r_.resize(nodes_.size());
        world_t_.resize(nodes_.size());
        world_s_.resize(nodes_.size());
    }

    // Not thread-safe (scratch arrays); the recorder samples on one thread.
    void sample(const loco::PoseView& pose, std::span<vec3> t, std::span<quat> r) const override {
        const RigBinding::Data& b = binding_->data();
        const bool has_body = !pose.body.empty();
        quat frames[8];
        for (size_t i = 0; i < nodes_.size(); ++i) {
            const SkelNode& n = nodes_[i];
            const int p = n.parent;
            const quat pr = p >= 0 ? world_r_[size_t(p)] : quat(1, 0, 0, 0);
            const vec3 pt = p >= 0 ? world_t_[size_t(p)] : vec3(0.0f);
            const float ps = p >= 0 ? world_s_[size_t(p)] : 1.0f;
            t[i] = n.t;
            r[i] = n.r;
            world_s_[i] = ps * n.s.x;
            if (int(i) == b.body && has_body) {
                world_r_[i] = glm::normalize(pose.body[0].orientation_ws * b.body_offset);
                world_t_[i] = pose.body[0].position_ws;
                r[i] = glm::normalize(glm::conjugate(pr) * world_r_[i]);
                t[i] = (glm::conjugate(pr) * (world_t_[i] - pt)) / ps;
                continue;
            }
            if (leg_[i] >= 0 && size_t(leg_[i]) < pose.leg_count) {
                const loco::LegPoseView leg = pose.leg(size_t(leg_[i]));
                const size_t k = size_t(bone_[i]);
                const size_t nb = leg.frames_ws.size();
                if (nb <= 8 && k < nb && leg.joints_ws.size() == nb + 1) {
                    alignFrames(leg.joints_ws, leg.frames_ws, std::span<quat>(frames, nb));
                    world_r_[i] = glm::normalize(frames[k] * b.legs[size_t(leg_[i])].offsets[k]);
                    r[i] = glm::normalize(glm::conjugate(pr) * world_r_[i]);
                    world_t_[i] = pt + pr * (ps * n.t);
                    continue;
                }
            }
            world_r_[i] = glm::normalize(pr * n.r);
            world_t_[i] = pt + pr * (ps * n.t);
        }
    }

    size_t emit(GlbBuilder& out, EmitCache& cache, const std::string& prefix, int first_node,
                std::vector<int>&) const override {
        const tinygltf::Model& m = binding_->data().rig->model;
        if (!cache.built) copyResources(out, cache, m);
        const int acc = cache.ids[0], mat = cache.ids[1];
        size_t joints = 0;
        for (size_t i = 0; i < nodes_.size(); ++i) {
            const SkelNode& n = nodes_[i];
            if (n.mesh < 0 || size_t(n.mesh) >= m.meshes.size()) continue;
            tinygltf::Mesh mesh = m.meshes[size_t(n.mesh)];
            mesh.name = prefix + "/" + (mesh.name.empty() ? n.name : mesh.name);
            for (tinygltf::Primitive& p : mesh.primitives) {
                for (auto& [key, a] : p.attributes) a += acc;
                if (p.indices >= 0) p.indices += acc;
                if (p.material >= 0) p.material += mat;
                for (auto& target : p.targets)
                    for (auto& [key, a] : target) a += acc;
            }
            out.model.meshes.push_back(std::move(mesh));
            tinygltf::Node& node = out.model.nodes[size_t(first_node) + i];
            node.mesh = int(out.model.meshes.size() - 1);
            if (n.skin >= 0 && size_t(n.skin) < m.skins.size()) {
                tinygltf::Skin skin = m.skins[size_t(n.skin)];
                skin.name = prefix + "/" + (skin.name.empty() ? "skin" : skin.name);
                const auto& ordered = binding_->data().rig->ordered;
                for (int& j : skin.joints) j = first_node + ordered[size_t(j)];
                skin.skeleton = skin.skeleton >= 0 && ordered[size_t(skin.skeleton)] >= 0
                                    ? first_node + ordered[size_t(skin.skeleton)]
                                    : -1;
                if (skin.inverseBindMatrices >= 0) {
                    int fixed = skin.inverseBindMatrices + acc;
                    for (size_t k = 2; k + 1 < cache.ids.size(); k += 2)
                        if (cache.ids[k] == skin.inverseBindMatrices) fixed = cache.ids[k + 1];
                    skin.inverseBindMatrices = fixed;
                }
                joints += skin.joints.size();
                out.model.skins.push_back(std::move(skin));
                node.skin = int(out.model.skins.size() - 1);
            }
        }
        return joints;
    }

private:
    // Appends the rig's views, accessors, images, samplers, textures and materials;
    // cache.ids = {first accessor, first material}.
    static void copyResources(GlbBuilder& out, EmitCache& cache, const tinygltf::Model& m) {
        std::vector<int> views(m.bufferViews.size(), -1);
        for (size_t i = 0; i < m.bufferViews.size(); ++i) {
            const tinygltf::BufferView& v = m.bufferViews[i];
            const auto& data = m.buffers[size_t(v.buffer)].data;
            if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset) continue;
            views[i] =
                out.addView(data.data() + v.byteOffset, v.byteLength, v.target, int(v.byteStride));
        }
        auto view = [&](int v) {
            return v >= 0 && size_t(v) < views.size() ? views[size_t(v)] : -1;
        };
        const int acc_base = int(out.model.accessors.size());
        for (tinygltf::Accessor a : m.accessors) {
            a.bufferView = view(a.bufferView);
            if (a.sparse.isSparse) {
                a.sparse.indices.bufferView = view(a.sparse.indices.bufferView);
                a.sparse.values.bufferView = view(a.sparse.values.bufferView);
            }
            out.model.accessors.push_back(std::move(a));
        }
        const int img_base = int(out.model.images.size());
        for (tinygltf::Image img : m.images) {
            if (img.bufferView >= 0) {
                img.bufferView = view(img.bufferView);
            } else if (!img.image.empty()) {
                // An external or data-URI image: its bytes go into the file's buffer.
                const auto& bytes = img.image;
                const bool png = bytes.size() > 4 && std::memcmp(bytes.data(), "\x89PNG", 4) == 0;
                img.mimeType = png ? "image/png" : "image/jpeg";
                img.bufferView = out.addView(bytes.data(), bytes.size());
            }
            img.uri.clear();
            img.image.clear();
            img.width = img.height = img.component = -1;
            out.model.images.push_back(std::move(img));
        }
        const int smp_base = int(out.model.samplers.size());
        for (const tinygltf::Sampler& s : m.samplers) out.model.samplers.push_back(s);
        const int tex_base = int(out.model.textures.size());
        for (tinygltf::Texture t : m.textures) {
            if (t.source >= 0) t.source += img_base;
            if (t.sampler >= 0) t.sampler += smp_base;
            out.model.textures.push_back(std::move(t));
        }
        const int mat_base = int(out.model.materials.size());
        for (tinygltf::Material mt : m.materials) {
            for (int* t :
                 {&mt.pbrMetallicRoughness.baseColorTexture.index,
                  &mt.pbrMetallicRoughness.metallicRoughnessTexture.index, &mt.normalTexture.index,
                  &mt.occlusionTexture.index, &mt.emissiveTexture.index})
                if (*t >= 0) *t += tex_base;
            out.model.materials.push_back(std::move(mt));
        }
        for (const std::string& e : m.extensionsUsed)
            if (std::find(out.model.extensionsUsed.begin(), out.model.extensionsUsed.end(), e) ==
                out.model.extensionsUsed.end())
                out.model.extensionsUsed.push_back(e);
        for (const std::string& e : m.extensionsRequired)
            if (std::find(out.model.extensionsRequired.begin(), out.model.extensionsRequired.end(),
                          e) == out.model.extensionsRequired.end())
                out.model.extensionsRequired.push_back(e);
        // Inverse bind matrices, rewritten with an exact (0, 0, 0, 1) last row: glTF
        // requires it, and exporters that invert in float leave 0.99999994 there.
        cache.ids = {acc_base, mat_base};
        for (const tinygltf::Skin& skin : m.skins) {
            std::vector<float> f;
            int comps = 0;
            if (skin.inverseBindMatrices < 0 ||
                !readAccessor(m, skin.inverseBindMatrices, f, comps).ok() || comps != 16)
                continue;
            std::vector<mat4> ibm(f.size() / 16);
            for (size_t i = 0; i < ibm.size(); ++i) {
                for (int c = 0; c < 4; ++c)
                    for (int r = 0; r < 4; ++r) ibm[i][c][r] = f[16 * i + size_t(4 * c + r)];
                ibm[i] = exactAffine(ibm[i]);
            }
            cache.ids.push_back(skin.inverseBindMatrices);
            cache.ids.push_back(out.addMat4(ibm));
        }
        cache.built = true;
    }

    std::shared_ptr<const RigBinding> binding_;
    std::vector<int> leg_, bone_;  ///< per node: the leg and bone it is, or -1
    mutable std::vector<quat> world_r_;
    mutable std::vector<vec3> world_t_;
    mutable std::vector<float> world_s_;
};

}  // namespace

std::shared_ptr<const CreatureTemplate> makeRigTemplate(std::shared_ptr<const RigBinding> rig) {
    return std::make_shared<RigTemplate>(std::move(rig));
}

}  // namespace tarsus::gltf
