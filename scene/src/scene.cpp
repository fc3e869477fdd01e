#include "tarsus/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "json_reader.h"
#include "tarsus/core/atomic_file.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/scene/assets.h"

namespace tarsus::scene {
namespace {

using detail::encodeDegrees;
using detail::encodeNumber;
using detail::encodeVec3;
using detail::fail;
using detail::formatNumber;
using detail::indexPath;
using detail::Json;
using detail::ObjectReader;

constexpr int kFormatVersion = 1;
constexpr int64_t kMaxSeed = std::numeric_limits<int64_t>::max();

// Terrain parameters: file key, the TerrainSettings field (lengths lose their _m).
struct FloatParam {
    const char* key;
    const char* field;
    float world::TerrainSettings::*member;
};
struct IntParam {
    const char* key;
    int world::TerrainSettings::*member;
};
using TS = world::TerrainSettings;
const FloatParam kFloatParams[] = {
    {"hills_amplitude", "hills_amplitude_m", &TS::hills_amplitude_m},
    {"hills_wavelength", "hills_wavelength_m", &TS::hills_wavelength_m},
    {"ramp_slope_deg", "ramp_slope_deg", &TS::ramp_slope_deg},
    {"ramp_height", "ramp_height_m", &TS::ramp_height_m},
    {"stair_run", "stair_run_m", &TS::stair_run_m},
    {"stair_rise", "stair_rise_m", &TS::stair_rise_m},
    {"boulder_radius_min", "boulder_radius_min_m", &TS::boulder_radius_min_m},
    {"boulder_radius_max", "boulder_radius_max_m", &TS::boulder_radius_max_m},
    {"gap_width_min", "gap_width_min_m", &TS::gap_width_min_m},
    {"gap_width_max", "gap_width_max_m", &TS::gap_width_max_m},
    {"gap_depth", "gap_depth_m", &TS::gap_depth_m},
};
const IntParam kIntParams[] = {
    {"hills_octaves", &TS::hills_octaves},
    {"stair_count", &TS::stair_count},
    {"boulder_count", &TS::boulder_count},
    {"gap_count", &TS::gap_count},
};

const char* kShapeNames[] = {"box", "sphere", "capsule"};
const char* kMotionNames[] = {"static", "back_and_forth", "rotation", "path"};

std::string quotedList(const char* const* names, size_t n) {
    std::string s;
    for (size_t i = 0; i < n; ++i)
        s += std::string(i == 0 ? "" : i + 1 == n ? " or " : ", ") + "\"" + names[i] + "\"";
    return s;
}

template <size_t N>
size_t pickName(ObjectReader& o, const char* key, const char* const (&names)[N],
                const std::string& fallback) {
    const std::string v = o.string(key, fallback);
    for (size_t i = 0; i < N; ++i)
        if (v == names[i]) return i;
    fail(o.childPath(key),
         "must be " + quotedList(names, N) + ", got " + detail::describe(o.require(key)));
}

std::vector<vec3> readPoints(const Json& a, const std::string& path, size_t min_size) {
    if (!a.is_array())
        fail(path, "must be an array of [x, y, z] points, got " + detail::describe(a));
    if (a.size() < min_size)
        fail(path, "must hold at least " + std::to_string(min_size) + " points, got " +
                       std::to_string(a.size()));
    std::vector<vec3> out;
    for (size_t i = 0; i < a.size(); ++i)
        out.push_back(detail::vector3At(a[i], indexPath(path, i)));
    return out;
}

SceneTerrain readTerrain(const Json& v, const std::string& label, Warnings* warnings) {
    ObjectReader o(v, "terrain", label, warnings);
    SceneTerrain t;
    if (o.has("mesh")) {
        if (o.has("kind"))
            fail("terrain", "give either \"kind\" (procedural) or \"mesh\", not both");
        t.mesh_path = o.string("mesh");
        if (t.mesh_path.empty()) fail("terrain.mesh", "must not be empty");
        const std::string up = o.string("up", "y");
        if (up == "y") {
            t.up = world::UpAxis::kY;
        } else if (up == "z") {
            t.up = world::UpAxis::kZ;
        } else {
            fail("terrain.up", "must be \"y\" or \"z\", got " + detail::describe(o.require("up")));
        }
        t.scale = o.positive("scale", 1.0f);
        o.finish();
        return t;
    }
    const std::string kind = o.string("kind");
    const auto k = world::parseTerrainKind(kind);
    if (!k)
        fail("terrain.kind",
             "must be \"flat\", \"hills\", \"ramp\", \"stairs\", \"boulders\", \"gaps\" or "
             "\"playground\", got " +
                 detail::describe(o.require("kind")));
    t.procedural = world::defaultTerrainSettings(*k);
    t.procedural.seed = uint64_t(o.integer("seed", 0, kMaxSeed, 1));
    t.procedural.size_m = o.positive("size", t.procedural.size_m);
    t.procedural.cells = int(o.integer("cells", 1, 4096, t.procedural.cells));
    if (const Json* pv = o.find("params")) {
        ObjectReader p(*pv, "terrain.params", label, warnings);
        for (const FloatParam& f : kFloatParams)
            t.procedural.*f.member = p.number(f.key, t.procedural.*f.member);
        for (const IntParam& f : kIntParams)
            t.procedural.*f.member = int(p.integer(f.key, 0, 1000000, t.procedural.*f.member));
        p.finish();
    }
    o.finish();
    return t;
}

world::Motion readMotion(const Json& v, const std::string& path, const std::string& label,
                         Warnings* warnings) {
    ObjectReader o(v, path, label, warnings);
    world::Motion m;
    m.kind = world::MotionKind(pickName(o, "kind", kMotionNames, "static"));
    m.amplitude_ws = o.vector3("amplitude", m.amplitude_ws);
    m.period_s = o.positive("period_s", m.period_s);
    m.axis_ws = o.direction("axis", m.axis_ws);
    m.angular_speed_rad_s = o.degrees("angular_speed_degps", m.angular_speed_rad_s);
    if (const Json* p = o.find("path")) m.path_ws = readPoints(*p, o.childPath("path"), 0);
    m.speed_m_s = o.nonNegative("speed_mps", m.speed_m_s);
    m.loop = o.boolean("loop", m.loop);
    if (m.kind == world::MotionKind::kBackAndForth && !o.has("amplitude"))
        fail(o.childPath("amplitude"), "required field missing (for \"back_and_forth\")");
    if (m.kind == world::MotionKind::kPath && m.path_ws.size() < 2)
        fail(o.childPath("path"),
             "must hold at least 2 points for \"path\", got " + std::to_string(m.path_ws.size()));
    o.finish();
    return m;
}

SceneObstacle readObstacle(const Json& v, const std::string& path, const std::string& label,
                           Warnings* warnings) {
    ObjectReader o(v, path, label, warnings);
    SceneObstacle ob;
    ob.name = o.string("name", "");
    ob.shape = world::ObstacleShape(pickName(o, "shape", kShapeNames, "box"));
    const bool box = ob.shape == world::ObstacleShape::kBox;
    // Each shape requires its own dimensions; the others are kept when given.
    ob.size_m = box ? o.vector3("size") : o.vector3("size", ob.size_m);
    for (int a = 0; a < 3; ++a)
        if (!(ob.size_m[a] > 0.0f))
            fail(indexPath(o.childPath("size"), size_t(a)),
                 "must be > 0, got " + formatNumber(ob.size_m[a]));
    ob.radius_m = box ? o.positive("radius", ob.radius_m) : o.positive("radius");
    ob.axis_length_m = o.nonNegative("axis_length", ob.axis_length_m);
    ob.position_ws = o.vector3("position");
    ob.yaw_rad = o.degrees("yaw_deg", 0.0f);
    const char* kTags[] = {"walkable", "forbidden"};
    ob.tag = world::SurfaceTag(pickName(o, "tag", kTags, "walkable"));
    if (const Json* m = o.find("motion"))
        ob.motion = readMotion(*m, o.childPath("motion"), label, warnings);
    o.finish();
    return ob;
}

SceneSpawn readSpawn(const Json& v, const std::string& path, const std::string& label,
                     Warnings* warnings) {
    ObjectReader o(v, path, label, warnings);
    SceneSpawn s;
    s.creature = o.string("creature");
    if (s.creature.empty()) fail(o.childPath("creature"), "must not be empty");
    s.gait = o.string("gait", "");
    s.position_ws = o.vector3("position");
    s.place_on_ground = o.boolean("on_ground", true);
    if (o.has("heading_deg")) s.heading_rad = o.degrees("heading_deg");
    s.count = int(o.integer("count", 1, 100000, 1));
    s.spacing_m = o.nonNegative("spacing", 0.0f);
    if (o.has("goal")) s.goal_ws = o.vector3("goal");
    if (const Json* p = o.find("path")) s.path_ws = readPoints(*p, o.childPath("path"), 1);
    if (s.goal_ws && !s.path_ws.empty())
        fail(o.path(), "give either \"goal\" or \"path\", not both");
    o.finish();
    return s;
}

SceneDesc readScene(const Json& root, const std::string& label, Warnings* warnings) {
    ObjectReader o(root, "", label, warnings);
    SceneDesc s;
    s.source = label;
    s.base_dir = parentDir(label);
    if (o.has("format_version")) {
        const int64_t v = o.integer("format_version", 1, 1000000);
        if (v != kFormatVersion)
            fail("format_version", "must be " + std::to_string(kFormatVersion) +
                                       " (this build reads version 1), got " + std::to_string(v));
    }
    s.name = o.string("name", fileStem(label));
    s.seed = uint64_t(o.integer("seed", 0, kMaxSeed, 1));
    s.terrain = readTerrain(o.require("terrain"), label, warnings);
    if (o.has("obstacles")) {
        const Json& a = o.array("obstacles");
        for (size_t i = 0; i < a.size(); ++i)
            s.obstacles.push_back(readObstacle(a[i], indexPath("obstacles", i), label, warnings));
    }
    if (o.has("spawns")) {
        const Json& a = o.array("spawns");
        for (size_t i = 0; i < a.size(); ++i)
            s.spawns.push_back(readSpawn(a[i], indexPath("spawns", i), label, warnings));
    }
    if (const Json* c = o.find("camera")) {
        ObjectReader cam(*c, "camera", label, warnings);
        s.camera.position_ws = cam.vector3("position", s.camera.position_ws);
        s.camera.target_ws = cam.vector3("target", s.camera.target_ws);
        cam.finish();
    }
    o.finish();
    return s;
}

bool sameMotion(const world::Motion& a, const world::Motion& b);

Json motionJson(const world::Motion& m) {
    const world::Motion d;
    Json o = Json::object();
    o["kind"] = kMotionNames[size_t(m.kind) < 4 ? size_t(m.kind) : 0];
    const bool bf = m.kind == world::MotionKind::kBackAndForth;
    const bool rot = m.kind == world::MotionKind::kRotation;
    const bool path = m.kind == world::MotionKind::kPath;
    if (bf || m.amplitude_ws != d.amplitude_ws) o["amplitude"] = encodeVec3(m.amplitude_ws);
    if (bf || m.period_s != d.period_s) o["period_s"] = encodeNumber(m.period_s);
    if (rot || m.axis_ws != d.axis_ws) o["axis"] = encodeVec3(m.axis_ws);
    if (rot || m.angular_speed_rad_s != d.angular_speed_rad_s)
        o["angular_speed_degps"] = encodeDegrees(m.angular_speed_rad_s);
    if (path || !m.path_ws.empty()) {
        Json p = Json::array();
        for (const vec3& q : m.path_ws) p.push_back(encodeVec3(q));
        o["path"] = std::move(p);
    }
    if (path || m.speed_m_s != d.speed_m_s) o["speed_mps"] = encodeNumber(m.speed_m_s);
    if (path || m.loop != d.loop) o["loop"] = m.loop;
    return o;
}

}  // namespace

Result<SceneDesc> parseScene(std::string_view json_text, const std::string& label,
                             Warnings* warnings) {
    auto root = detail::parseJson(json_text, label);
    if (!root.ok()) return Error{root.error()};
    try {
        return readScene(*root, label, warnings);
    } catch (const detail::FieldError& e) {
        return Error{label + ": " + e.message};
    }
}

Result<SceneDesc> loadScene(const std::string& path, Warnings* warnings) {
    auto text = readFile(path, kMaxJsonFileBytes);
    if (!text.ok()) return Error{text.error()};
    return parseScene(*text, path, warnings);
}

std::string sceneToJson(const SceneDesc& s) {
    Json o = Json::object();
    o["format_version"] = kFormatVersion;
    o["name"] = s.name;
    o["seed"] = s.seed;
    Json t = Json::object();
    if (!s.terrain.mesh_path.empty()) {
        t["mesh"] = s.terrain.mesh_path;
        t["up"] = s.terrain.up == world::UpAxis::kZ ? "z" : "y";
        t["scale"] = encodeNumber(s.terrain.scale);
    } else {
        const world::TerrainSettings& p = s.terrain.procedural;
        const world::TerrainSettings d = world::defaultTerrainSettings(p.kind);
        t["kind"] = std::string(world::terrainKindName(p.kind));
        t["seed"] = p.seed;
        t["size"] = encodeNumber(p.size_m);
        t["cells"] = p.cells;
        // Parameters are written when they differ from the kind's defaults.
        Json params = Json::object();
        for (const FloatParam& f : kFloatParams)
            if (p.*f.member != d.*f.member) params[f.key] = encodeNumber(p.*f.member);
        for (const IntParam& f : kIntParams)
            if (p.*f.member != d.*f.member) params[f.key] = p.*f.member;
        if (!params.empty()) t["params"] = std::move(params);
    }
    o["terrain"] = std::move(t);
    Json obs = Json::array();
    for (const SceneObstacle& ob : s.obstacles) {
        const SceneObstacle d;
        Json j = Json::object();
        if (!ob.name.empty()) j["name"] = ob.name;
        j["shape"] = kShapeNames[size_t(ob.shape) < 3 ? size_t(ob.shape) : 0];
        const bool box = ob.shape == world::ObstacleShape::kBox;
        const bool capsule = ob.shape == world::ObstacleShape::kCapsule;
        if (box || ob.size_m != d.size_m) j["size"] = encodeVec3(ob.size_m);
        if (!box || ob.radius_m != d.radius_m) j["radius"] = encodeNumber(ob.radius_m);
        if (capsule || ob.axis_length_m != d.axis_length_m)
            j["axis_length"] = encodeNumber(ob.axis_length_m);
        j["position"] = encodeVec3(ob.position_ws);
        if (ob.yaw_rad != 0.0f) j["yaw_deg"] = encodeDegrees(ob.yaw_rad);
        j["tag"] = ob.tag == world::SurfaceTag::kForbidden ? "forbidden" : "walkable";
        // Any field off its default is saved, even for a static motion (a static motion
        // with a speed once lost it on save: load(save(x)) != x, a fuzzer finding).
        if (!sameMotion(ob.motion, world::Motion{})) j["motion"] = motionJson(ob.motion);
        obs.push_back(std::move(j));
    }
    o["obstacles"] = std::move(obs);
    Json spawns = Json::array();
    for (const SceneSpawn& sp : s.spawns) {
        Json j = Json::object();
        j["creature"] = sp.creature;
        if (!sp.gait.empty()) j["gait"] = sp.gait;
        j["count"] = sp.count;
        if (sp.spacing_m != 0.0f) j["spacing"] = encodeNumber(sp.spacing_m);
        j["position"] = encodeVec3(sp.position_ws);
        if (!sp.place_on_ground) j["on_ground"] = false;
        if (sp.heading_rad) j["heading_deg"] = encodeDegrees(*sp.heading_rad);
        if (sp.goal_ws) j["goal"] = encodeVec3(*sp.goal_ws);
        if (!sp.path_ws.empty()) {
            Json p = Json::array();
            for (const vec3& q : sp.path_ws) p.push_back(encodeVec3(q));
            j["path"] = std::move(p);
        }
        spawns.push_back(std::move(j));
    }
    o["spawns"] = std::move(spawns);
    Json cam = Json::object();
    cam["position"] = encodeVec3(s.camera.position_ws);
    cam["target"] = encodeVec3(s.camera.target_ws);
    o["camera"] = std::move(cam);
    return prettyJson(o);
}

Status saveScene(const SceneDesc& scene, const std::string& path) {
    const std::string text = sceneToJson(scene);
    Warnings ignored;
    auto back = parseScene(text, path, &ignored);
    if (!back.ok()) return Error{"not saved: " + back.error()};
    return writeFileAtomic(path, text);
}

namespace {

bool sameMotion(const world::Motion& a, const world::Motion& b) {
    return a.kind == b.kind && a.amplitude_ws == b.amplitude_ws && a.period_s == b.period_s &&
           a.axis_ws == b.axis_ws && a.angular_speed_rad_s == b.angular_speed_rad_s &&
           a.path_ws == b.path_ws && a.speed_m_s == b.speed_m_s && a.loop == b.loop;
}

bool sameTerrainSettings(const world::TerrainSettings& a, const world::TerrainSettings& b) {
    if (a.kind != b.kind || a.seed != b.seed || a.size_m != b.size_m || a.cells != b.cells)
        return false;
    for (const FloatParam& f : kFloatParams)
        if (a.*f.member != b.*f.member) return false;
    for (const IntParam& f : kIntParams)
        if (a.*f.member != b.*f.member) return false;
    return true;
}

}  // namespace

bool sameScene(const SceneDesc& a, const SceneDesc& b) {
    if (a.name != b.name || a.seed != b.seed) return false;
    const SceneTerrain &x = a.terrain, &y = b.terrain;
    if (x.mesh_path != y.mesh_path) return false;
    if (x.mesh_path.empty() ? !sameTerrainSettings(x.procedural, y.procedural)
                            : (x.up != y.up || x.scale != y.scale))
        return false;
    if (a.obstacles.size() != b.obstacles.size() || a.spawns.size() != b.spawns.size())
        return false;
    for (size_t i = 0; i < a.obstacles.size(); ++i) {
        const SceneObstacle &p = a.obstacles[i], &q = b.obstacles[i];
        if (p.name != q.name || p.shape != q.shape || p.size_m != q.size_m ||
            p.radius_m != q.radius_m || p.axis_length_m != q.axis_length_m ||
            p.position_ws != q.position_ws || p.yaw_rad != q.yaw_rad || p.tag != q.tag ||
            !sameMotion(p.motion, q.motion))
            return false;
    }
    for (size_t i = 0; i < a.spawns.size(); ++i) {
        const SceneSpawn &p = a.spawns[i], &q = b.spawns[i];
        if (p.creature != q.creature || p.gait != q.gait || p.position_ws != q.position_ws ||
            p.place_on_ground != q.place_on_ground || p.heading_rad != q.heading_rad ||
            p.count != q.count || p.spacing_m != q.spacing_m || p.goal_ws != q.goal_ws ||
            p.path_ws != q.path_ws)
            return false;
    }
    return a.camera.position_ws == b.camera.position_ws && a.camera.target_ws == b.camera.target_ws;
}

// ---- building -----------------------------------------------------------------------

namespace {

// "terrain settings: hills_octaves must be in [1, 12], got 20" → the file's path.
std::string terrainErrorPath(const std::string& message) {
    const std::string prefix = "terrain settings: ";
    if (message.rfind(prefix, 0) != 0) return "terrain: " + message;
    std::string rest = message.substr(prefix.size());
    const size_t space = rest.find(' ');
    const std::string field = rest.substr(0, space);
    rest = space == std::string::npos ? "" : rest.substr(space + 1);
    std::string path = "terrain." + field;
    if (field == "size_m") path = "terrain.size";
    for (const FloatParam& f : kFloatParams)
        if (field == f.field) path = std::string("terrain.params.") + f.key;
    for (const IntParam& f : kIntParams)
        if (field == f.key) path = std::string("terrain.params.") + f.key;
    return path + ": " + rest;
}

mat4 obstaclePose(const SceneObstacle& ob) {
    const mat4 t = glm::translate(mat4(1.0f), ob.position_ws);
    return glm::rotate(t, ob.yaw_rad, vec3(0.0f, 1.0f, 0.0f));
}

}  // namespace

Result<SceneWorld> buildWorld(const SceneDesc& scene, Warnings* warnings) {
    SceneWorld out;
    out.world = std::make_unique<world::World>();
    const std::string& label = scene.source;
    if (!scene.terrain.mesh_path.empty()) {
        world::MeshLoadSettings ms;
        ms.up = scene.terrain.up;
        ms.scale = scene.terrain.scale;
        const std::string path = resolvePath(scene.base_dir, scene.terrain.mesh_path);
        auto mesh = world::loadMesh(path, ms);
        if (!mesh.ok()) return Error{label + ": terrain.mesh: " + mesh.error()};
        if (mesh->report.repaired())
            emitWarning(warnings,
                        label + ": terrain.mesh: " + path + ": " + mesh->report.repairsText());
        if (Status st = out.world->setTerrain(mesh->mesh); !st)
            return Error{label + ": terrain.mesh: " + path + ": " + st.error()};
        out.terrain_bounds = mesh->mesh.bounds();
    } else {
        auto terrain = world::Terrain::generate(scene.terrain.procedural);
        if (!terrain.ok()) return Error{label + ": " + terrainErrorPath(terrain.error())};
        if (Status st = out.world->setTerrain(terrain->mesh()); !st)
            return Error{label + ": terrain: " + st.error()};
        out.terrain_bounds = terrain->mesh().bounds();
        out.terrain = std::move(*terrain);
    }
    for (size_t i = 0; i < scene.obstacles.size(); ++i) {
        const SceneObstacle& ob = scene.obstacles[i];
        world::ObstacleDesc d;
        d.shape = ob.shape;
        d.half_extents_m = 0.5f * ob.size_m;
        d.radius_m = ob.radius_m;
        d.half_height_m = 0.5f * ob.axis_length_m;
        d.tag = ob.tag;
        d.pose_ws = obstaclePose(ob);
        d.motion = ob.motion;
        auto id = out.world->addObstacle(d);
        if (!id.ok()) return Error{label + ": " + indexPath("obstacles", i) + ": " + id.error()};
        out.obstacle_ids.push_back(*id);
    }
    out.world->update(0.0f);
    out.world->commit();
    return out;
}

// Diameter of the ground a creature covers at rest (legs and body). unit: meter
float footprintDiameter(const loco::CreatureDesc& c) {
    float r = 0.0f;
    for (const loco::LegDesc& leg : c.legs)
        r = std::max(r, glm::length(vec2(leg.rest_foot_bs.x, leg.rest_foot_bs.z)));
    for (const loco::BodyPartDesc& p : c.body.parts)
        r = std::max(r, glm::length(vec2(p.center_bs.x, p.center_bs.z)) +
                            std::max(p.radii_m.x, p.radii_m.z));
    const float body_length = float(c.body.segment_count - 1) * c.body.segment_spacing_m;
    return std::max(2.0f * r, body_length + 2.0f * r);
}

namespace {

// Heading (SpawnDesc convention) that faces direction d in the ground plane.
float headingToward(const vec3& d) {
    if (!(std::abs(d.x) + std::abs(d.z) > 1e-6f)) return 0.0f;
    return std::atan2(d.x, d.z);
}

// The ground at p's own height (up +y): the top-most surface at most `band_m` above p;
// where there is none (p sits below the ground by more than that), the lowest surface above
// that. A spawn point on a street under an overhang or a roof lands on the street (one ray
// from 1000 m above found the roof, 12 m above a scan's street); one at a crate's foot, on
// the crate's top, as before.
world::RayHit groundNear(const world::GroundQuery& ground, const vec3& p, float band_m) {
    constexpr int kMaxSurfaces = 32;
    constexpr float kAbove_m = 1000.0f;
    const vec3 up(0.0f, 1.0f, 0.0f);
    const world::RayHit below = ground.groundBelow(p, up, band_m, kAbove_m);
    if (below.hit) return below;
    world::Ray ray;
    ray.origin_ws = p + up * kAbove_m;
    ray.direction_ws = -up;
    ray.t_max_m = kAbove_m - band_m;
    world::RayHit lowest;
    for (int k = 0; k < kMaxSurfaces && ray.t_max_m > 0.0f; ++k) {
        const world::RayHit h = ground.raycast(ray);
        if (!h.hit) break;
        lowest = h;
        ray.origin_ws = h.point_ws - up * 1e-4f;
        ray.t_max_m -= h.distance_m + 1e-4f;
    }
    return lowest;
}

// Whether something stands between two points (a horizontal ray).
bool blocked(const world::GroundQuery& ground, const vec3& a, const vec3& b) {
    const float d = glm::length(b - a);
    if (!(d > 1e-6f)) return false;
    world::Ray r;
    r.origin_ws = a;
    r.direction_ws = (b - a) / d;
    r.t_max_m = d;
    return ground.raycast(r).hit;
}

// Whether the ground from `from` to `to` (both above the ground, up +y) is one walkable
// surface: every sample along the way has ground, and no two neighbouring samples, at
// most half a leg's reach apart, differ in height by more than `max_rise` (a wall or a
// drop the legs cannot bridge: the side of a crevasse, a cliff). A spot in a pit, or
// across a gap, from the group's centre fails.
bool connectedGround(const world::GroundQuery& ground, const vec3& from, const vec3& to,
                     float max_rise) {
    const float dist = glm::length(vec2(to.x - from.x, to.z - from.z));
    const int n = std::clamp(int(std::ceil(dist / (0.5f * max_rise))), 1, 256);
    float last = from.y;
    vec3 prev = from;
    for (int i = 0; i <= n; ++i) {
        vec3 q = glm::mix(from, to, float(i) / float(n));
        if (i > 0) {
            // A face higher than max_rise above the ground walked on, between the samples,
            // is a wall; a surface higher up with room beneath it (an overhang) is not.
            if (blocked(ground, vec3(prev.x, last + max_rise, prev.z),
                        vec3(q.x, last + max_rise, q.z)))
                return false;
            q.y = last;  // the surface walked on, not one above it
        }
        const world::RayHit h = groundNear(ground, q, max_rise);
        if (!h.hit) return false;
        if (i > 0 && std::abs(h.point_ws.y - last) > max_rise) return false;
        last = h.point_ws.y;
        prev = q;
    }
    return true;
}

// Is the ground around a spot (16 samples on a circle of `radius`) nowhere higher than
// the spot's own ground by more than `max_rise`? A spot beside a steep wall put a robot5's
// legs 0.2 m into the hillside from its first frame, for good. (A wall's face gets no
// closer than 0.98 of the radius unseen, a right-angled corner 0.78.)
bool clearFooting(const world::GroundQuery& ground, const vec3& at, float radius, float max_rise) {
    const world::RayHit c = groundNear(ground, at, max_rise);
    if (!c.hit) return false;
    const vec3 centre(at.x, c.point_ws.y + max_rise, at.z);
    for (int k = 0; k < 16; ++k) {
        const float a = kTwoPi * float(k) / 16.0f;
        const vec3 d(std::cos(a), 0.0f, std::sin(a));
        // A wall's face within the radius, or ground risen above it (a hillside).
        if (blocked(ground, centre, centre + d * radius)) return false;
        vec3 q = at + d * radius;
        q.y = c.point_ws.y;
        const world::RayHit h = groundNear(ground, q, max_rise);
        if (h.hit && h.point_ws.y - c.point_ws.y > max_rise) return false;
    }
    return true;
}

// A group's spots, relative to its position: the rows x cols block around it first (in
// order), then, for any block spot whose ground is not connected to the centre's
// (connectedGround) or has a wall beside it (clearFooting: ground higher by half a leg
// within a third of the spacing), the nearest free lattice spot outside the block that
// is fine. When too few spots qualify within three times the block's width, the rest keep
// their block spot (as placed before these checks existed).
std::vector<vec3> groupOffsets(const world::GroundQuery& ground, const vec3& centre, int count,
                               float spacing, float max_rise, bool check) {
    const int cols = int(std::ceil(std::sqrt(double(count))));
    const int rows = (count + cols - 1) / cols;
    auto at = [&](int i, int j) {
        return vec3(spacing * (float(i) - 0.5f * float(cols - 1)), 0.0f,
                    spacing * (float(j) - 0.5f * float(rows - 1)));
    };
    std::vector<vec3> out;
    out.reserve(size_t(count));
    for (int k = 0; k < count; ++k) out.push_back(at(k % cols, k / cols));
    if (!check || !groundNear(ground, centre, 2.0f * max_rise).hit) return out;
    const auto fine = [&](const vec3& offset) {
        return connectedGround(ground, centre, centre + offset, max_rise) &&
               clearFooting(ground, centre + offset, spacing / 3.0f, 0.5f * max_rise);
    };
    std::vector<int> bad;
    for (int k = 0; k < count; ++k)
        if (!fine(out[size_t(k)])) bad.push_back(k);
    if (bad.empty()) return out;
    // Candidates outside the block, nearest first (ties in lattice order).
    std::vector<std::pair<float, vec3>> extra;
    const int span = std::max(cols, rows);
    for (int j = -span; j < rows + span; ++j)
        for (int i = -span; i < cols + span; ++i) {
            if (i >= 0 && i < cols && j >= 0 && j < rows && j * cols + i < count) continue;
            const vec3 o = at(i, j);
            extra.emplace_back(glm::length(o), o);
        }
    std::stable_sort(extra.begin(), extra.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    size_t next = 0;
    for (const int k : bad) {
        while (next < extra.size() && !fine(extra[next].second)) ++next;
        if (next == extra.size()) break;
        out[size_t(k)] = extra[next++].second;
    }
    return out;
}

}  // namespace

Result<std::vector<loco::CreatureId>> spawnScene(const SceneDesc& scene, loco::Crowd& crowd,
                                                 const world::GroundQuery& ground,
                                                 const std::string& assets_dir,
                                                 const std::string& gait_override,
                                                 Warnings* warnings) {
    const std::string& label = scene.source;
    std::vector<loco::CreatureId> ids;
    std::set<std::pair<std::string, std::string>> speed_warned;  // (creature, gait)
    for (size_t i = 0; i < scene.spawns.size(); ++i) {
        const SceneSpawn& sp = scene.spawns[i];
        const std::string at = indexPath("spawns", i);
        auto creature = loadCreatureRef(sp.creature, scene.base_dir, assets_dir);
        if (!creature.ok()) return Error{label + ": " + at + ".creature: " + creature.error()};
        Result<loco::GaitDesc> gait =
            !gait_override.empty() ? loadGaitRef(gait_override, ".", assets_dir)
            : !sp.gait.empty()     ? loadGaitRef(sp.gait, scene.base_dir, assets_dir)
                               : loadGaitRef(creature->default_gait, scene.base_dir, assets_dir);
        if (!gait.ok()) return Error{label + ": " + at + ".gait: " + gait.error()};
        // A top speed the gait cannot give: the creature walks slower than its file says.
        const float reachable = loco::reachableSpeed(*creature, *gait);
        if (creature->limits.max_speed_mps > 1.001f * reachable &&
            speed_warned.insert({sp.creature, gait->name}).second) {
            const loco::GaitParams g = loco::gaitParams(*gait, loco::legSpan(*creature));
            auto num = [](double v) {
                char b[32];
                std::snprintf(b, sizeof b, "%.3g", v);
                return std::string(b);
            };
            emitWarning(warnings,
                        creaturePath(sp.creature, scene.base_dir, assets_dir) +
                            ": limits.max_speed_mps: " + num(creature->limits.max_speed_mps) +
                            " m/s is more than gait " + gait->name + " reaches, " + num(reachable) +
                            " m/s (a stride of " + num(g.stride_m) +
                            " m per cycle at its top tempo of " + num(g.tempo_max_hz) +
                            " Hz); it walks at most that fast");
        }
        const float spacing =
            sp.spacing_m > 0.0f ? sp.spacing_m : 1.5f * footprintDiameter(*creature);
        // A drop of more than the longest leg's reach between neighbouring ground samples
        // is a wall or a pit: nobody is placed, or sent, beyond one from the group.
        float reach = 0.0f;
        for (const loco::LegDesc& leg : creature->legs)
            reach = std::max(reach, loco::legReach(leg));
        reach = std::max(reach, 1e-3f);
        // A group stands on the ground at its position's own height, within this above it.
        const float band = std::max(1.0f, 2.0f * reach);
        const std::vector<vec3> offsets =
            groupOffsets(ground, sp.position_ws, sp.count, spacing, reach, sp.place_on_ground);
        for (int k = 0; k < sp.count; ++k) {
            const vec3 offset = offsets[size_t(k)];
            vec3 p = sp.position_ws + offset;
            const vec3 up(0.0f, 1.0f, 0.0f);
            if (sp.place_on_ground) {
                const world::RayHit hit = groundNear(ground, p, band);
                if (!hit.hit)
                    return Error{label + ": " + at + ".position: no ground under (" +
                                 formatNumber(p.x) + ", " + formatNumber(p.z) + ")"};
                p = hit.point_ws;
            }
            // Without a heading, the creature's preferred walking direction (sideways for a
            // crab) points at its goal.
            const vec3 pd = creature->limits.preferred_direction_bs;
            const float preferred = std::atan2(pd.x, pd.z);
            float heading = 0.0f;
            if (sp.heading_rad) {
                heading = *sp.heading_rad;
            } else if (sp.goal_ws) {
                heading = headingToward(*sp.goal_ws + offset - p) - preferred;
            } else if (!sp.path_ws.empty()) {
                heading = headingToward(sp.path_ws.front() + offset - p) - preferred;
            }
            auto id = crowd.spawn(*creature, *gait, loco::SpawnDesc{p, heading, up});
            if (!id.ok()) return Error{label + ": " + at + ": " + id.error()};
            if (sp.goal_ws) {
                // A large group's goals spread as wide as the group; one that has no ground
                // under it (off the terrain's edge) or lies beyond a wall or a pit from the
                // group's goal is pulled toward the group's goal until it is not, so that
                // nobody walks off the world or into a crevasse (the 2,000-creature soak
                // lost some both ways).
                vec3 goal_offset = offset;
                const bool goal_ground = groundNear(ground, *sp.goal_ws, band).hit;
                for (int tries = 0; tries < 8; ++tries) {
                    const vec3 g = *sp.goal_ws + goal_offset;
                    if (goal_ground ? connectedGround(ground, *sp.goal_ws, g, reach)
                                    : groundNear(ground, g, band).hit)
                        break;
                    goal_offset *= tries < 7 ? 0.5f : 0.0f;
                }
                crowd.setGoal(*id, *sp.goal_ws + goal_offset);
            } else if (!sp.path_ws.empty()) {
                std::vector<vec3> path = sp.path_ws;
                for (vec3& q : path) q += offset;
                crowd.setPath(*id, path);
            }
            ids.push_back(*id);
        }
    }
    return ids;
}

}  // namespace tarsus::scene
