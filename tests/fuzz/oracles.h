#pragma once
// What every loader promises on any input, as checks shared by the fuzz targets (which
// trap on a failure, so that libFuzzer saves the input) and by tarsus-reliability-tests
// (which replays the seed corpus and every saved reproducer through the same checks,
// without a fuzzer). Each check returns "" when the promise holds, else what broke.
//
//  - a refusal is one non-empty line that starts with "FILE: " (docs/reliability.md);
//  - warnings have the same form;
//  - an accepted creature, gait or scene saves to text that loads back, without
//    warnings, to the same description (load(save(x)) == x);
//  - an accepted mesh has triangles, finite positions and normals, valid and distinct
//    indices, and finite bounds that hold every vertex.
// Crashes, leaks, hangs and undefined behaviour are the sanitizers' and libFuzzer's part.

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "message_line.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"
#include "tarsus/scene/json_file.h"
#include "tarsus/scene/scene.h"
#include "tarsus/world/mesh_io.h"

namespace tarsus::fuzz {

/// Parse, then save and parse again (see the file comment).
template <class Parse, class ToJson, class Same>
std::string checkJsonLoader(std::string_view text, const std::string& label, Parse parse,
                            ToJson to_json, Same same) {
    scene::Warnings warnings;
    auto parsed = parse(text, label, &warnings);
    if (!parsed.ok()) return checkMessageLine(parsed.error(), label);
    for (const std::string& w : warnings)
        if (std::string bad = checkMessageLine(w, label); !bad.empty()) return "warning: " + bad;
    const std::string saved = to_json(*parsed);
    scene::Warnings again_warnings;
    auto again = parse(saved, label, &again_warnings);
    if (!again.ok()) return "the saved text does not load again: " + again.error();
    if (!same(*parsed, *again)) return "load(save(x)) differs from x";
    if (!again_warnings.empty())
        return "the saved text loads with a warning: " + again_warnings.front();
    return {};
}

inline std::string checkCreatureText(std::string_view text, const std::string& label) {
    return checkJsonLoader(
        text, label,
        [](std::string_view t, const std::string& l, scene::Warnings* w) {
            return scene::parseCreature(t, l, w);
        },
        scene::creatureToJson, scene::sameCreature);
}

inline std::string checkGaitText(std::string_view text, const std::string& label) {
    return checkJsonLoader(
        text, label,
        [](std::string_view t, const std::string& l, scene::Warnings* w) {
            return scene::parseGait(t, l, w);
        },
        scene::gaitToJson, scene::sameGait);
}

/// Only the file is parsed: buildWorld would generate terrains as large as it asks for.
inline std::string checkSceneText(std::string_view text, const std::string& label) {
    return checkJsonLoader(
        text, label,
        [](std::string_view t, const std::string& l, scene::Warnings* w) {
            return scene::parseScene(t, l, w);
        },
        scene::sceneToJson, scene::sameScene);
}

inline bool finite3(const vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// The mesh fuzz input: byte 0 picks the extension (low two bits: .obj .off .ply .stl)
/// and the up axis (bit 2: z); the remaining bytes are the file, written to a temporary
/// file (one per process) that world::loadMesh reads like any other.
inline std::string checkMeshInput(const uint8_t* data, size_t size) {
    if (size == 0) return {};
    static const char* const kExtensions[4] = {".obj", ".off", ".ply", ".stl"};
    const std::string path =
        (std::filesystem::temp_directory_path() /
         ("tarsus-fuzz-mesh-" + std::to_string(::getpid()) + kExtensions[data[0] & 3u]))
            .string();
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
        if (!out) return "cannot write the temporary file " + path;
    }
    world::MeshLoadSettings settings;
    settings.up = (data[0] & 4u) ? world::UpAxis::kZ : world::UpAxis::kY;
    auto loaded = world::loadMesh(path, settings);
    std::error_code ec;
    std::filesystem::remove(path, ec);
    if (!loaded.ok()) return checkMessageLine(loaded.error(), path);

    const world::TriangleMesh& mesh = loaded->mesh;
    const world::MeshLoadReport& report = loaded->report;
    const world::Bounds& b = report.bounds;
    if (mesh.triangleCount() == 0) return "accepted a mesh without triangles";
    if (report.triangles != mesh.triangleCount()) return "report.triangles differs from the mesh";
    if (mesh.normals.size() != mesh.positions.size()) return "normals missing";
    if (!finite3(b.min_ws) || !finite3(b.max_ws)) return "non-finite bounds";
    for (const vec3& p : mesh.positions) {
        if (!finite3(p)) return "non-finite vertex kept";
        if (p.x < b.min_ws.x || p.x > b.max_ws.x || p.y < b.min_ws.y || p.y > b.max_ws.y ||
            p.z < b.min_ws.z || p.z > b.max_ws.z)
            return "vertex outside the reported bounds";
    }
    for (const vec3& n : mesh.normals)
        if (!finite3(n)) return "non-finite normal";
    for (const auto& t : mesh.triangles) {
        if (t[0] >= mesh.vertexCount() || t[1] >= mesh.vertexCount() || t[2] >= mesh.vertexCount())
            return "triangle index out of range";
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return "repeated-index triangle kept";
    }
    return {};
}

}  // namespace tarsus::fuzz
