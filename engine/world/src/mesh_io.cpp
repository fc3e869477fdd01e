// Mesh loading and saving.
//
// Design note. OpenMesh does the parsing (OBJ, OFF, PLY, STL) and the polygon
// triangulation; this file only guards it and cleans its output:
//  1. prevalidateMeshFile() reads at most the first 64 KiB and the file size. It refuses
//     unknown extensions, empty files, UTF-16 text, binary bytes in a text header, and
//     element counts that the file cannot possibly hold (every vertex needs at least a
//     few bytes), so OpenMesh never reserves memory for a lying header. For binary STL
//     it also requires the exact size 84 + 50 n, which is how OpenMesh tells binary from
//     ASCII STL: a mismatch would make it parse binary bytes as text.
//  2. OpenMesh reads into a PolyMesh and triangulates it; its console output is muted
//     (our errors are one line).
//  3. The triangles are copied out with the up axis and the scale applied, dropping
//     non-finite vertices (and the triangles using them) and degenerate triangles;
//     non-manifold edges are counted on positions welded bit-exactly, because OpenMesh
//     duplicates vertices to add a non-manifold face.
//
// This file is the front end: it opens the file, applies the size limits, dispatches to
// the format's checks (PLY in mesh_ply.cpp; OFF, OBJ and STL in mesh_off_obj_stl.cpp;
// what they share in mesh_check.h), then runs OpenMesh and the repairs. It also saves.

#include "tarsus/world/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "mesh_check.h"
#include "tarsus/core/log.h"

namespace tarsus::world {
using namespace detail;
namespace {

using OmPolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;
using OmTriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

void muteOpenMesh() {
    static std::once_flag once;
    std::call_once(once, [] {
        omerr().disable();
        omlog().disable();
        omout().disable();
    });
}

bool looksUtf16(const std::string& head) {
    if (head.size() >= 2) {
        const auto b0 = static_cast<unsigned char>(head[0]),
                   b1 = static_cast<unsigned char>(head[1]);
        if ((b0 == 0xFF && b1 == 0xFE) || (b0 == 0xFE && b1 == 0xFF)) return true;
    }
    // ASCII text saved as UTF-16 without a byte-order mark: every other byte is zero.
    const size_t n = std::min<size_t>(head.size(), 64) & ~size_t(1);
    if (n < 8) return false;
    size_t zero_odd = 0, zero_even = 0;
    for (size_t i = 0; i < n; ++i)
        if (head[i] == 0) ++(i & 1 ? zero_odd : zero_even);
    return (zero_odd == n / 2 && zero_even == 0) || (zero_even == n / 2 && zero_odd == 0);
}

}  // namespace

std::string MeshLoadReport::repairsText() const {
    std::string s;
    auto line = [&](size_t n, const char* what) {
        if (n) s += std::to_string(n) + " " + what + "\n";
    };
    if (ignored_header_lines)
        s += std::to_string(ignored_header_lines) + " non-standard PLY header line" +
             (ignored_header_lines > 1 ? "s" : "") + " ignored (" + ignored_header_example + ")\n";
    line(nonfinite_vertices, "vertices with NaN or infinite coordinates dropped");
    line(nonfinite_triangles, "triangles using them dropped");
    line(degenerate_triangles, "degenerate triangles dropped");
    line(nonmanifold_edges, "non-manifold edges (shared by more than two triangles) kept");
    line(faces_dropped, "faces dropped by the reader (invalid or repeated vertex indices)");
    return s;
}

static Status prevalidate(const std::string& path, const MeshLoadSettings& s, HeaderInfo& info) {
    const std::string ext = lowerExtension(path);
    if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
        return fileError(path,
                         "unknown extension '" + ext + "' (expected .obj, .off, .ply or .stl)");
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) return fileError(path, "no such file");
    if (!std::filesystem::is_regular_file(status)) return fileError(path, "not a regular file");
    const uint64_t size = std::filesystem::file_size(path, ec);
    if (ec) return fileError(path, "cannot read its size (" + ec.message() + ")");
    if (size == 0) return fileError(path, "empty file");
    if (size > s.max_file_bytes)
        return fileError(path, "file too large (" + countText(size) + " bytes, limit " +
                                   countText(s.max_file_bytes) + ")");
    std::ifstream f(path, std::ios::binary);
    if (!f) return fileError(path, "cannot open for reading");
    std::string head(std::min<uint64_t>(size, kHeadBytes), '\0');
    f.read(head.data(), std::streamsize(head.size()));
    head.resize(size_t(f.gcount()));
    if (looksUtf16(head))
        return fileError(path, "UTF-16 text is not supported (save it as ASCII or UTF-8)");
    if (ext == ".off") {
        if (Status st = prevalidateOff(path, head, size, info, s); !st) return st;
        std::string magic;
        std::istringstream(head) >> magic;
        if (offIsBinary(head, magic)) return {};
        return scanAsciiOff(path, info, magic);
    }
    if (ext == ".ply") {
        if (Status st = prevalidatePly(path, head, size, info, s); !st) return st;
        const auto end = long(plyHeaderEnd(head));
        // The format the header parse read, never a search of the head: binary data may
        // hold the words "format ascii", and a binary file walked as text proves nothing
        // about the counts the binary reader will take from it.
        if (info.ply_format != "ascii") {
            auto start = binaryPlyDataStart(path, head, size_t(end));
            if (!start.ok()) return Error{start.error()};
            return scanBinaryPly(path, *start, size, info.ply_format == "binary_big_endian", info);
        }
        return scanAsciiPly(path, size_t(std::count(head.begin(), head.begin() + end, '\n')) + 2,
                            info);
    }
    if (ext == ".stl") {
        if (Status st = prevalidateStl(path, head, size); !st) return st;
        if (!stlLooksAscii(head)) return {};  // binary: NaN floats are repaired after reading
        return scanTextCoordinates(path, ext, 1, info);
    }
    const size_t bad = firstBinaryByte(head, head.size());
    if (bad != std::string::npos)
        return fileError(path,
                         "not a text OBJ file (binary byte at offset " + countText(bad) + ")");
    return scanTextCoordinates(path, ext, 1, info);
}

Status prevalidateMeshFile(const std::string& path, const MeshLoadSettings& s) {
    HeaderInfo info;
    return prevalidate(path, s, info);
}

Result<LoadedMesh> loadMesh(const std::string& path, const MeshLoadSettings& s) {
    if (!(s.scale > 0.0f) || !std::isfinite(s.scale))
        return fileError(path, "scale must be a finite number > 0, got " + std::to_string(s.scale));
    HeaderInfo info;
    if (Status st = prevalidate(path, s, info); !st) return Error{st.error()};

    muteOpenMesh();
    OmPolyMesh om;
    OpenMesh::IO::Options opt;
    bool read = false;
    if (!info.ply_ignored.empty()) {
        // The file without its non-standard header lines, read from memory.
        std::ifstream f(path, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        if (!f && !f.eof()) return fileError(path, "cannot read it");
        for (auto it = info.ply_ignored.rbegin(); it != info.ply_ignored.rend(); ++it)
            if (it->second <= bytes.size()) bytes.erase(it->first, it->second - it->first);
        std::istringstream stream(std::move(bytes), std::ios::binary);
        read = OpenMesh::IO::read_mesh(om, stream, ".ply", opt);
    } else {
        read = OpenMesh::IO::read_mesh(om, path, opt);
    }
    if (!read)
        return fileError(path, "OpenMesh could not read it (malformed or unsupported contents)");
    LoadedMesh out;
    MeshLoadReport& rep = out.report;
    rep.ignored_header_lines = info.ply_ignored.size();
    if (!info.ply_ignored.empty())
        rep.ignored_header_example =
            "line " + countText(info.ply_ignored_line) + ": '" + info.ply_ignored_text + "'";
    rep.file_vertices = om.n_vertices();
    rep.file_faces = om.n_faces();
    if (info.faces != kUnknown && info.faces > rep.file_faces)
        rep.faces_dropped = info.faces - rep.file_faces;
    if (rep.file_vertices == 0) return fileError(path, "no vertices");
    if (rep.file_faces == 0 && rep.faces_dropped > 0)
        return fileError(path, "none of its " + countText(rep.faces_dropped) +
                                   " faces could be read (invalid vertex indices?)");
    if (rep.file_faces == 0)
        return fileError(
            path, "no faces (a point cloud of " + countText(rep.file_vertices) + " vertices?)");
    om.triangulate();

    // Positions in world axes; non-finite ones marked.
    const mat3 up_rot = s.up == UpAxis::kZ ? mat3(vec3(1, 0, 0), vec3(0, 0, -1), vec3(0, 1, 0))
                                           : mat3(1.0f);  // columns: images of x, y, z
    std::vector<vec3> world(om.n_vertices());
    std::vector<uint8_t> finite(om.n_vertices());
    for (auto vh : om.vertices()) {
        const auto& p = om.point(vh);
        const vec3 v = up_rot * (vec3(p[0], p[1], p[2]) * s.scale);
        world[size_t(vh.idx())] = v;
        finite[size_t(vh.idx())] = isFinite(v);
        if (!isFinite(v)) ++rep.nonfinite_vertices;
    }

    std::vector<uint32_t> remap(om.n_vertices(), UINT32_MAX);
    TriangleMesh& m = out.mesh;
    m.triangles.reserve(om.n_faces());
    for (auto fh : om.faces()) {
        uint32_t idx[3];
        int k = 0;
        for (auto vh : om.fv_range(fh)) {
            if (k < 3) idx[k] = uint32_t(vh.idx());
            ++k;
        }
        if (k != 3) {  // triangulate() leaves only triangles; anything else is broken
            ++rep.degenerate_triangles;
            continue;
        }
        if (!finite[idx[0]] || !finite[idx[1]] || !finite[idx[2]]) {
            ++rep.nonfinite_triangles;
            continue;
        }
        const vec3 a = world[idx[0]], b = world[idx[1]], c = world[idx[2]];
        const float lmax2 =
            std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b), glm::dot(a - c, a - c)});
        const float cross = glm::length(glm::cross(b - a, c - a));
        if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2] || !(cross > 1e-6f * lmax2)) {
            ++rep.degenerate_triangles;
            continue;
        }
        std::array<uint32_t, 3> t{};
        for (int j = 0; j < 3; ++j) {
            if (remap[idx[j]] == UINT32_MAX) {
                remap[idx[j]] = uint32_t(m.positions.size());
                m.positions.push_back(world[idx[j]]);
            }
            t[size_t(j)] = remap[idx[j]];
        }
        m.triangles.push_back(t);
    }
    if (m.triangles.empty())
        return fileError(path, "no valid triangles (" + countText(rep.degenerate_triangles) +
                                   " degenerate, " + countText(rep.nonfinite_triangles) +
                                   " with non-finite vertices)");

    // Non-manifold edges, on bit-exactly welded positions.
    {
        auto key = [](const vec3& p) {
            uint32_t b[3];
            std::memcpy(b, &p, sizeof b);
            return (uint64_t(b[0]) * 0x9E3779B97F4A7C15ull) ^
                   (uint64_t(b[1]) * 0xC2B2AE3D27D4EB4Full) ^
                   (uint64_t(b[2]) * 0x165667B19E3779F9ull);
        };
        std::unordered_map<uint64_t, uint32_t> weld;
        std::vector<uint32_t> welded(m.positions.size());
        weld.reserve(m.positions.size());
        for (size_t i = 0; i < m.positions.size(); ++i)
            welded[i] = weld.emplace(key(m.positions[i]), uint32_t(weld.size())).first->second;
        std::unordered_map<uint64_t, uint32_t> edges;
        edges.reserve(m.triangles.size() * 3 / 2 + 1);
        for (const auto& t : m.triangles)
            for (int j = 0; j < 3; ++j) {
                uint64_t a = welded[t[size_t(j)]], b = welded[t[size_t((j + 1) % 3)]];
                if (a > b) std::swap(a, b);
                if (++edges[(a << 32) | b] == 3) ++rep.nonmanifold_edges;
            }
    }

    m.computeNormals();
    rep.triangles = m.triangles.size();
    rep.bounds = m.bounds();
    if (rep.repaired()) {
        std::string text = rep.repairsText();
        std::replace(text.begin(), text.end(), '\n', ';');
        logWarning(path + ": repaired: " + text);
    }
    return out;
}

Status saveMesh(const TriangleMesh& mesh, const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext != ".obj" && ext != ".ply")
        return fileError(path,
                         "unknown extension '" + ext + "' for export (expected .obj or .ply)");
    if (mesh.triangles.empty())
        return fileError(path, "nothing to write: the mesh has no triangles");
    muteOpenMesh();
    OmTriMesh om;
    om.reserve(mesh.positions.size(), mesh.triangles.size() * 3 / 2, mesh.triangles.size());
    std::vector<OmTriMesh::VertexHandle> vh;
    vh.reserve(mesh.positions.size());
    for (const vec3& p : mesh.positions)
        vh.push_back(om.add_vertex(OmTriMesh::Point(p.x, p.y, p.z)));
    size_t failed = 0;
    for (const auto& t : mesh.triangles)
        if (!om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]).is_valid()) ++failed;
    if (failed)
        return fileError(
            path, countText(failed) + " non-manifold triangles cannot be written through OpenMesh");

    const std::string tmp = path + ".tmp" + ext;
    OpenMesh::IO::Options opt;
    if (ext == ".ply")
        opt = OpenMesh::IO::Options(OpenMesh::IO::Options::Binary | OpenMesh::IO::Options::LSB);
    if (!OpenMesh::IO::write_mesh(om, tmp, opt, 9)) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        return fileError(path, "cannot write (OpenMesh failed; is the folder writable?)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        return fileError(path, "cannot replace the file (" + ec.message() + ")");
    }
    return {};
}

}  // namespace tarsus::world
