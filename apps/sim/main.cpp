// tarsus-sim: runs a scene headless, prints a summary and optionally writes a JSON
// report and a CSV trace of every foot in every frame.
//
//   tarsus-sim [--scene FILE] [--terrain MESH --up y|z --scale S [--keep-obstacles]]
//              [--spawn NAME[:COUNT]]... [--count N] [--gait NAME|FILE] [--seconds S]
//              [--dt S] [--threads T] [--seed N] [--json REPORT] [--record TRACE.csv]
//              [--assets DIR] [--sample-every S]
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
// sim_cli.cpp (no I/O there; fuzzed by fuzz-cli).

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
        const bool fit = groups.empty();
        if (fit) {
            groups = scene::sceneSpecies(*desc, default_count);
            for (scene::SpawnGroup& g : groups)
                g.label = "--terrain " + opt.terrain + " (default crowd, " + g.creature + ")";
        }
        auto laid = scene::layoutOnTerrain(*desc, groups, assets_dir, built->terrain_bounds, fit);
        if (!laid.ok()) return fail(laid.error());
        groups = std::move(laid).value();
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
    const double setup_s = setup.elapsedS();
    // Which creature each id is, for the report's lost list (spawnScene spawns group by
    // group, in order).
    std::unordered_map<loco::CreatureId, std::string> names;
    {
        size_t k = 0;
        for (const scene::SceneSpawn& sp : desc->spawns)
            for (int i = 0; i < sp.count && k < ids->size(); ++i) names[(*ids)[k++]] = sp.creature;
    }

    const uint64_t frames = uint64_t(std::llround(opt.seconds / opt.dt));
    sim::FootTrace trace;
    const bool recording = !opt.record.empty();
    if (recording) trace.addFrame(0, 0.0, crowd);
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
        if (recording) trace.addFrame(f + 1, t, crowd);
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
    if (recording) {
        if (Status st = trace.save(opt.record); !st) return fail(st.error());
        std::printf("  trace: %s (%llu rows)\n", opt.record.c_str(),
                    static_cast<unsigned long long>(trace.rows()));
    }
    return 0;
}
