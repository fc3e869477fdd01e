#pragma once
// What the mesh file checks share (internal to tarsus::world, not installed): the limits,
// what the pre-validation learns about a file (HeaderInfo), one-line errors, count and
// number parsing, and a token reader. Below them, the per-format checks that the loader's
// front end (mesh_io.cpp) calls: PLY in mesh_ply.cpp, OFF, OBJ and STL in
// mesh_off_obj_stl.cpp. None of these files includes OpenMesh.

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tarsus/core/result.h"
#include "tarsus/world/mesh_io.h"

namespace tarsus::world::detail {

inline constexpr size_t kHeadBytes = 64 * 1024;  // how much of a file the pre-validation reads
inline constexpr uint64_t kUnknown = UINT64_MAX;
// Most corners a face may have: OpenMesh's importer compares every pair of a face's
// corners, so a face of a million corners took minutes (quadratic). Terrain meshes have
// triangles and quads; big caps have hundreds.
inline constexpr uint64_t kMaxFaceCorners = 4096;

/// "a face with N corners (limit ...)", for every format's refusal of one.
std::string tooManyCorners(uint64_t n);

// What the pre-validation learned about the file.
struct HeaderInfo {
    uint64_t faces = kUnknown;  // faces the file declares (header) or holds (OBJ 'f' lines)
    // PLY: each element's name, count and properties (true: a list), in file order.
    struct PlyProperty {
        bool list = false;
        std::string type;        // the scalar's type, or the list's item type
        std::string count_type;  // a list's count type
        std::string name;
    };
    struct PlyElement {
        std::string name;
        uint64_t count = 0;
        std::vector<PlyProperty> props;
    };
    std::vector<PlyElement> ply;
    std::string ply_format;  // PLY: "ascii", "binary_little_endian" or "binary_big_endian"
    uint64_t off_vertices = 0;  // OFF: the counts of line 2
    uint64_t off_faces = 0;
    // PLY: header lines of no PLY keyword that exporters write (Blender 2.4x's bare
    // "Created by Blender3D 247 - www.blender.org"): byte ranges [begin, end) with their
    // newline, removed before OpenMesh reads the file.
    std::vector<std::pair<size_t, size_t>> ply_ignored;
    size_t ply_ignored_line = 0;   // line number of the first one
    std::string ply_ignored_text;  // and its text (shortened)
};

/// The one-line error "PATH: problem".
Error fileError(const std::string& path, const std::string& problem);

/// Index of the first byte in [0, n) that cannot appear in a text mesh file, or npos.
size_t firstBinaryByte(const std::string& s, size_t n);

/// Parses an element count: 1 to 19 decimal digits, nothing else (no sign, no blanks).
bool parseCount(const std::string& token, uint64_t& out);

/// A count in messages.
std::string countText(uint64_t n);

/// Refuses counts above the settings' limit, and counts whose smallest records
/// (`min_bytes` in all) the file cannot hold.
Status checkCounts(const std::string& path, uint64_t vertices, uint64_t faces, uint64_t min_bytes,
                   uint64_t file_bytes, const MeshLoadSettings& s);

// A decimal number as libstdc++'s `>> float` reads it whole: [sign] digits [. digits]
// [e [sign] digits], within a float's range (or `limit`: a double's, for `>> double`). A
// hex float ("0x1p3") or "1e39" would stop or fail the read part way and leave the stream
// failed.
bool decimalFloatToken(const std::string& t,
                       double limit = double(std::numeric_limits<float>::max()));

// A decimal integer, [sign] digits (at most 18 of them, so it fits an int64), as `>>`
// into an integer reads it whole; nothing when the token is anything else ("1.5", "1e3",
// "0x10", "nan", a word).
std::optional<int64_t> decimalIntToken(std::string_view t);

// Reads the whitespace-separated tokens of a text file from a given line on, keeping the
// line number for messages.
class TokenReader {
public:
    TokenReader(const std::string& path, size_t from_line) : f_(path, std::ios::binary) {
        while (line_no_ + 1 < from_line && std::getline(f_, line_)) ++line_no_;
        line_.clear();
    }
    // The next token, or false at the end of the file.
    bool next(std::string& tok) {
        while (!(ls_ >> tok)) {
            if (!std::getline(f_, line_)) return false;
            ++line_no_;
            ls_.clear();
            ls_.str(line_);
        }
        return true;
    }
    // The next token of the current line only.
    bool nextOnLine(std::string& tok) { return bool(ls_ >> tok); }
    // Starts the next non-blank line; false at the end of the file.
    bool nextLine() {
        std::string tok;
        while (std::getline(f_, line_)) {
            ++line_no_;
            if (line_.find_first_not_of(" \t\r\f\v") == std::string::npos) continue;
            ls_.clear();
            ls_.str(line_);
            return true;
        }
        return false;
    }
    size_t line() const { return line_no_; }

private:
    std::ifstream f_;
    std::string line_;
    std::istringstream ls_;
    size_t line_no_ = 0;
};

// ---- PLY (mesh_ply.cpp) ----

/// Where the PLY header ends: the start of the first line whose first token is
/// "end_header", or npos.
size_t plyHeaderEnd(const std::string& head);

/// Checks a PLY header (`head`: the file's first kHeadBytes; `size`: its size in bytes)
/// as OpenMesh will read it, and fills info.ply, info.faces and info.ply_ignored.
Status prevalidatePly(const std::string& path, const std::string& head, uint64_t size,
                      HeaderInfo& info, const MeshLoadSettings& s);

/// Walks the data of an ASCII PLY file from line `data_from_line` (1-based) as the
/// reader will, checking every token against its property's type.
Status scanAsciiPly(const std::string& path, size_t data_from_line, const HeaderInfo& info);

/// Where OpenMesh starts reading a binary PLY file's data (refused where that is not
/// right after the header). `end_header_line`: plyHeaderEnd(head).
Result<uint64_t> binaryPlyDataStart(const std::string& path, const std::string& head,
                                    size_t end_header_line);

/// Walks the data of a binary PLY file from byte `from` as the reader will: every list
/// must fit in what is left of the file.
Status scanBinaryPly(const std::string& path, uint64_t from, uint64_t size, bool big_endian,
                     const HeaderInfo& info);

// ---- OFF, OBJ, STL (mesh_off_obj_stl.cpp) ----

/// Is this OFF file binary, as OpenMesh decides it (`magic`: the file's first word)?
bool offIsBinary(const std::string& head, const std::string& magic);

/// Checks an OFF header as OpenMesh will read it (binary OFF is refused), and fills
/// info.off_vertices, info.off_faces and info.faces.
Status prevalidateOff(const std::string& path, const std::string& head, uint64_t size,
                      HeaderInfo& info, const MeshLoadSettings& s);

/// Walks the vertex and face lines of a text OFF file as OpenMesh's reader takes them.
Status scanAsciiOff(const std::string& path, const HeaderInfo& info, const std::string& magic);

/// Does this STL file start as ASCII STL ("solid", then "facet" or "endsolid")?
bool stlLooksAscii(const std::string& head);

/// Checks an STL file: text only in ASCII STL, the exact size 84 + 50 n in binary STL.
Status prevalidateStl(const std::string& path, const std::string& head, uint64_t size);

/// Scans the lines of a text mesh (`ext`: ".obj", ".off", ".ply" or ".stl") from line
/// `data_from_line` on: NaN/inf coordinates, and the OBJ lines OpenMesh acts on (for OBJ
/// it sets info.faces to the 'f' lines).
Status scanTextCoordinates(const std::string& path, const std::string& ext, size_t data_from_line,
                           HeaderInfo& info);

}  // namespace tarsus::world::detail
