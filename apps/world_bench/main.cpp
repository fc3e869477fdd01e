// tarsus-world-bench: ray queries and per-frame commits of the Embree-backed World.
//   tarsus-world-bench [--benchmark_out=FILE --benchmark_out_format=json] | --version
// Terrain: "hills" 512 x 512 cells over 256 m (524k triangles), the size DEPENDENCIES.md
// measured. Rays point straight down from 5 m above the ground:
//   random    : anywhere on the terrain (what a crowd spread over the map asks for);
//   clustered : within 0.5 m of a spot that moves every 16 rays (candidate footprints).
// Commit: 100 moving obstacles (boxes, spheres, capsules; back-and-forth, rotation,
// path), update(t) + commit() per frame.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string_view>
#include <vector>

#include "tarsus/apps/cli_support.h"
#include "tarsus/core/rng.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

using namespace tarsus;
using namespace tarsus::world;

namespace {

constexpr float kSize = 256.0f;
constexpr int kCells = 512;
constexpr size_t kRays = 1 << 16;  // precomputed rays, cycled

struct Scene {
    std::unique_ptr<World> world = std::make_unique<World>();
    std::vector<Ray> random, clustered;
};

Scene& scene() {
    static Scene s = [] {
        Scene sc;
        TerrainSettings ts = defaultTerrainSettings(TerrainKind::kHills);
        ts.size_m = kSize;
        ts.cells = kCells;
        auto t = Terrain::generate(ts);
        if (!t.ok() || !sc.world->setTerrain(t->mesh()).ok()) std::abort();
        sc.world->commit();
        Rng rng(1);
        const float h = 0.5f * kSize - 1.0f;
        auto down = [&](float x, float z) {
            Ray r;
            r.origin_ws = vec3(x, t->heightAt(x, z) + 5.0f, z);
            r.direction_ws = vec3(0, -1, 0);
            r.t_max_m = 20.0f;
            return r;
        };
        for (size_t i = 0; i < kRays; ++i)
            sc.random.push_back(down(rng.uniform(-h, h), rng.uniform(-h, h)));
        vec2 spot(0.0f);
        for (size_t i = 0; i < kRays; ++i) {
            if (i % 16 == 0) spot = vec2(rng.uniform(-h, h), rng.uniform(-h, h));
            sc.clustered.push_back(
                down(spot.x + rng.uniform(-0.5f, 0.5f), spot.y + rng.uniform(-0.5f, 0.5f)));
        }
        return sc;
    }();
    return s;
}

void singleRays(benchmark::State& state, const std::vector<Ray>& rays) {
    const World& w = *scene().world;
    size_t i = size_t(state.thread_index()) * 7919, hits = 0;
    for (auto _ : state) {
        const RayHit h = w.raycast(rays[i++ & (kRays - 1)]);
        hits += h.hit;
        benchmark::DoNotOptimize(h);
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    // Per thread, averaged over threads: 1 means every ray found the ground.
    state.counters["hit_ratio"] =
        benchmark::Counter(double(hits) / double(std::max<int64_t>(1, int64_t(state.iterations()))),
                           benchmark::Counter::kAvgThreads);
}

void packetRays(benchmark::State& state, const std::vector<Ray>& rays) {
    const World& w = *scene().world;
    RayHit out[16];
    size_t i = (size_t(state.thread_index()) * 4099) & ~size_t(15);
    for (auto _ : state) {
        w.raycastBatch(std::span<const Ray>(&rays[i & (kRays - 1)], 16),
                       std::span<RayHit>(out, 16));
        i += 16;
        benchmark::DoNotOptimize(out);
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * 16);
}

void BM_RaySingleRandom(benchmark::State& s) { singleRays(s, scene().random); }
void BM_RaySingleClustered(benchmark::State& s) { singleRays(s, scene().clustered); }
void BM_RayPacket16Random(benchmark::State& s) { packetRays(s, scene().random); }
void BM_RayPacket16Clustered(benchmark::State& s) { packetRays(s, scene().clustered); }

void BM_CommitMovingObstacles(benchmark::State& state) {
    const int count = int(state.range(0));
    World w;
    TerrainSettings ts = defaultTerrainSettings(TerrainKind::kHills);
    ts.size_m = kSize;
    ts.cells = kCells;
    auto t = Terrain::generate(ts);
    if (!t.ok() || !w.setTerrain(t->mesh()).ok()) {
        state.SkipWithError("terrain");
        return;
    }
    Rng rng(2);
    for (int i = 0; i < count; ++i) {
        ObstacleDesc d;
        d.shape = ObstacleShape(i % 3);
        d.pose_ws[3] = vec4(rng.uniform(-100, 100), 3.0f, rng.uniform(-100, 100), 1.0f);
        d.motion.kind = MotionKind(1 + i % 3);
        d.motion.amplitude_ws = vec3(rng.uniform(-3, 3), 0.0f, rng.uniform(-3, 3));
        d.motion.path_ws = {vec3(d.pose_ws[3]), vec3(d.pose_ws[3]) + vec3(5, 0, 0),
                            vec3(d.pose_ws[3]) + vec3(5, 0, 5)};
        if (!w.addObstacle(d).ok()) {
            state.SkipWithError("obstacle");
            return;
        }
    }
    w.commit();
    float time_s = 0.0f;
    for (auto _ : state) {
        time_s += 1.0f / 60.0f;
        w.update(time_s);
        w.commit();
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    state.counters["obstacles"] = count;
}

}  // namespace

BENCHMARK(BM_RaySingleRandom)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_RaySingleClustered)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_RayPacket16Random)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_RayPacket16Clustered)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_CommitMovingObstacles)->Arg(100)->Unit(benchmark::kMicrosecond)->UseRealTime();

// BENCHMARK_MAIN, with the --version every program has (Google Benchmark reads the rest).
int main(int argc, char** argv) {
    if (argc == 2 && std::string_view(argv[1]) == "--version") {
        std::puts(apps::versionText("tarsus-world-bench").c_str());
        return 0;
    }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
