// tarsus-terrain: inspect terrain meshes and write procedural ones.
//   tarsus-terrain info FILE [--up y|z] [--scale S]
//   tarsus-terrain generate KIND [--seed N] [--size M] [--cells N] --out FILE.obj|.ply
// Exit status: 0 success, 2 bad file or argument (one line on stderr), 1 other failure.
// The command line is parsed by terrain_cli.cpp (no I/O there; fuzzed by fuzz-cli).

#include <cstdio>
#include <string>

#include "tarsus/core/log.h"
#include "tarsus/world/mesh_io.h"
#include "tarsus/world/terrain.h"
#include "terrain_cli.h"

using namespace tarsus;
using namespace tarsus::world;

namespace {

constexpr int kBadInput = 2;
constexpr int kFailure = 1;

int fail(int code, const std::string& message) {
    std::fprintf(stderr, "tarsus-terrain: %s\n", message.c_str());
    return code;
}

int info(const std::string& file, const std::string& up, float scale) {
    MeshLoadSettings s;
    s.up = up == "z" ? UpAxis::kZ : UpAxis::kY;
    s.scale = scale;
    auto r = loadMesh(file, s);
    if (!r) return fail(kBadInput, r.error());
    const MeshLoadReport& rep = r->report;
    const Bounds& b = rep.bounds;
    std::printf("file: %s\n", file.c_str());
    std::printf("file vertices: %zu\nfile faces: %zu\n", rep.file_vertices, rep.file_faces);
    std::printf("vertices: %zu\ntriangles: %zu\n", r->mesh.vertexCount(), rep.triangles);
    std::printf("bounds min: %.6g %.6g %.6g\nbounds max: %.6g %.6g %.6g\n", b.min_ws.x, b.min_ws.y,
                b.min_ws.z, b.max_ws.x, b.max_ws.y, b.max_ws.z);
    const vec3 size = b.max_ws - b.min_ws;
    std::printf("size: %.6g x %.6g x %.6g m (y up)\n", size.x, size.y, size.z);
    const std::string repairs = rep.repairsText();
    std::printf("repairs: %s\n", repairs.empty() ? "none" : "");
    if (!repairs.empty()) std::printf("%s", repairs.c_str());
    return 0;
}

int generate(TerrainKind kind, const std::string& kind_name, uint64_t seed, float size, int cells,
             const std::string& out) {
    TerrainSettings s = defaultTerrainSettings(kind);
    s.seed = seed;
    s.size_m = size;
    s.cells = cells;
    auto t = Terrain::generate(s);
    if (!t) return fail(kBadInput, t.error());
    if (Status st = saveMesh(t->mesh(), out); !st) return fail(kFailure, st.error());
    std::printf("wrote %s: %s, seed %llu, %.6g m, %d cells, %zu triangles\n", out.c_str(),
                kind_name.c_str(), static_cast<unsigned long long>(seed), double(size), cells,
                t->mesh().triangleCount());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    setLogLevel(LogLevel::kError);  // repairs are printed by `info` itself
    const auto cli = terrain_app::parseCommandLine(argc, argv);
    if (const int status = apps::finishCli(cli); status >= 0) return status;
    const terrain_app::Options& o = cli.options;
    try {
        if (o.command == terrain_app::Command::kInfo) return info(o.file, o.up, o.scale);
        return generate(o.kind, o.kind_name, o.seed, o.size_m, o.cells, o.out);
    } catch (const std::exception& e) {
        return fail(kFailure, e.what());
    }
}
