// Loading a rig: the glTF model (images kept as their encoded bytes, so that writing
// the rig back re-encodes nothing), its scene's nodes in parent-first order with their
// rest transforms, and its skinned vertices at rest (for the radii and the body's
// shape the binding derives). Accessors are read with every bound checked: a file that
// points outside its buffers is refused, never read out of bounds.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "rig_data.h"
#include "tarsus/core/atomic_file.h"

namespace tarsus::gltf {

bool rotationScale(const mat4& m, quat& r, float& s) {
    const vec3 c0(m[0]), c1(m[1]), c2(m[2]);
    const float s0 = glm::length(c0), s1 = glm::length(c1), s2 = glm::length(c2);
    if (!(s0 > 1e-12f && s1 > 1e-12f && s2 > 1e-12f) || !std::isfinite(s0 + s1 + s2)) return false;
    s = (s0 + s1 + s2) / 3.0f;
    if (std::abs(s0 - s) > 1e-3f * s || std::abs(s1 - s) > 1e-3f * s ||
        std::abs(s2 - s) > 1e-3f * s)
        return false;
    r = glm::normalize(glm::quat_cast(mat3(c0 / s0, c1 / s1, c2 / s2)));
    return true;
}

namespace {

namespace fs = std::filesystem;

// The image callback: keep the file's bytes as they are.
bool keepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void*) {
    image->image.assign(bytes, bytes + std::max(size, 0));
    image->as_is = true;
    return true;
}

std::string firstLine(std::string s) {
    const size_t nl = s.find_first_of("\r\n");
    if (nl != std::string::npos) s.resize(nl);
    return s;
}

std::string nodeLabel(const tinygltf::Model& m, int i) {
    const std::string& n = m.nodes[size_t(i)].name;
    return n.empty() ? "node " + std::to_string(i) : "'" + n + "'";
}

}  // namespace

Status readAccessor(const tinygltf::Model& m, int index, std::vector<float>& out, int& comps) {
    if (index < 0 || size_t(index) >= m.accessors.size())
        return Error{"accessor " + std::to_string(index) + " does not exist"};
    const tinygltf::Accessor& a = m.accessors[size_t(index)];
    const std::string what = "accessor " + std::to_string(index);
    comps = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    if (comps <= 0 || csize <= 0) return Error{what + ": unknown type"};
    if (a.count > (size_t(1) << 28)) return Error{what + ": too many elements"};
    out.assign(a.count * size_t(comps), 0.0f);
    auto decode = [&](const unsigned char* p) -> float {
        switch (a.componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float f;
                std::memcpy(&f, p, 4);
                return f;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return a.normalized ? float(*p) / 255.0f : float(*p);
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                const float v = float(static_cast<int8_t>(*p));
                return a.normalized ? std::max(v / 127.0f, -1.0f) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                uint16_t v;
                std::memcpy(&v, p, 2);
                return a.normalized ? float(v) / 65535.0f : float(v);
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                int16_t v;
                std::memcpy(&v, p, 2);
                return a.normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                uint32_t v;
                std::memcpy(&v, p, 4);
                return float(v);
            }
            default: return 0.0f;
        }
    };
    // Elements [0, count) of a view, `n` components each, written at out[dst(i)].
    auto readView = [&](int view_index, size_t offset, size_t count, int n, int component_type,
                        size_t elem_size, auto store) -> Status {
        if (view_index < 0 || size_t(view_index) >= m.bufferViews.size())
            return Error{what + ": buffer view " + std::to_string(view_index) + " does not exist"};
        const tinygltf::BufferView& v = m.bufferViews[size_t(view_index)];
        if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size())
            return Error{what + ": buffer " + std::to_string(v.buffer) + " does not exist"};
        const std::vector<unsigned char>& buf = m.buffers[size_t(v.buffer)].data;
        const size_t stride = v.byteStride ? v.byteStride : elem_size;
        if (v.byteOffset > buf.size() || v.byteLength > buf.size() - v.byteOffset)
            return Error{what + ": its buffer view lies outside its buffer"};
        if (count > 0 &&
            (offset > v.byteLength || (count - 1) * stride + elem_size > v.byteLength - offset))
            return Error{what + ": reads past the end of its buffer view"};
        const unsigned char* base = buf.data() + v.byteOffset + offset;
        const int cs = tinygltf::GetComponentSizeInBytes(uint32_t(component_type));
        for (size_t i = 0; i < count; ++i)
            for (int c = 0; c < n; ++c) store(i, c, base + i * stride + size_t(c * cs));
        return {};
    };
    const size_t elem = size_t(comps * csize);
    if (a.bufferView >= 0) {
        Status st = readView(a.bufferView, a.byteOffset, a.count, comps, a.componentType, elem,
                             [&](size_t i, int c, const unsigned char* p) {
                                 out[i * size_t(comps) + size_t(c)] = decode(p);
                             });
        if (!st) return st;
    }
    if (a.sparse.isSparse) {
        const size_t n = size_t(std::max(a.sparse.count, 0));
        if (n > a.count) return Error{what + ": more sparse values than elements"};
        std::vector<uint32_t> idx(n);
        const int ict = a.sparse.indices.componentType;
        const int isz = tinygltf::GetComponentSizeInBytes(uint32_t(ict));
        if (isz <= 0) return Error{what + ": bad sparse index type"};
        Status st = readView(a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), n, 1,
                             ict, size_t(isz), [&](size_t i, int, const unsigned char* p) {
                                 uint32_t v = 0;
                                 if (isz == 1)
                                     v = *p;
                                 else if (isz == 2) {
                                     uint16_t s;
                                     std::memcpy(&s, p, 2);
                                     v = s;
                                 } else
                                     std::memcpy(&v, p, 4);
                                 idx[i] = v;
                             });
        if (!st) return st;
        for (uint32_t v : idx)
            if (v >= a.count) return Error{what + ": sparse index out of range"};
        st = readView(a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), n, comps,
                      a.componentType, elem, [&](size_t i, int c, const unsigned char* p) {
                          out[size_t(idx[i]) * size_t(comps) + size_t(c)] = decode(p);
                      });
        if (!st) return st;
    }
    return {};
}

const std::string& Rig::path() const { return d_->path; }
size_t Rig::nodeCount() const { return d_->nodes.size(); }
const std::string& Rig::nodeName(size_t node) const { return d_->nodes[node].name; }
int Rig::parent(size_t node) const { return d_->nodes[node].parent; }
bool Rig::isJoint(size_t node) const { return d_->joint[node] != 0; }
vec3 Rig::restPosition(size_t node) const { return vec3(d_->rest_world[node][3]); }
std::optional<size_t> Rig::findNode(std::string_view name) const {
    const auto it = d_->by_name.find(std::string(name));
    if (it == d_->by_name.end()) return std::nullopt;
    return it->second;
}

Result<Rig> Rig::load(const std::string& path) {
    auto bytes = readFile(path);
    if (!bytes.ok()) return Error{bytes.error()};
    auto d = std::make_shared<Data>();
    d->path = path;
    d->label = fs::path(path).filename().string();
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keepImageBytes, nullptr);
    std::string err, warn;
    const std::string& b = *bytes;
    const std::string base = fs::path(path).parent_path().string();
    bool ok;
    if (b.size() >= 4 && b.compare(0, 4, "glTF") == 0)
        ok = loader.LoadBinaryFromMemory(&d->model, &err, &warn,
                                         reinterpret_cast<const unsigned char*>(b.data()),
                                         unsigned(b.size()), base);
    else
        ok = loader.LoadASCIIFromString(&d->model, &err, &warn, b.data(), unsigned(b.size()), base);
    if (!ok)
        return Error{path + ": not a readable glTF 2.0 file: " +
                     (err.empty() ? std::string("unknown error") : firstLine(err))};
    tinygltf::Model& m = d->model;

    // The scene's nodes, parents first; a node reached twice is refused.
    std::vector<int> roots;
    if (!m.scenes.empty()) {
        const int s =
            m.defaultScene >= 0 && size_t(m.defaultScene) < m.scenes.size() ? m.defaultScene : 0;
        roots = m.scenes[size_t(s)].nodes;
    } else {
        std::vector<uint8_t> child(m.nodes.size(), 0);
        for (const auto& n : m.nodes)
            for (int c : n.children)
                if (c >= 0 && size_t(c) < m.nodes.size()) child[size_t(c)] = 1;
        for (size_t i = 0; i < m.nodes.size(); ++i)
            if (!child[i]) roots.push_back(int(i));
    }
    d->ordered.assign(m.nodes.size(), -1);
    std::vector<std::pair<int, int>> stack;  // (model node, parent node index)
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, -1});
    while (!stack.empty()) {
        const auto [mi, parent] = stack.back();
        stack.pop_back();
        if (mi < 0 || size_t(mi) >= m.nodes.size())
            return Error{path + ": the scene names node " + std::to_string(mi) +
                         ", which does not exist"};
        if (d->ordered[size_t(mi)] >= 0)
            return Error{path + ": node " + nodeLabel(m, mi) +
                         " has two parents (or is its own ancestor)"};
        const tinygltf::Node& n = m.nodes[size_t(mi)];
        SkelNode sn;
        sn.name = n.name.empty() ? "node_" + std::to_string(mi) : n.name;
        sn.parent = parent;
        sn.mesh = n.mesh;
        sn.skin = n.skin;
        if (n.matrix.size() == 16) {
            mat4 mm;
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) mm[c][r] = float(n.matrix[size_t(c * 4 + r)]);
            float s;
            if (!rotationScale(mm, sn.r, s) || !isFinite(vec3(mm[3])))
                return Error{path + ": node " + nodeLabel(m, mi) +
                             ": its matrix is not a rotation, uniform scale and translation"};
            sn.t = vec3(mm[3]);
            sn.s = vec3(s);
        } else {
            if (n.translation.size() == 3)
                sn.t =
                    vec3(float(n.translation[0]), float(n.translation[1]), float(n.translation[2]));
            if (n.rotation.size() == 4)
                sn.r = quat(float(n.rotation[3]), float(n.rotation[0]), float(n.rotation[1]),
                            float(n.rotation[2]));
            if (n.scale.size() == 3)
                sn.s = vec3(float(n.scale[0]), float(n.scale[1]), float(n.scale[2]));
            if (!isFinite(sn.t) || !isFinite(sn.r) || !isFinite(sn.s) ||
                !(glm::length(sn.r) > 0.5f) || !(std::abs(sn.s.x * sn.s.y * sn.s.z) > 1e-18f))
                return Error{path + ": node " + nodeLabel(m, mi) +
                             ": translation, rotation or scale is not finite or degenerate"};
            sn.r = glm::normalize(sn.r);
        }
        const int index = int(d->nodes.size());
        d->ordered[size_t(mi)] = index;
        d->source.push_back(mi);
        d->nodes.push_back(sn);
        for (auto c = n.children.rbegin(); c != n.children.rend(); ++c)
            stack.push_back({*c, index});
    }
    d->rest_world = restGlobals(d->nodes);
    for (size_t i = 0; i < d->nodes.size(); ++i) d->by_name.emplace(d->nodes[i].name, i);

    // Skins: every joint in the scene.
    if (m.skins.empty()) return Error{path + ": no skin: a rig needs a mesh skinned to its bones"};
    d->joint.assign(d->nodes.size(), 0);
    for (size_t s = 0; s < m.skins.size(); ++s)
        for (int j : m.skins[s].joints) {
            if (j < 0 || size_t(j) >= m.nodes.size() || d->ordered[size_t(j)] < 0)
                return Error{path + ": skin " + std::to_string(s) + ": joint " + std::to_string(j) +
                             " is not a node of the scene"};
            d->joint[size_t(d->ordered[size_t(j)])] = 1;
        }

    // Skinned vertices at rest: sum over joints of weight * world * inverse bind.
    for (size_t ni = 0; ni < d->nodes.size(); ++ni) {
        const SkelNode& sn = d->nodes[ni];
        if (sn.mesh < 0 || sn.skin < 0) continue;
        if (size_t(sn.mesh) >= m.meshes.size() || size_t(sn.skin) >= m.skins.size())
            return Error{path + ": node '" + sn.name + "': its mesh or skin does not exist"};
        const tinygltf::Skin& skin = m.skins[size_t(sn.skin)];
        const size_t nj = skin.joints.size();
        std::vector<mat4> xf(nj);
        std::vector<float> ibm;
        int comps = 0;
        if (skin.inverseBindMatrices >= 0) {
            if (Status st = readAccessor(m, skin.inverseBindMatrices, ibm, comps); !st)
                return Error{path + ": skin '" + skin.name +
                             "': inverse bind matrices: " + st.error()};
            if (comps != 16 || ibm.size() < nj * 16)
                return Error{path + ": skin '" + skin.name +
                             "': needs one inverse bind matrix per joint"};
        }
        for (size_t j = 0; j < nj; ++j) {
            mat4 inv(1.0f);
            if (!ibm.empty())
                for (int c = 0; c < 4; ++c)
                    for (int r = 0; r < 4; ++r) inv[c][r] = ibm[j * 16 + size_t(c * 4 + r)];
            xf[j] = d->rest_world[size_t(d->ordered[size_t(skin.joints[j])])] * inv;
        }
        for (const tinygltf::Primitive& prim : m.meshes[size_t(sn.mesh)].primitives) {
            auto pos = prim.attributes.find("POSITION");
            auto jts = prim.attributes.find("JOINTS_0");
            auto wts = prim.attributes.find("WEIGHTS_0");
            if (pos == prim.attributes.end() || jts == prim.attributes.end() ||
                wts == prim.attributes.end())
                continue;
            std::vector<float> p, jv, wv;
            int pc = 0, jc = 0, wc = 0;
            for (auto [acc, out, c, what] : {std::tuple{pos->second, &p, &pc, "POSITION"},
                                             std::tuple{jts->second, &jv, &jc, "JOINTS_0"},
                                             std::tuple{wts->second, &wv, &wc, "WEIGHTS_0"}})
                if (Status st = readAccessor(m, acc, *out, *c); !st)
                    return Error{path + ": mesh '" + m.meshes[size_t(sn.mesh)].name + "': " + what +
                                 ": " + st.error()};
            const size_t nv = p.size() / 3;
            if (pc != 3 || jc != 4 || wc != 4 || jv.size() / 4 != nv || wv.size() / 4 != nv)
                return Error{path + ": mesh '" + m.meshes[size_t(sn.mesh)].name +
                             "': POSITION, JOINTS_0 and WEIGHTS_0 do not match"};
            for (size_t v = 0; v < nv; ++v) {
                const vec4 p0(p[3 * v], p[3 * v + 1], p[3 * v + 2], 1.0f);
                vec4 acc(0.0f);
                float best = -1.0f, total = 0.0f;
                int best_j = -1;
                for (int k = 0; k < 4; ++k) {
                    const float w = wv[4 * v + size_t(k)];
                    const float jf = jv[4 * v + size_t(k)];
                    if (!(w > 0.0f)) continue;
                    if (!(jf >= 0.0f) || size_t(jf) >= nj)
                        return Error{path + ": mesh '" + m.meshes[size_t(sn.mesh)].name +
                                     "': JOINTS_0 names joint " + std::to_string(jf) + " of " +
                                     std::to_string(nj)};
                    acc += w * (xf[size_t(jf)] * p0);
                    total += w;
                    if (w > best) {
                        best = w;
                        best_j = int(jf);
                    }
                }
                if (best_j < 0 || !(total > 0.0f)) continue;
                const vec3 pw = vec3(acc) / total;
                if (!isFinite(pw)) continue;
                d->vertices.push_back({pw, d->ordered[size_t(skin.joints[size_t(best_j)])]});
            }
        }
    }
    if (d->vertices.empty())
        return Error{path +
                     ": no skinned mesh: no node draws a mesh with JOINTS_0 and WEIGHTS_0 "
                     "through a skin"};
    Rig rig;
    rig.d_ = std::move(d);
    return rig;
}

}  // namespace tarsus::gltf
