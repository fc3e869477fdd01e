// The recorder keeps, per creature, a translation and a rotation channel per node that
// store samples only once they vary (recording.h); stop() turns them into one glTF
// animation. Keyframe reduction splits the tolerance over the channels a joint's
// position depends on: a joint moves by at most the translation error of every ancestor
// plus, for each rotating ancestor, its angle error times its distance to the joint.
// With D such channels on the deepest path, translation tolerance tol / D and rotation
// tolerance tol / (D * reach) (reach: the farthest descendant of the node at rest) keep
// every joint within tol at every recorded frame.

#include "tarsus/gltf/recorder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <unordered_map>

#include "glb_builder.h"
#include "native.h"
#include "recording.h"
#include "rig_template.h"
#include "tarsus/gltf/keyframes.h"
#include "tarsus/scene/creature_file.h"

namespace tarsus::gltf {

mat4 composeTrs(const vec3& t, const quat& r, const vec3& s) {
    mat4 m = glm::mat4_cast(r);
    m[0] *= s.x;
    m[1] *= s.y;
    m[2] *= s.z;
    m[3] = vec4(t, 1.0f);
    return m;
}

std::vector<mat4> restGlobals(const std::vector<SkelNode>& nodes) {
    std::vector<mat4> g(nodes.size());
    for (size_t i = 0; i < nodes.size(); ++i) {
        const mat4 local = composeTrs(nodes[i].t, nodes[i].r, nodes[i].s);
        g[i] = nodes[i].parent < 0 ? local : g[size_t(nodes[i].parent)] * local;
    }
    return g;
}

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct StaticMesh {
    std::string name;
    world::TriangleMesh mesh;
    uint32_t rgba = 0xFF808080u;
};

struct ObstacleTrack {
    std::string name;
    world::TriangleMesh mesh;
    uint32_t geometry_id = 0;
    bool moves = false;
    uint32_t rgba = 0xFF808080u;
    bool placed = false;  ///< a first transform was seen
    uint32_t first_frame = 0;
    Channel<vec3> t;
    Channel<quat> r;
    vec3 scale{1.0f};
};

// Rotation, translation and uniform scale of an affine transform.
void decompose(const mat4& m, vec3& t, quat& r, vec3& s) {
    t = vec3(m[3]);
    const float sx = glm::length(vec3(m[0])), sy = glm::length(vec3(m[1])),
                sz = glm::length(vec3(m[2]));
    s = vec3(sx, sy, sz);
    const mat3 rot{vec3(m[0]) / std::max(sx, 1e-12f), vec3(m[1]) / std::max(sy, 1e-12f),
                   vec3(m[2]) / std::max(sz, 1e-12f)};
    r = glm::normalize(glm::quat_cast(rot));
}

bool sameTrs(const vec3& a, const vec3& b) { return glm::length(a - b) <= kStillEpsilon; }
bool sameRot(const quat& a, const quat& b) { return quatAngle(a, b) <= 2.0f * kStillEpsilon; }

void setNodeTrs(tinygltf::Node& n, const vec3& t, const quat& r, const vec3& s) {
    if (glm::length(t) > 0.0f) n.translation = vec3ToGltf(t);
    if (!(r.w == 1.0f && r.x == 0.0f && r.y == 0.0f && r.z == 0.0f)) n.rotation = quatToGltf(r);
    if (s != vec3(1.0f)) n.scale = vec3ToGltf(s);
}

tinygltf::Primitive staticPrimitive(GlbBuilder& b, const world::TriangleMesh& m, int material) {
    world::TriangleMesh copy;
    const world::TriangleMesh* src = &m;
    if (m.normals.size() != m.positions.size()) {
        copy = m;
        copy.computeNormals();
        src = &copy;
    }
    std::vector<uint32_t> idx;
    idx.reserve(src->triangles.size() * 3);
    for (const auto& tri : src->triangles) idx.insert(idx.end(), tri.begin(), tri.end());
    tinygltf::Primitive p;
    p.attributes["POSITION"] = b.addVec3(src->positions, true);
    p.attributes["NORMAL"] = b.addVec3(src->normals, false);
    p.indices = b.addIndices(idx);
    p.material = material;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    return p;
}

// A node drawing `m` in one colour; returns its index.
int addMeshNode(GlbBuilder& b, const std::string& name, const world::TriangleMesh& m,
                uint32_t rgba) {
    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(staticPrimitive(b, m, addColorMaterial(b, name, rgba)));
    b.model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = name;
    node.mesh = int(b.model.meshes.size() - 1);
    b.model.nodes.push_back(node);
    return int(b.model.nodes.size() - 1);
}

}  // namespace

struct Recorder::Impl {
    ExportSettings settings;
    std::string path;
    bool active = false;
    double t0 = 0.0, last_t = 0.0;
    std::vector<float> times;  ///< per recorded frame, from the first. unit: second
    std::vector<CreatureTrack> tracks;
    std::unordered_map<loco::CreatureId, size_t> track_of;
    std::unordered_map<loco::CreatureId, std::shared_ptr<const RigBinding>> rigs;
    // One template per distinct description (species), shared by its instances.
    std::vector<std::pair<loco::CreatureDesc, std::shared_ptr<const CreatureTemplate>>> natives;
    std::unordered_map<const RigBinding*, std::shared_ptr<const CreatureTemplate>> rig_templates;
    std::vector<StaticMesh> statics;
    std::vector<ObstacleTrack> obstacles;
    std::vector<vec3> scratch_t;
    std::vector<quat> scratch_r;

    void reset() {
        times.clear();
        tracks.clear();
        track_of.clear();
        rigs.clear();
        natives.clear();
        rig_templates.clear();
        statics.clear();
        obstacles.clear();
        active = false;
    }

    std::shared_ptr<const CreatureTemplate> templateFor(loco::CreatureId id,
                                                        const loco::CreatureDesc& desc) {
        if (auto it = rigs.find(id); it != rigs.end() && it->second) {
            auto& t = rig_templates[it->second.get()];
            if (!t) t = makeRigTemplate(it->second);
            return t;
        }
        for (const auto& [d, t] : natives)
            if (scene::sameCreature(d, desc)) return t;
        natives.emplace_back(desc, makeNativeTemplate(desc));
        return natives.back().second;
    }

    Result<ExportStats> write();
};

Recorder::Recorder(ExportSettings settings) : impl_(std::make_unique<Impl>()) {
    impl_->settings = settings;
}
Recorder::~Recorder() = default;

void Recorder::start(std::string path) {
    impl_->reset();
    impl_->path = std::move(path);
    impl_->active = true;
}
bool Recorder::recording() const { return impl_->active; }
const std::string& Recorder::path() const { return impl_->path; }
void Recorder::setSettings(const ExportSettings& s) { impl_->settings = s; }
const ExportSettings& Recorder::settings() const { return impl_->settings; }
size_t Recorder::frames() const { return impl_->times.size(); }
void Recorder::cancel() { impl_->reset(); }

void Recorder::addStaticMesh(std::string name, const world::TriangleMesh& mesh, uint32_t rgba) {
    impl_->statics.push_back({std::move(name), mesh, rgba});
}

void Recorder::addObstacle(std::string name, const world::TriangleMesh& mesh, uint32_t id,
                           bool moves, uint32_t rgba) {
    ObstacleTrack o;
    o.name = std::move(name);
    o.mesh = mesh;
    o.geometry_id = id;
    o.moves = moves;
    o.rgba = rgba;
    impl_->obstacles.push_back(std::move(o));
}

void Recorder::bindRig(loco::CreatureId id, std::shared_ptr<const RigBinding> rig) {
    impl_->rigs[id] = std::move(rig);
}

size_t Recorder::memoryBytes() const {
    size_t bytes = impl_->times.capacity() * sizeof(float);
    for (const CreatureTrack& c : impl_->tracks) {
        for (const auto& ch : c.t) bytes += sizeof(ch) + ch.bytes();
        for (const auto& ch : c.r) bytes += sizeof(ch) + ch.bytes();
    }
    for (const ObstacleTrack& o : impl_->obstacles) bytes += o.t.bytes() + o.r.bytes();
    return bytes;
}

void Recorder::recordFrame(const loco::Crowd& crowd, double t_s, const world::GroundQuery* ground) {
    Impl& im = *impl_;
    if (!im.active || !std::isfinite(t_s)) return;
    if (!im.times.empty()) {
        if (!(t_s > im.last_t)) return;
        // A small slack keeps a 60 Hz sim at exactly 30 samples per second at 30 Hz.
        if (im.settings.sample_hz > 0.0f &&
            t_s - im.last_t < 1.0 / double(im.settings.sample_hz) - 1e-6)
            return;
    } else {
        im.t0 = t_s;
    }
    const float rel = float(t_s - im.t0);
    if (!im.times.empty() && !(rel > im.times.back())) return;  // lost in float
    const uint32_t frame = uint32_t(im.times.size());
    im.times.push_back(rel);
    im.last_t = t_s;

    for (loco::CreatureId id : crowd.ids()) {
        const loco::CreatureDesc* desc = crowd.description(id);
        if (!desc) continue;
        auto it = im.track_of.find(id);
        if (it == im.track_of.end()) {
            CreatureTrack c;
            c.id = id;
            c.name = (desc->name.empty() ? std::string("creature") : desc->name) + "_" +
                     std::to_string(id);
            for (char& ch : c.name)
                if (ch == '/' || static_cast<unsigned char>(ch) < 0x20) ch = '_';
            c.tmpl = im.templateFor(id, *desc);
            c.first_frame = frame;
            c.t.resize(c.tmpl->nodes().size());
            c.r.resize(c.tmpl->nodes().size());
            const uint32_t hint = uint32_t(std::min<size_t>(im.settings.frames_hint, 1u << 24));
            for (auto& ch : c.t) ch.hint = hint;
            for (auto& ch : c.r) ch.hint = hint;
            it = im.track_of.emplace(id, im.tracks.size()).first;
            im.tracks.push_back(std::move(c));
        }
        CreatureTrack& c = im.tracks[it->second];
        if (c.first_frame + c.frames != frame) continue;  // gone once: stays gone
        const size_t n = c.tmpl->nodes().size();
        im.scratch_t.resize(n);
        im.scratch_r.resize(n);
        c.tmpl->sample(crowd.pose(id), im.scratch_t, im.scratch_r);
        for (size_t i = 0; i < n; ++i) {
            c.t[i].push(im.scratch_t[i]);
            c.r[i].push(im.scratch_r[i]);
        }
        ++c.frames;
    }
    if (ground)
        for (ObstacleTrack& o : im.obstacles) {
            if (o.placed && !o.moves) continue;
            vec3 t, s;
            quat r;
            decompose(ground->geometryTransform(o.geometry_id), t, r, s);
            if (!o.placed) {
                o.placed = true;
                o.first_frame = frame;
                o.scale = s;
            }
            if (o.first_frame + o.t.count != frame) continue;
            o.t.push(t);
            o.r.push(r);
        }
}

Result<ExportStats> Recorder::stop() {
    if (!impl_->active) return Error{"glTF recorder: stop() without start()"};
    auto out = impl_->write();
    impl_->reset();
    return out;
}

namespace {

// Writes the channels of one node. `times` is the recording's frame times; the channel
// covers frames [first, first + count).
struct AnimWriter {
    GlbBuilder& b;
    tinygltf::Animation& anim;
    const std::vector<float>& times;
    int times_view = -1;
    std::map<std::pair<uint32_t, uint32_t>, int> time_accessors;  // (first, count)
    ExportStats& stats;

    int timeAccessor(uint32_t first, uint32_t count) {
        auto key = std::make_pair(first, count);
        if (auto it = time_accessors.find(key); it != time_accessors.end()) return it->second;
        if (times_view < 0) times_view = b.addView(times.data(), times.size() * sizeof(float));
        const int a = b.addAccessor(times_view, size_t(first) * sizeof(float),
                                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, count,
                                    {double(times[first])}, {double(times[first + count - 1])});
        time_accessors.emplace(key, a);
        return a;
    }

    void addChannel(int node, const char* path, int input, int output, const char* interp) {
        tinygltf::AnimationSampler s;
        s.input = input;
        s.output = output;
        s.interpolation = interp;
        anim.samplers.push_back(s);
        tinygltf::AnimationChannel c;
        c.sampler = int(anim.samplers.size() - 1);
        c.target_node = node;
        c.target_path = path;
        anim.channels.push_back(c);
        ++stats.channels;
    }

    template <class T, class Reduce, class Add>
    void channel(int node, const char* path, const Channel<T>& ch, uint32_t first, bool reduce,
                 Reduce reduceKeys, Add addOutput) {
        if (!ch.varying()) {
            const int in = timeAccessor(first, 1);
            addChannel(node, path, in, addOutput(std::span<const T>(&ch.first, 1)), "LINEAR");
            stats.keys += 1;
            stats.keys_unreduced += 1;
            return;
        }
        const std::span<const float> t(times.data() + first, ch.values.size());
        stats.keys_unreduced += ch.values.size();
        if (!reduce) {
            addChannel(node, path, timeAccessor(first, uint32_t(ch.values.size())),
                       addOutput(std::span<const T>(ch.values)), "LINEAR");
            stats.keys += ch.values.size();
            return;
        }
        const std::vector<uint32_t> keep = reduceKeys(t, std::span<const T>(ch.values));
        std::vector<float> kt(keep.size());
        std::vector<T> kv(keep.size());
        for (size_t i = 0; i < keep.size(); ++i) {
            kt[i] = t[keep[i]];
            kv[i] = ch.values[keep[i]];
        }
        const int in = keep.size() == ch.values.size() ? timeAccessor(first, uint32_t(kt.size()))
                                                       : b.addTimes(kt);
        addChannel(node, path, in, addOutput(std::span<const T>(kv)), "LINEAR");
        stats.keys += keep.size();
    }
};

// Farthest descendant of each node at rest (0 for leaves). unit: meter
std::vector<float> reaches(const std::vector<SkelNode>& nodes) {
    const std::vector<mat4> g = restGlobals(nodes);
    std::vector<float> reach(nodes.size(), 0.0f);
    for (size_t i = 0; i < nodes.size(); ++i) {
        const vec3 p(g[i][3]);
        for (int a = nodes[i].parent; a >= 0; a = nodes[size_t(a)].parent)
            reach[size_t(a)] = std::max(reach[size_t(a)], glm::length(p - vec3(g[size_t(a)][3])));
    }
    return reach;
}

}  // namespace

Result<ExportStats> Recorder::Impl::write() {
    ExportStats stats;
    stats.path = path;
    if (times.empty()) return Error{path + ": nothing recorded (no frame), nothing written"};
    const auto t_build = Clock::now();
    GlbBuilder b;
    tinygltf::Animation anim;
    anim.name = "walk";
    AnimWriter aw{b, anim, times, -1, {}, stats};
    std::vector<int>& roots = b.model.scenes[0].nodes;
    b.model.scenes[0].name = "tarsus";
    {
        // One allocation for the buffer: every moving channel, the meshes, some slack.
        size_t bytes = size_t(1) << 20;
        for (const CreatureTrack& c : tracks) {
            for (const auto& ch : c.t) bytes += ch.values.size() * 16;
            for (const auto& ch : c.r) bytes += ch.values.size() * 20;
        }
        for (const StaticMesh& s : statics)
            bytes += s.mesh.positions.size() * 24 + s.mesh.triangles.size() * 12;
        b.reserve(bytes);
    }
    const float tol_m = settings.tolerance_mm > 0.0f ? settings.tolerance_mm * 1e-3f : 0.0f;
    const bool reduce = tol_m > 0.0f;

    for (const StaticMesh& s : statics) roots.push_back(addMeshNode(b, s.name, s.mesh, s.rgba));
    for (const ObstacleTrack& o : obstacles) {
        if (!o.placed) continue;
        const int idx = addMeshNode(b, o.name, o.mesh, o.rgba);
        setNodeTrs(b.model.nodes[size_t(idx)], o.t.first, o.r.first, o.scale);
        roots.push_back(idx);
        if (o.moves && (o.t.varying() || o.r.varying())) {
            float radius = 0.0f;
            for (const vec3& p : o.mesh.positions)
                radius = std::max(radius, glm::length(p) * o.scale.x);
            const float tt = tol_m / 2, tr = tol_m / (2 * std::max(radius, 1e-3f));
            if (o.t.varying())
                aw.channel(
                    idx, "translation", o.t, o.first_frame, reduce,
                    [&](auto t, auto v) { return reduceVec3Keys(t, v, tt); },
                    [&](std::span<const vec3> v) { return b.addVec3Output(v); });
            if (o.r.varying())
                aw.channel(
                    idx, "rotation", o.r, o.first_frame, reduce,
                    [&](auto t, auto v) { return reduceQuatKeys(t, v, tr); },
                    [&](std::span<const quat> v) { return b.addQuats(v); });
        }
    }

    std::unordered_map<const CreatureTemplate*, EmitCache> caches;
    for (const CreatureTrack& c : tracks) {
        if (c.frames == 0) continue;
        const std::vector<SkelNode>& nodes = c.tmpl->nodes();
        const int first = int(b.model.nodes.size());
        for (const SkelNode& sn : nodes) {
            tinygltf::Node node;
            node.name = c.name + "/" + sn.name;
            setNodeTrs(node, sn.t, sn.r, sn.s);
            b.model.nodes.push_back(node);
        }
        std::vector<int> creature_roots;
        for (size_t i = 0; i < nodes.size(); ++i) {
            if (nodes[i].parent >= 0)
                b.model.nodes[size_t(first + nodes[i].parent)].children.push_back(first + int(i));
            else
                creature_roots.push_back(first + int(i));
        }
        roots.insert(roots.end(), creature_roots.begin(), creature_roots.end());
        stats.joints += c.tmpl->emit(b, caches[c.tmpl.get()], c.name, first, roots);
        ++stats.creatures;

        // Which channels are written: varying ones, and still ones away from the rest.
        const size_t n = nodes.size();
        std::vector<uint8_t> has_t(n), has_r(n);
        for (size_t i = 0; i < n; ++i) {
            has_t[i] = c.t[i].varying() || !sameTrs(c.t[i].first, nodes[i].t);
            has_r[i] = c.r[i].varying() || !sameRot(c.r[i].first, nodes[i].r);
        }
        // D: channels on the deepest path (see the file comment).
        int depth = 1;
        for (size_t i = 0; i < n; ++i) {
            int d = has_t[i];
            for (int a = nodes[i].parent; a >= 0; a = nodes[size_t(a)].parent)
                d += has_t[size_t(a)] + has_r[size_t(a)];
            depth = std::max(depth, d);
        }
        const std::vector<float> reach = reaches(nodes);
        for (size_t i = 0; i < n; ++i) {
            const int node = first + int(i);
            const float tt = tol_m / float(depth);
            // A bone with no joint beyond it still turns its mesh: at most 1 degree.
            const float tr =
                std::min(tol_m / (float(depth) * std::max(reach[i], 1e-6f)), kPi / 180.0f);
            if (has_t[i])
                aw.channel(
                    node, "translation", c.t[i], c.first_frame, reduce,
                    [&](auto t, auto v) { return reduceVec3Keys(t, v, tt); },
                    [&](std::span<const vec3> v) { return b.addVec3Output(v); });
            if (has_r[i])
                aw.channel(
                    node, "rotation", c.r[i], c.first_frame, reduce,
                    [&](auto t, auto v) { return reduceQuatKeys(t, v, tr); },
                    [&](std::span<const quat> v) { return b.addQuats(v); });
        }
        // Hidden (scale 0) before its first frame and after its last.
        const uint32_t end = c.first_frame + c.frames;
        if (c.first_frame > 0 || end < times.size()) {
            std::vector<float> kt;
            std::vector<vec3> kv;
            if (c.first_frame > 0) {
                kt.push_back(0.0f);
                kv.push_back(vec3(0.0f));
            }
            kt.push_back(times[c.first_frame]);
            kv.push_back(vec3(1.0f));
            if (end < times.size()) {
                kt.push_back(times[end]);
                kv.push_back(vec3(0.0f));
            }
            const int in = b.addTimes(kt);
            const int out = b.addVec3Output(kv);
            for (int r : creature_roots) aw.addChannel(r, "scale", in, out, "STEP");
            stats.keys += kt.size() * creature_roots.size();
            stats.keys_unreduced += kt.size() * creature_roots.size();
        }
    }
    if (!anim.channels.empty()) b.model.animations.push_back(std::move(anim));
    stats.frames = times.size();
    stats.seconds = times.back();
    stats.nodes = b.model.nodes.size();
    stats.build_s = secondsSince(t_build);
    const auto t_write = Clock::now();
    if (Status st = b.save(path, &stats.bytes); !st) return Error{st.error()};
    stats.write_s = secondsSince(t_write);
    return stats;
}

}  // namespace tarsus::gltf
