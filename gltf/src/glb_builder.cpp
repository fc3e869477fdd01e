#include "glb_builder.h"

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tarsus/core/atomic_file.h"

namespace tarsus::gltf {

GlbBuilder::GlbBuilder() {
    model.asset.version = "2.0";
    model.asset.generator = "tarsus";
    model.buffers.emplace_back();
    model.scenes.emplace_back();
    model.defaultScene = 0;
}

int GlbBuilder::addView(const void* data, size_t bytes, int target, int byte_stride) {
    std::vector<unsigned char>& buf = bin;
    // Every view starts 4-byte aligned: accessors of 4-byte components need it.
    buf.resize((buf.size() + 3) & ~size_t(3), 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = bytes;
    view.target = target;
    view.byteStride = size_t(byte_stride);
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model.bufferViews.push_back(view);
    return int(model.bufferViews.size() - 1);
}

int GlbBuilder::addAccessor(int view, size_t byte_offset, int component_type, int type,
                            size_t count, std::vector<double> min, std::vector<double> max,
                            bool normalized) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = byte_offset;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    a.normalized = normalized;
    model.accessors.push_back(std::move(a));
    return int(model.accessors.size() - 1);
}

int GlbBuilder::addVec3(std::span<const vec3> v, bool min_max, int target) {
    const int view = addView(v.data(), v.size_bytes(), target);
    std::vector<double> lo, hi;
    if (min_max && !v.empty()) {
        vec3 a = v[0], b = v[0];
        for (const vec3& p : v) {
            a = glm::min(a, p);
            b = glm::max(b, p);
        }
        lo = vec3ToGltf(a);
        hi = vec3ToGltf(b);
    }
    return addAccessor(view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, v.size(), lo,
                       hi);
}

int GlbBuilder::addQuats(std::span<const quat> q) {
    std::vector<float> xyzw(q.size() * 4);
    for (size_t i = 0; i < q.size(); ++i) {
        xyzw[4 * i + 0] = q[i].x;
        xyzw[4 * i + 1] = q[i].y;
        xyzw[4 * i + 2] = q[i].z;
        xyzw[4 * i + 3] = q[i].w;
    }
    const int view = addView(xyzw.data(), xyzw.size() * sizeof(float));
    return addAccessor(view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, q.size());
}

int GlbBuilder::addVec4(std::span<const vec4> v, int target) {
    const int view = addView(v.data(), v.size_bytes(), target);
    return addAccessor(view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, v.size());
}

int GlbBuilder::addTimes(std::span<const float> t) {
    const int view = addView(t.data(), t.size_bytes());
    std::vector<double> lo, hi;
    if (!t.empty()) {
        lo = {double(*std::min_element(t.begin(), t.end()))};
        hi = {double(*std::max_element(t.begin(), t.end()))};
    }
    return addAccessor(view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, t.size(), lo,
                       hi);
}

int GlbBuilder::addMat4(std::span<const mat4> m) {
    // glm and glTF are both column-major.
    const int view = addView(m.data(), m.size_bytes());
    return addAccessor(view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, m.size());
}

int GlbBuilder::addIndices(std::span<const uint32_t> indices) {
    const int view =
        addView(indices.data(), indices.size_bytes(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    return addAccessor(view, 0, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                       indices.size());
}

int GlbBuilder::addJoints(std::span<const uint16_t> joints4) {
    const int view = addView(joints4.data(), joints4.size_bytes(), TINYGLTF_TARGET_ARRAY_BUFFER);
    return addAccessor(view, 0, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4,
                       joints4.size() / 4);
}

Status GlbBuilder::save(const std::string& path, size_t* bytes_written) {
    const bool binary = path.size() >= 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
    tinygltf::TinyGLTF writer;
    std::ostringstream out;
    if (!binary) {
        model.buffers[0].data = std::move(bin);
        if (!writer.WriteGltfSceneToStream(&model, out, true, false))
            return Error{path + ": the glTF writer failed"};
        const std::string text = out.str();
        if (bytes_written) *bytes_written = text.size();
        return writeFileAtomic(path, text);
    }
    // The JSON without the bytes (tinygltf writes "byteLength": 0 for the empty buffer),
    // then the real length in its place.
    model.buffers[0].data.clear();
    if (!writer.WriteGltfSceneToStream(&model, out, false, false))
        return Error{path + ": the glTF writer failed"};
    auto json = nlohmann::json::parse(out.str(), nullptr, false);
    if (json.is_discarded() || !json.contains("buffers"))
        return Error{path + ": the glTF writer wrote no buffers"};
    if (bin.empty())
        json.erase("buffers");
    else
        json["buffers"][0] = nlohmann::json{{"byteLength", bin.size()}};
    std::string text = json.dump();
    text.resize((text.size() + 3) & ~size_t(3), ' ');  // chunks are 4-byte aligned
    const size_t bin_padded = (bin.size() + 3) & ~size_t(3);
    const size_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin_padded);
    if (total > 0xFFFFFFFFull) return Error{path + ": over 4 GiB, too large for a .glb"};
    std::string file;
    file.reserve(total);
    auto u32 = [&](uint32_t v) {
        const char b[4] = {char(v & 0xFF), char((v >> 8) & 0xFF), char((v >> 16) & 0xFF),
                           char((v >> 24) & 0xFF)};
        file.append(b, 4);
    };
    file.append("glTF");
    u32(2);
    u32(uint32_t(total));
    u32(uint32_t(text.size()));
    u32(0x4E4F534Au);  // "JSON"
    file.append(text);
    if (!bin.empty()) {
        u32(uint32_t(bin_padded));
        u32(0x004E4942u);  // "BIN\0"
        file.append(reinterpret_cast<const char*>(bin.data()), bin.size());
        file.append(bin_padded - bin.size(), '\0');
    }
    std::vector<unsigned char>().swap(bin);
    if (bytes_written) *bytes_written = file.size();
    return writeFileAtomic(path, file);
}

}  // namespace tarsus::gltf
