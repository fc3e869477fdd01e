#pragma once
// Mesh files: OBJ, OFF, PLY and STL through OpenMesh's readers and writers.
//
// Loading never trusts the file: a cheap pre-validation of the header (extension,
// emptiness, UTF-16 / binary garbage, element counts against the file size) runs
// before OpenMesh sees it, so that a header claiming 10^12 vertices is refused instead
// of allocated. After OpenMesh has read and triangulated the polygons, the mesh is
// cleaned: non-finite vertices and degenerate triangles are dropped and counted,
// non-manifold edges are counted (kept: a terrain may legitimately have them).

#include <string>

#include "tarsus/core/result.h"
#include "tarsus/world/triangle_mesh.h"

namespace tarsus::world {

/// Which file axis points up. The world is y-up: a z-up file is rotated by -90° about
/// x, so that file +z becomes world +y (and file +y becomes world -z).
enum class UpAxis : uint8_t { kY = 0, kZ = 1 };

struct MeshLoadSettings {
    UpAxis up = UpAxis::kY;  ///< the file's up axis. default: y
    float scale = 1.0f;      ///< multiplies every coordinate; > 0, finite. default: 1
    /// Largest file accepted. unit: byte. default: 1 GiB
    uint64_t max_file_bytes = uint64_t(1) << 30;
    /// Largest vertex or face count accepted from a header. default: 50 million
    uint64_t max_elements = 50'000'000;
};

/// What the loader found and repaired.
struct MeshLoadReport {
    size_t file_vertices = 0;         ///< vertices read from the file
    size_t file_faces = 0;            ///< faces (polygons) read from the file
    size_t triangles = 0;             ///< triangles kept after triangulation and repairs
    size_t nonfinite_vertices = 0;    ///< vertices with NaN/inf coordinates (dropped)
    size_t nonfinite_triangles = 0;   ///< triangles dropped because they used one
    size_t degenerate_triangles = 0;  ///< zero-area or repeated-index triangles dropped
    size_t nonmanifold_edges = 0;     ///< edges shared by more than two triangles (kept)
    /// Faces the file declares (OFF/PLY header, OBJ 'f' lines) that the reader dropped:
    /// invalid or repeated vertex indices. 0 when the format does not tell (STL).
    size_t faces_dropped = 0;
    /// PLY header lines of no PLY keyword (exporters' notes such as Blender 2.4x's bare
    /// "Created by Blender3D 247 - www.blender.org"), skipped as other readers do.
    size_t ignored_header_lines = 0;
    /// The first of them, e.g. "line 3: 'Created by Blender3D 247'"; empty if none.
    std::string ignored_header_example;
    Bounds bounds;  ///< of the kept mesh, in world axes. unit: meter
    /// True when anything was dropped or noted.
    bool repaired() const {
        return nonfinite_vertices || degenerate_triangles || nonmanifold_edges || faces_dropped ||
               nonfinite_triangles || ignored_header_lines;
    }
    /// One line per repair, e.g. "dropped 3 degenerate triangles"; empty if none.
    std::string repairsText() const;
};

struct LoadedMesh {
    TriangleMesh mesh;  ///< y-up, scaled, with normals
    MeshLoadReport report;
};

/// Loads FILE (.obj .off .ply .stl, any case). Errors are one line: "FILE: problem".
/// Repairs are counted in the report and logged once as a warning.
Result<LoadedMesh> loadMesh(const std::string& path, const MeshLoadSettings& settings = {});

/// Checks a file's header before any reader sees it (exposed for tests and tools).
/// Returns "FILE: problem" on refusal.
Status prevalidateMeshFile(const std::string& path, const MeshLoadSettings& settings = {});

/// Writes the mesh to .obj (ASCII, 9 significant digits: floats round-trip) or .ply
/// (binary little endian) through OpenMesh, atomically (temp file then rename).
Status saveMesh(const TriangleMesh& mesh, const std::string& path);

}  // namespace tarsus::world
