#include "crowd_bench.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <memory>

#include "tarsus/core/memory.h"
#include "tarsus/core/rng.h"
#include "tarsus/core/timer.h"
#include "tarsus/scene/assets.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

namespace tarsus::bench {
namespace {

constexpr float kDt = 1.0f / 60.0f;

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const size_t i = size_t(pos);
    const double f = pos - double(i);
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

struct Species {
    loco::CreatureDesc creature;
    loco::GaitDesc gait;
    float span_m = 0.1f;
};

Result<Species> loadSpecies(const std::string& assets, const std::string& name) {
    auto c = scene::loadCreatureRef(name, ".", assets);
    if (!c) return Error{c.error()};
    auto g = scene::loadGaitRef(c->default_gait, ".", assets);
    if (!g) return Error{g.error()};
    Species s{std::move(c).value(), std::move(g).value(), 0.1f};
    for (const auto& leg : s.creature.legs)
        s.span_m = std::max(s.span_m, glm::length(leg.rest_foot_bs));
    return s;
}

}  // namespace

const char* ikName(loco::IkSolverKind k) {
    switch (k) {
        case loco::IkSolverKind::kConstrainedFabrik: return "fabrik";
        case loco::IkSolverKind::kUnconstrainedFabrik: return "fabrik-unconstrained";
        case loco::IkSolverKind::kTwoBone: return "two-bone";
    }
    return "?";
}

std::vector<std::string> shippedCreatures(const std::string& assets_dir) {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(assets_dir + "/creatures", ec))
        if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    return names;
}

Result<BenchResult> runBench(const BenchConfig& cfg, const std::string& assets) {
    Stopwatch total_wall;
    // Species.
    std::vector<Species> species;
    std::vector<std::string> names;
    std::vector<int> weights;
    if (!cfg.mix.empty()) {
        for (const auto& [name, weight] : cfg.mix) {
            names.push_back(name);
            weights.push_back(std::max(1, weight));
        }
    } else {
        names = cfg.species == "mixed" ? shippedCreatures(assets)
                                       : std::vector<std::string>{cfg.species};
        weights.assign(names.size(), 1);
    }
    if (names.empty()) return Error{assets + "/creatures: no creature files found"};
    for (const auto& n : names) {
        auto s = loadSpecies(assets, n);
        if (!s) return Error{(cfg.mix.empty() ? "--species " : "--spawn ") + n + ": " + s.error()};
        species.push_back(std::move(s).value());
    }
    float span = 0.0f;
    for (const auto& s : species) span = std::max(span, s.span_m);

    // The playground terrain, large enough for the crowd at about 3 spans apart.
    const float spacing = 3.0f * span;
    world::TerrainSettings ts = world::defaultTerrainSettings(world::TerrainKind::kPlayground);
    ts.seed = cfg.seed;
    ts.size_m = std::clamp(std::sqrt(float(cfg.creatures)) * spacing * 1.6f, 64.0f, 4000.0f);
    ts.cells = 256;
    auto terrain = world::Terrain::generate(ts);
    if (!terrain) return Error{terrain.error()};
    auto world = std::make_unique<world::World>();
    if (Status st = world->setTerrain(terrain->mesh()); !st) return Error{st.error()};

    // Crates (walkable and forbidden) and a few moving obstacles, about one per 100 m².
    Rng rng(cfg.seed * 7919 + 3);
    const float half = ts.size_m * 0.45f;
    const int crates = std::clamp(int(ts.size_m * ts.size_m / 100.0f), 8, 400);
    for (int i = 0; i < crates; ++i) {
        world::ObstacleDesc d;
        d.shape = world::ObstacleShape::kBox;
        d.half_extents_m =
            vec3(rng.uniform(0.2f, 0.6f), rng.uniform(0.1f, 0.3f), rng.uniform(0.2f, 0.6f));
        d.tag = i % 3 == 0 ? world::SurfaceTag::kForbidden : world::SurfaceTag::kWalkable;
        const float x = rng.uniform(-half, half), z = rng.uniform(-half, half);
        d.pose_ws = glm::translate(mat4(1.0f),
                                   vec3(x, terrain->heightAt(x, z) + d.half_extents_m.y * 0.8f, z));
        if (i % 10 == 0) {
            d.motion.kind = world::MotionKind::kBackAndForth;
            d.motion.amplitude_ws = vec3(rng.uniform(0.5f, 2.0f), 0.0f, 0.0f);
            d.motion.period_s = rng.uniform(3.0f, 8.0f);
        }
        if (auto id = world->addObstacle(d); !id) return Error{id.error()};
    }
    world->commit();

    loco::CrowdSettings cs;
    cs.seed = cfg.seed;
    cs.lod.enabled = cfg.lod;
    cs.trajectory_tests = cfg.trajectories;
    cs.ik_solver = cfg.ik;
    cs.quality_metrics = true;

    std::unique_ptr<tbb::global_control> limit = std::make_unique<tbb::global_control>(
        tbb::global_control::max_allowed_parallelism, size_t(std::max(1, cfg.threads)));
    loco::Crowd crowd(*world, cs);
    // The demo's camera: 12 m from the centre, looking down at it.
    crowd.setCamera(vec3(0.0f, terrain->heightAt(0, 0) + 7.0f, 10.0f));

    // Spawn on a jittered grid; each walks toward a goal across the terrain.
    const int per_row = std::max(1, int(std::ceil(std::sqrt(float(cfg.creatures)))));
    const float grid = spacing;
    std::vector<int> spawned(species.size(), 0);
    for (int i = 0; i < cfg.creatures; ++i) {
        // The species furthest below its share (spawned / weight smallest; ties: first),
        // compared exactly in integers.
        size_t pick = 0;
        for (size_t k = 1; k < species.size(); ++k)
            if (int64_t(spawned[k]) * weights[pick] < int64_t(spawned[pick]) * weights[k]) pick = k;
        ++spawned[pick];
        const Species& s = species[pick];
        const float gx = (float(i % per_row) - 0.5f * float(per_row - 1)) * grid +
                         rng.uniform(-0.2f, 0.2f) * grid;
        const float gz = (float(i / per_row) - 0.5f * float(per_row - 1)) * grid +
                         rng.uniform(-0.2f, 0.2f) * grid;
        loco::SpawnDesc sd;
        sd.position_ws = vec3(gx, terrain->heightAt(gx, gz), gz);
        sd.heading_rad = rng.uniform(-kPi, kPi);
        auto id = crowd.spawn(s.creature, s.gait, sd);
        if (!id) return Error{s.creature.name + ": " + id.error()};
        const float a = rng.uniform(-kPi, kPi);
        const float r = rng.uniform(10.0f, 30.0f) * std::max(span, 0.1f) / 0.3f;
        vec3 goal = sd.position_ws + vec3(std::cos(a), 0, std::sin(a)) * r;
        goal.x = std::clamp(goal.x, -half, half);
        goal.z = std::clamp(goal.z, -half, half);
        goal.y = terrain->heightAt(goal.x, goal.z);
        crowd.setGoal(*id, goal);
    }

    double t = 0.0;
    auto frame = [&]() {
        t += kDt;
        world->update(float(t));
        world->commit();
        crowd.step(kDt);
    };
    // Warm-up, then the measured steps. Both stop early once their wall-time budget is
    // spent (big crowds): the warm-up after at least 3 steps, the measurement after at
    // least min_steps, so that a 100,000-creature configuration takes a bounded time.
    const int warm = std::max(1, int(cfg.warmup_seconds / kDt));
    int warm_done = 0;
    Stopwatch warm_wall;
    for (; warm_done < warm; ++warm_done) {
        if (warm_done >= 3 && cfg.max_warmup_wall_seconds > 0.0f &&
            warm_wall.elapsedS() > double(cfg.max_warmup_wall_seconds))
            break;
        frame();
    }
    crowd.resetMetrics();

    const int steps = std::max(3, int(cfg.seconds / kDt));
    const int min_steps = std::clamp(cfg.min_steps, 3, steps);
    std::vector<double> ms;
    ms.reserve(size_t(steps));
    loco::StageTimes sum;
    Stopwatch measure_wall;
    for (int i = 0; i < steps; ++i) {
        if (i >= min_steps && cfg.max_wall_seconds > 0.0f &&
            measure_wall.elapsedS() > double(cfg.max_wall_seconds))
            break;
        Stopwatch sw;
        frame();
        ms.push_back(sw.elapsedMs());
        const loco::StageTimes st = crowd.lastStageTimes();
        sum.controller_ns += st.controller_ns;
        sum.gait_ns += st.gait_ns;
        sum.planner_ns += st.planner_ns;
        sum.pelvis_ns += st.pelvis_ns;
        sum.ik_ns += st.ik_ns;
        sum.rays += st.rays;
        for (size_t k = 0; k < loco::kFrameStageCount; ++k) {
            sum.stage_ns[k] += st.stage_ns[k];
            sum.stage_rays[k] += st.stage_rays[k];
        }
    }
    const int measured = int(ms.size());

    BenchResult r;
    r.config = cfg;
    r.steps = measured;
    r.warmup_steps = warm_done;
    r.step_ms_median = percentile(ms, 0.5);
    r.step_ms_p95 = percentile(ms, 0.95);
    r.us_per_creature = r.step_ms_median * 1000.0 / double(cfg.creatures);
    const double n = double(measured) * 1000.0;  // ns → µs per step
    r.stages_us = {double(sum.controller_ns) / n, double(sum.gait_ns) / n,
                   double(sum.planner_ns) / n, double(sum.pelvis_ns) / n, double(sum.ik_ns) / n};
    r.rays_per_step = double(sum.rays) / double(measured);
    for (size_t k = 0; k < loco::kFrameStageCount; ++k) {
        r.frame_stage_us[k] = double(sum.stage_ns[k]) / n;
        r.frame_stage_rays[k] = double(sum.stage_rays[k]) / double(measured);
    }
    r.metrics = crowd.metrics();
    r.state_bytes_per_creature = double(crowd.stateBytes()) / double(cfg.creatures);
    for (loco::CreatureId id : crowd.ids()) ++r.lod_counts[size_t(crowd.pose(id).lod)];
    r.peak_rss_mb = double(peakRssKb()) / 1024.0;
    r.wall_s = total_wall.elapsedS();
    return r;
}

}  // namespace tarsus::bench
