// tarsus-terrain: inspect terrain meshes and write procedural ones.
//   tarsus-terrain info FILE [--up y|z] [--scale S]
//   tarsus-terrain generate KIND [--seed N] [--size M] [--cells N] --out FILE.obj|.ply
// Exit status: 0 success, 2 bad file or argument (one line on stderr), 1 other failure.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

#include "tarsus/core/log.h"
#include "tarsus/world/mesh_io.h"
#include "tarsus/world/terrain.h"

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

int generate(const std::string& kind_name, uint64_t seed, float size, int cells,
             const std::string& out) {
    const auto kind = parseTerrainKind(kind_name);
    if (!kind)
        return fail(kBadInput,
                    "unknown terrain kind '" + kind_name +
                        "' (expected flat, hills, ramp, stairs, boulders, gaps or playground)");
    TerrainSettings s = defaultTerrainSettings(*kind);
    s.seed = seed;
    s.size_m = size;
    s.cells = cells;
    auto t = Terrain::generate(s);
    if (!t) return fail(kBadInput, t.error());
    const std::string ext = out.size() >= 4 ? out.substr(out.size() - 4) : "";
    if (ext != ".obj" && ext != ".ply")
        return fail(kBadInput, out + ": output must end in .obj or .ply");
    if (Status st = saveMesh(t->mesh(), out); !st) return fail(kFailure, st.error());
    std::printf("wrote %s: %s, seed %llu, %.6g m, %d cells, %zu triangles\n", out.c_str(),
                kind_name.c_str(), static_cast<unsigned long long>(seed), double(size), cells,
                t->mesh().triangleCount());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    setLogLevel(LogLevel::kError);  // repairs are printed by `info` itself
    CLI::App app{"tarsus-terrain: inspect terrain meshes and write procedural terrains"};
    app.require_subcommand(1);

    std::string file, up = "y";
    float scale = 1.0f;
    CLI::App* info_cmd =
        app.add_subcommand("info", "print counts, bounds and repairs of a mesh file");
    info_cmd->add_option("FILE", file, "mesh file (.obj .off .ply .stl)")->required();
    info_cmd->add_option("--up", up, "the file's up axis")->check(CLI::IsMember({"y", "z"}));
    info_cmd->add_option("--scale", scale, "scale applied to every coordinate (> 0)")
        ->check(CLI::PositiveNumber);

    std::string kind, out;
    uint64_t seed = 1;
    float size = 64.0f;
    int cells = 256;
    CLI::App* gen_cmd = app.add_subcommand("generate", "write a procedural terrain");
    gen_cmd->add_option("KIND", kind, "flat, hills, ramp, stairs, boulders, gaps or playground")
        ->required();
    gen_cmd->add_option("--seed", seed, "random seed");
    gen_cmd->add_option("--size", size, "side of the square terrain, meters")
        ->check(CLI::PositiveNumber);
    gen_cmd->add_option("--cells", cells, "grid cells per side (1-4096)")
        ->check(CLI::Range(1, 4096));
    gen_cmd->add_option("--out", out, "output file (.obj or .ply)")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string what = e.what();
        for (char& c : what)
            if (c == '\n') c = ' ';
        return fail(kBadInput, what);
    }
    try {
        if (*info_cmd) return info(file, up, scale);
        return generate(kind, seed, size, cells, out);
    } catch (const std::exception& e) {
        return fail(kFailure, e.what());
    }
}
