// tarsus-sim: runs a scene headless, prints a summary and optionally writes a JSON
// report and a CSV record of every body segment and joint in every frame.
//
//   tarsus-sim [--scene FILE] [--terrain MESH --up y|z --scale S [--keep-obstacles]]
//              [--spawn NAME[:COUNT]]... [--count N] [--gait NAME|FILE] [--seconds S]
//              [--dt S] [--threads T] [--seed N] [--json REPORT] [--record TRACE.csv]
//              [--assets DIR] [--sample-every S]
//              [--gltf OUT.glb [--gltf-terrain] [--gltf-tolerance-mm MM] [--gltf-fps HZ]]
//              [--rig MODEL.glb [--rig-map MAP.json]]
//
// Without arguments it runs assets/scenes/playground.json. --spawn replaces the scene's
// spawns by groups (COUNT creatures, default --count or 3) standing side by side where
// the scene's first group stood, walking to its goal; --terrain replaces the terrain
// (and drops the scene's obstacles, which were placed for the old one, unless
// --keep-obstacles) and puts the groups across the mesh's middle; alone, the scene's
// species, as many as fit on the mesh. Bad files or arguments exit with status 2 and one line
// on stderr. The report's timeline samples the resident memory, the creatures lost
// (sim::countLostCreatures) and the NaN count every --sample-every simulated seconds
// (default: a tenth of the run), and at the end. The command line is parsed by
// sim_cli.cpp (no I/O there; fuzzed by fuzz-cli). --gltf records every frame (or
// --gltf-fps samples a second) into a glTF file written at the end (gltf::Recorder);
// --rig walks a rigged model as one more group of --count creatures, beside the
// --creature groups or in place of the scene's, and writes it with its own mesh.

#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "report.h"
#include "sim_cli.h"
#include "tarsus/core/log.h"
#include "tarsus/core/memory.h"
#include "tarsus/core/timer.h"
#include "tarsus/gltf/recorder.h"
#include "tarsus/gltf/rig.h"
#include "tarsus/gltf/scene_export.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/scene/assets.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/scene.h"
#include "tarsus/scene/spawn_groups.h"

namespace {

using namespace tarsus;
namespace fs = std::filesystem;

constexpr int kBadInput = 2;

int fail(const std::string& message) {
    std::string line = message;
    for (char& c : line)
        if (c == '\n' || c == '\r') c = ' ';
    std::fprintf(stderr, "tarsus-sim: error: %s\n", line.c_str());
    return kBadInput;
}

// A command-line file reference is relative to the working folder, not to the scene.
std::string fromWorkingDir(const std::string& ref) {
    if (!scene::isFileReference(ref)) return ref;
    return fs::absolute(ref).lexically_normal().string();
}

// The rig of --rig and its binding: the map file, or the auto-map (its report printed).
Result<std::shared_ptr<const gltf::RigBinding>> loadRig(const sim::Options& opt) {
    auto rig = gltf::Rig::load(opt.rig);
    if (!rig.ok()) return Error{"--rig " + rig.error()};
    gltf::RigMap map;
    std::string label = opt.rig_map;
    if (!opt.rig_map.empty()) {
        auto m = gltf::loadRigMap(opt.rig_map);
        if (!m.ok()) return Error{"--rig-map " + m.error()};
        map = std::move(*m);
    } else {
        std::vector<std::string> report;
        auto m = gltf::autoMapRig(*rig, &report);
        if (!m.ok()) return Error{"--rig " + m.error()};
        for (const std::string& line : report) std::printf("  rig: %s\n", line.c_str());
        map = std::move(*m);
        label = opt.rig + " (auto-map)";
    }
    auto binding = gltf::RigBinding::bind(*rig, map, label);
    if (!binding.ok())
        return Error{std::string(opt.rig_map.empty() ? "--rig " : "--rig-map ") + binding.error()};
    for (const std::string& line : (*binding)->notes()) std::printf("  rig: %s\n", line.c_str());
    return binding;
}

// Spawns `count` creatures of `desc` on a grid centred at `centre` (on the ground below
// or above it), each walking to `goal` or along `path`, offset like its place.
Result<std::vector<loco::CreatureId>> spawnGroup(loco::Crowd& crowd, const world::World& world,
                                                 const loco::CreatureDesc& desc,
                                                 const loco::GaitDesc& gait, int count,
                                                 const vec3& centre,
                                                 const std::optional<vec3>& goal,
                                                 const std::vector<vec3>& path) {
    std::vector<loco::CreatureId> ids;
    const float spacing = 1.5f * scene::footprintDiameter(desc);
    const int cols = int(std::ceil(std::sqrt(double(count))));
    for (int i = 0; i < count; ++i) {
        const vec3 offset(spacing * (float(i % cols) - 0.5f * float(cols - 1)), 0.0f,
                          spacing * (float(i / cols) - 0.5f * float((count - 1) / cols)));
        vec3 at = centre + offset;
        world::Ray ray;
        ray.origin_ws = at + vec3(0.0f, 1000.0f, 0.0f);
        const world::RayHit hit = world.raycast(ray);
        if (hit.hit) at = hit.point_ws;
        const vec3 target = goal ? *goal + offset : (path.empty() ? at : path.front() + offset);
        const vec3 d = target - at;
        const float heading = std::abs(d.x) + std::abs(d.z) > 1e-6f ? std::atan2(d.x, d.z) : 0.0f;
        auto id = crowd.spawn(desc, gait, {at, heading, vec3(0.0f, 1.0f, 0.0f)});
        if (!id.ok()) return Error{"--rig: " + id.error()};
        if (goal)
            crowd.setGoal(*id, *goal + offset);
        else if (!path.empty()) {
            std::vector<vec3> p;
            for (const vec3& w : path) p.push_back(w + offset);
            crowd.setPath(*id, p);
        }
        ids.push_back(*id);
    }
    return ids;
}

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

}  // namespace

int main(int argc, char** argv) {
    const auto cli = sim::parseCommandLine(argc, argv);
    if (const int status = apps::finishCli(cli); status >= 0) return status;
    const sim::Options& opt = cli.options;

    // The assets folder is needed for the default scene and for names.
    auto assets = scene::findAssetsDir(opt.assets);
    const std::string assets_dir = assets.ok() ? *assets : std::string();
    if (!assets.ok() && (opt.scene.empty() || !opt.assets.empty())) return fail(assets.error());

    if (!opt.gait.empty()) {
        auto g = scene::loadGaitRef(fromWorkingDir(opt.gait), ".", assets_dir);
        if (!g.ok()) return fail("--gait " + opt.gait + ": " + g.error());
    }

    const std::string scene_path =
        opt.scene.empty() ? (fs::path(assets_dir) / "scenes" / "playground.json").string()
                          : opt.scene;
    auto desc = scene::loadScene(scene_path);
    if (!desc.ok()) return fail(desc.error());

    // The glTF file is written after the run: a folder that is not there would lose it.
    if (!opt.gltf.empty()) {
        const fs::path dir = fs::absolute(opt.gltf).parent_path();
        std::error_code ec;
        if (!fs::is_directory(dir, ec))
            return fail("--gltf " + opt.gltf + ": folder " + dir.string() + " does not exist");
    }
    std::shared_ptr<const gltf::RigBinding> rig;
    std::optional<loco::GaitDesc> rig_gait;
    if (!opt.rig.empty()) {
        auto b = loadRig(opt);
        if (!b.ok()) return fail(b.error());
        rig = std::move(*b);
        const std::string gait_ref =
            opt.gait.empty() ? rig->creature().default_gait : fromWorkingDir(opt.gait);
        auto g = scene::loadGaitRef(gait_ref, ".", assets_dir);
        if (!g.ok()) return fail("--rig: gait " + gait_ref + ": " + g.error());
        rig_gait = std::move(*g);
    }
    // --rig alone walks the rig in place of the scene's groups.
    const bool rig_only = rig && opt.spawns.empty();

    // Command-line groups: where the scene's first group stood, walking to its goal.
    const int default_count = opt.count > 0 ? opt.count : 3;
    std::vector<scene::SpawnGroup> groups;
    for (const apps::SpawnArg& a : opt.spawns)
        groups.push_back(
            {fromWorkingDir(a.name), a.count > 0 ? a.count : default_count, "--spawn " + a.text});
    vec3 anchor(0.0f);
    std::optional<vec3> goal = vec3(0.0f, 0.0f, 10.0f);
    std::vector<vec3> path;
    if (!desc->spawns.empty()) {
        anchor = desc->spawns.front().position_ws;
        goal = desc->spawns.front().goal_ws;
        path = desc->spawns.front().path_ws;
    }
    if (!opt.terrain.empty()) {
        desc->terrain = scene::SceneTerrain{};
        desc->terrain.mesh_path = fs::absolute(opt.terrain).lexically_normal().string();
        desc->terrain.up = opt.up == "z" ? world::UpAxis::kZ : world::UpAxis::kY;
        desc->terrain.scale = opt.scale;
        if (!opt.keep_obstacles) desc->obstacles.clear();
    } else if (!groups.empty()) {
        if (Status st = scene::layoutSpawnGroups(*desc, groups, assets_dir, anchor, goal, path);
            !st)
            return fail(st.error());
    } else if (rig_only) {
        desc->spawns.clear();
    } else if (opt.count > 0) {
        for (scene::SceneSpawn& sp : desc->spawns) sp.count = opt.count;
    }

    // At most --threads workers for the crowd (and Embree's builds) from here on.
    std::unique_ptr<tbb::global_control> threads;
    if (opt.threads > 0)
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(opt.threads));
    const int thread_count =
        int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));

    Stopwatch setup;
    auto built = scene::buildWorld(*desc);
    if (!built.ok()) {
        // A bad --terrain mesh is the user's file, not the scene's: "--terrain FILE: ...".
        const std::string prefix = desc->source + ": terrain.mesh: ";
        if (!opt.terrain.empty() && built.error().rfind(prefix, 0) == 0)
            return fail("--terrain " + opt.terrain + ": " + built.error().substr(prefix.size()));
        return fail(built.error());
    }
    world::World& world = *built->world;
    if (!opt.terrain.empty()) {
        // The groups across the mesh's middle; without --spawn, the scene's species, as
        // many as fit on the mesh.
        // (With --rig alone, the rig walks there instead.) At the height of the scene's
        // first group, within the mesh's bounds: spawnScene puts each creature on the
        // ground there, not on a roof or an overhang above it.
        const bool fit = groups.empty();
        if (fit && !rig_only) {
            groups = scene::sceneSpecies(*desc, default_count);
            for (scene::SpawnGroup& g : groups)
                g.label = "--terrain " + opt.terrain + " (default crowd, " + g.creature + ")";
        }
        auto laid =
            scene::layoutOnTerrain(*desc, groups, assets_dir, built->terrain_bounds, fit, anchor.y);
        if (!laid.ok()) return fail(laid.error());
        groups = std::move(laid).value();
        const world::Bounds& b = built->terrain_bounds;
        const vec3 extent = b.max_ws - b.min_ws;
        const vec3 walk = extent.x >= extent.z ? vec3(extent.x / 3.0f, 0.0f, 0.0f)
                                               : vec3(0.0f, 0.0f, extent.z / 3.0f);
        anchor =
            vec3(0.5f * (b.min_ws.x + b.max_ws.x), std::clamp(anchor.y, b.min_ws.y, b.max_ws.y),
                 0.5f * (b.min_ws.z + b.max_ws.z)) -
            0.5f * walk;
        goal = anchor + walk;
        path.clear();
    }

    loco::CrowdSettings settings;
    settings.seed = opt.seed ? *opt.seed : desc->seed;
    loco::Crowd crowd(world, settings);
    crowd.setCamera(desc->camera.position_ws);
    auto ids = scene::spawnScene(*desc, crowd, world, assets_dir, fromWorkingDir(opt.gait));
    if (!ids.ok()) {
        // Groups from the command line are named as the user wrote them, not as the
        // scene's spawns[i] they replaced.
        if (!groups.empty()) {
            const std::string prefix = desc->source + ": spawns[";
            const std::string& e = ids.error();
            if (e.rfind(prefix, 0) == 0) {
                const size_t close = e.find(']', prefix.size());
                const size_t i = size_t(std::atoi(e.c_str() + prefix.size()));
                if (close != std::string::npos && i < groups.size()) {
                    std::string rest = e.substr(close + 1);
                    if (!rest.empty() && rest[0] == '.') rest.erase(0, 1);
                    return fail(groups[i].label + ": " + rest);
                }
            }
        }
        return fail(ids.error());
    }
    // The rig's group walks beside the others (across the row, past the farthest group).
    std::vector<loco::CreatureId> rig_ids;
    if (rig) {
        const int n = opt.count > 0 ? opt.count : 3;
        const vec3 ahead =
            goal ? *goal - anchor : (path.empty() ? vec3(0, 0, 1) : path[0] - anchor);
        const vec3 across = safeNormalize(glm::cross(vec3(0, 1, 0), ahead), vec3(1, 0, 0));
        float side = 0.0f;
        for (const scene::SceneSpawn& sp : desc->spawns) {
            auto c = scene::loadCreatureRef(sp.creature, desc->base_dir, assets_dir);
            const float half = c.ok() ? 0.5f * scene::groupWidth(*c, sp.count) : 0.0f;
            side = std::max(side, std::abs(glm::dot(sp.position_ws - anchor, across)) + half);
        }
        if (!desc->spawns.empty()) side += 0.5f * scene::groupWidth(rig->creature(), n) + 0.5f;
        const vec3 shift = across * side;
        std::vector<vec3> rig_path;
        for (const vec3& p : path) rig_path.push_back(p + shift);
        auto r = spawnGroup(crowd, world, rig->creature(), *rig_gait, n, anchor + shift,
                            goal ? std::optional<vec3>(*goal + shift) : std::nullopt, rig_path);
        if (!r.ok()) return fail(r.error());
        rig_ids = std::move(*r);
    }
    const uint64_t frames = uint64_t(std::llround(opt.seconds / opt.dt));
    gltf::Recorder recorder(
        {opt.gltf_fps, opt.gltf_tolerance_mm,
         opt.gltf_fps > 0.0f ? size_t(opt.seconds * opt.gltf_fps) + 2 : size_t(frames) + 1});
    if (!opt.gltf.empty()) {
        recorder.start(opt.gltf);
        if (opt.gltf_terrain)
            if (Status st = gltf::addSceneGeometry(recorder, *desc, *built); !st)
                return fail("--gltf-terrain: " + st.error());
        for (loco::CreatureId id : rig_ids) recorder.bindRig(id, rig);
    }
    const double setup_s = setup.elapsedS();
    // Which creature each id is, for the report's lost list (spawnScene spawns group by
    // group, in order).
    std::unordered_map<loco::CreatureId, std::string> names;
    {
        size_t k = 0;
        for (const scene::SceneSpawn& sp : desc->spawns)
            for (int i = 0; i < sp.count && k < ids->size(); ++i) names[(*ids)[k++]] = sp.creature;
        for (loco::CreatureId id : rig_ids) names[id] = opt.rig;
    }

    sim::PoseRecord trace;
    const bool recording = !opt.record.empty();
    const auto nameOf = [&](loco::CreatureId id) {
        const auto it = names.find(id);
        return it == names.end() ? std::string() : it->second;
    };
    if (recording) {
        if (Status st = trace.open(opt.record); !st) return fail(st.error());
        trace.addFrame(0, 0.0, crowd, nameOf);
    }
    double gltf_record_s = 0.0;  // time spent recording frames for --gltf. unit: second
    auto recordGltf = [&](double t) {
        if (!recorder.recording()) return;
        Stopwatch sw;
        recorder.recordFrame(crowd, t, &world);
        gltf_record_s += sw.elapsedS();
    };
    recordGltf(0.0);
    // Timeline: every `sample_frames` frames and after the last one.
    const double period = opt.sample_every > 0.0 ? opt.sample_every : opt.seconds / 10.0;
    const uint64_t sample_frames =
        std::max<uint64_t>(1, uint64_t(std::llround(std::max(period, opt.dt) / opt.dt)));
    std::vector<sim::SimSample> timeline;
    std::vector<sim::LostCreature> lost;  // at the last sample
    Stopwatch wall;
    auto sample = [&](uint64_t frame) {
        sim::SimSample s;
        s.t_s = double(frame) * opt.dt;
        s.wall_s = wall.elapsedS();
        s.rss_kb = currentRssKb();
        lost =
            sim::findLostCreatures(crowd, world, built->terrain_bounds, world::World::kTerrainId);
        s.lost = lost.size();
        s.nan_count = crowd.metrics().nan_count;
        timeline.push_back(s);
    };
    for (uint64_t f = 0; f < frames; ++f) {
        const double t = double(f + 1) * opt.dt;
        world.update(float(t));
        world.commit();
        crowd.step(float(opt.dt));
        if (recording) trace.addFrame(f + 1, t, crowd, nameOf);
        recordGltf(t);
        if ((f + 1) % sample_frames == 0 && f + 1 < frames) sample(f + 1);
    }
    const double wall_s = wall.elapsedS();
    sample(frames);

    sim::SimReport report;
    report.scene = desc->name;
    report.creatures = crowd.size();
    report.frames = frames;
    report.seconds_simulated = double(frames) * opt.dt;
    report.wall_seconds = wall_s;
    report.pose_hash = crowd.poseHash();
    report.dt_s = opt.dt;
    report.threads = thread_count;
    report.seed = settings.seed;
    report.metrics = crowd.metrics();
    report.stage_times = crowd.totalStageTimes();
    report.timeline = std::move(timeline);
    report.peak_rss_kb = peakRssKb();
    for (const sim::LostCreature& l : lost) {
        const auto it = names.find(l.id);
        report.lost.push_back({l, it == names.end() ? std::string() : it->second});
    }

    const loco::Metrics& m = report.metrics;
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(report.pose_hash));
    std::printf(
        "tarsus-sim: scene %s: %zu creatures, %llu frames (%s s at dt %s s) in %s s wall "
        "(%sx real time), %d threads, setup %s s\n",
        report.scene.c_str(), report.creatures, static_cast<unsigned long long>(frames),
        fixed(report.seconds_simulated, 2).c_str(), fixed(opt.dt, 4).c_str(),
        fixed(wall_s, 3).c_str(),
        fixed(wall_s > 0 ? report.seconds_simulated / wall_s : 0.0, 1).c_str(), thread_count,
        fixed(setup_s, 2).c_str());
    std::printf("  pose_hash %s\n", hash);
    std::printf(
        "  stance slide max %s mm, mean %s mm; penetration max %s mm (%s mm straight down)\n",
        fixed(m.stance_slide_mm_max, 3).c_str(), fixed(m.stance_slide_mm_mean, 4).c_str(),
        fixed(m.penetration_mm_max, 2).c_str(), fixed(m.penetration_vertical_mm_max, 2).c_str());
    std::printf("  IK error p99 %s mm, max %s mm; overextensions %llu\n",
                fixed(m.ik_error_mm_p99, 3).c_str(), fixed(m.ik_error_mm_max, 3).c_str(),
                static_cast<unsigned long long>(m.overextension_count));
    std::printf("  steps %llu, footstep failures %llu, distance %s m, NaN %llu\n",
                static_cast<unsigned long long>(m.steps_taken),
                static_cast<unsigned long long>(m.footstep_failures),
                fixed(m.distance_m, 2).c_str(), static_cast<unsigned long long>(m.nan_count));
    std::printf(
        "  joint limits: %s%% of leg-frames outside (%s%% beyond 2 deg), max %s deg (cone %s, "
        "twist %s, hinge %s)\n",
        fixed(100.0 * m.joint_limit_violation_share, 2).c_str(),
        fixed(100.0 * m.joint_limit_beyond_2deg_share, 2).c_str(),
        fixed(m.joint_limit_deg_max, 1).c_str(), fixed(m.joint_limit_cone_deg_max, 1).c_str(),
        fixed(m.joint_limit_twist_deg_max, 1).c_str(),
        fixed(m.joint_limit_hinge_deg_max, 1).c_str());
    std::printf(
        "  legs: contacts in %s%% of creature-frames (max %s mm), foot-order swaps %s%%; "
        "fewer than 3 feet planted %s%%\n",
        fixed(100.0 * m.leg_contact_share, 2).c_str(), fixed(m.leg_contact_depth_mm_max, 1).c_str(),
        fixed(100.0 * m.foot_order_swap_share, 2).c_str(),
        fixed(100.0 * m.few_planted_share, 2).c_str());
    std::printf(
        "  body: tilt rate p99 %s deg/s (max %s), vertical acceleration p99 %s g (max %s, %llu "
        "frames over 3 g), height jump max %s mm\n",
        fixed(m.tilt_rate_degps_p99, 1).c_str(), fixed(m.tilt_rate_degps_max, 1).c_str(),
        fixed(m.vertical_accel_g_p99, 2).c_str(), fixed(m.vertical_accel_g_max, 2).c_str(),
        static_cast<unsigned long long>(m.vertical_accel_over_3g),
        fixed(m.height_jump_mm_max, 1).c_str());
    std::printf(
        "  crowd: body overlaps %llu pair-frames, joints inside other bodies %llu (%llu "
        "pair-frames), feet touching %llu pair-frames\n",
        static_cast<unsigned long long>(m.body_overlap_pair_frames),
        static_cast<unsigned long long>(m.joints_inside),
        static_cast<unsigned long long>(m.joint_inside_pair_frames),
        static_cast<unsigned long long>(m.feet_contact_pair_frames));
    std::printf(
        "  progress: %llu of %llu goals reached, %s%% of the possible progress, stuck %s s\n",
        static_cast<unsigned long long>(m.goals_reached),
        static_cast<unsigned long long>(m.goal_tasks), fixed(100.0 * m.progress_share, 1).c_str(),
        fixed(m.stuck_s, 1).c_str());
    const sim::SimSample& first = report.timeline.front();
    const sim::SimSample& last = report.timeline.back();
    std::printf("  lost %zu creatures; RSS %lld kB at %s s, %lld kB at the end, peak %lld kB\n",
                last.lost, static_cast<long long>(first.rss_kb), fixed(first.t_s, 1).c_str(),
                static_cast<long long>(last.rss_kb), static_cast<long long>(report.peak_rss_kb));
    for (size_t i = 0; i < report.lost.size() && i < 5; ++i) {
        const sim::SimReport::Lost& l = report.lost[i];
        const vec3& p = l.creature.position_ws;
        std::printf("    lost: creature %u (%s), %s, at (%s, %s, %s)\n", unsigned(l.creature.id),
                    l.name.c_str(), sim::lostReasonName(l.creature.reason), fixed(p.x, 2).c_str(),
                    fixed(p.y, 2).c_str(), fixed(p.z, 2).c_str());
    }
    if (report.lost.size() > 5) std::printf("    ... (all in the report)\n");

    if (!opt.json.empty()) {
        if (Status st = sim::writeReport(report, opt.json); !st) return fail(st.error());
        std::printf("  report: %s\n", opt.json.c_str());
    }
    if (recorder.recording()) {
        auto st = recorder.stop();
        if (!st.ok()) return fail("--gltf " + st.error());
        std::printf(
            "  gltf: %s: %zu creatures, %zu frames, %zu nodes, %zu joints, %zu channels, %zu "
            "keys (%zu before reduction), %s MB; record %s s, build %s s, write %s s\n",
            st->path.c_str(), st->creatures, st->frames, st->nodes, st->joints, st->channels,
            st->keys, st->keys_unreduced, fixed(double(st->bytes) / 1e6, 2).c_str(),
            fixed(gltf_record_s, 3).c_str(), fixed(st->build_s, 3).c_str(),
            fixed(st->write_s, 3).c_str());
    }
    if (recording) {
        if (Status st = trace.save(); !st) return fail(st.error());
        std::printf("  record: %s (%llu rows)\n", opt.record.c_str(),
                    static_cast<unsigned long long>(trace.rows()));
    }
    return 0;
}
