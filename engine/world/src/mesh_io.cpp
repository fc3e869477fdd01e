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

#include "tarsus/world/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "tarsus/core/log.h"

namespace tarsus::world {
namespace {

using OmPolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;
using OmTriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

constexpr size_t kHeadBytes = 64 * 1024;  // how much of a file the pre-validation reads
constexpr uint64_t kUnknown = UINT64_MAX;
// Most corners a face may have: OpenMesh's importer compares every pair of a face's
// corners, so a face of a million corners took minutes (quadratic). Terrain meshes have
// triangles and quads; big caps have hundreds.
constexpr uint64_t kMaxFaceCorners = 4096;

std::string tooManyCorners(uint64_t n) {
    return "a face with " + std::to_string(n) + " corners (limit " +
           std::to_string(kMaxFaceCorners) + ": the reader compares every pair of them)";
}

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
    uint64_t off_vertices = 0;  // OFF: the counts of line 2
    uint64_t off_faces = 0;
    // PLY: header lines of no PLY keyword that exporters write (Blender 2.4x's bare
    // "Created by Blender3D 247 - www.blender.org"): byte ranges [begin, end) with their
    // newline, removed before OpenMesh reads the file.
    std::vector<std::pair<size_t, size_t>> ply_ignored;
    size_t ply_ignored_line = 0;   // line number of the first one
    std::string ply_ignored_text;  // and its text (shortened)
};

Error fileError(const std::string& path, const std::string& problem) {
    return Error{path + ": " + problem};
}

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

/// Index of the first byte in [0, n) that cannot appear in a text mesh file, or npos.
size_t firstBinaryByte(const std::string& s, size_t n) {
    n = std::min(n, s.size());
    for (size_t i = 0; i < n; ++i) {
        const auto c = static_cast<unsigned char>(s[i]);
        if (c == 0 || (c < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v'))
            return i;
    }
    return std::string::npos;
}

bool parseCount(const std::string& token, uint64_t& out) {
    if (token.empty() || token.size() > 19) return false;
    uint64_t v = 0;
    for (char c : token) {
        if (c < '0' || c > '9') return false;
        v = v * 10 + uint64_t(c - '0');
    }
    out = v;
    return true;
}

std::string countText(uint64_t n) { return std::to_string(n); }

Status checkCounts(const std::string& path, uint64_t vertices, uint64_t faces, uint64_t min_bytes,
                   uint64_t file_bytes, const MeshLoadSettings& s) {
    if (vertices > s.max_elements)
        return fileError(path, "header claims " + countText(vertices) + " vertices (limit " +
                                   countText(s.max_elements) + ")");
    if (faces > s.max_elements)
        return fileError(path, "header claims " + countText(faces) + " faces (limit " +
                                   countText(s.max_elements) + ")");
    if (min_bytes > file_bytes)
        return fileError(path, "header claims " + countText(vertices) + " vertices and " +
                                   countText(faces) + " faces, which need at least " +
                                   countText(min_bytes) + " bytes, but the file has " +
                                   countText(file_bytes));
    return {};
}

// Is this OFF file binary, as OpenMesh decides it: the magic word at the very start of
// the file, one separator, then "BINARY". ("OFF 0\xcaBINARY", which an earlier "BINARY
// anywhere on line 1" test called binary, is read as text by OpenMesh, whose unset counts
// then reserved gigabytes: a fuzzer finding.)
bool offIsBinary(const std::string& head, const std::string& magic) {
    return head.size() >= magic.size() + 7 && head.compare(0, magic.size(), magic) == 0 &&
           head.compare(magic.size() + 1, 6, "BINARY") == 0;
}

Status prevalidateOff(const std::string& path, const std::string& head, uint64_t size,
                      HeaderInfo& info, const MeshLoadSettings& s) {
    std::istringstream in(head);
    std::string magic;
    in >> magic;
    if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0)
        return fileError(path,
                         "malformed OFF header: expected 'OFF', got '" + magic.substr(0, 16) + "'");
    const bool binary = offIsBinary(head, magic);
    if (!binary) {
        const size_t bad = firstBinaryByte(head, head.size());
        if (bad != std::string::npos)
            return fileError(path,
                             "not a text OFF file (binary byte at offset " + countText(bad) + ")");
    }
    std::string tok;
    if (binary) in >> tok;  // "BINARY"
    if (!binary) {
        // OpenMesh's text reader takes line 1 as the header and reads the counts from
        // line 2 as they stand: counts on line 1 ("OFF 8 6 0"), a comment or a blank line
        // before them left its counts unset, and it reserved gigabytes (a fuzzer finding).
        const size_t eol1 = head.find('\n');
        const std::string line1 = head.substr(0, eol1);
        std::istringstream l1(line1);
        std::string first, extra;
        l1 >> first >> extra;
        if (!extra.empty())
            return fileError(path, "malformed OFF header: line 1 must hold only '" + magic +
                                       "' (the counts go on line 2), got '" + extra.substr(0, 16) +
                                       "' after it");
        const size_t eol2 = eol1 == std::string::npos ? eol1 : head.find('\n', eol1 + 1);
        const std::string line2 =
            eol1 == std::string::npos ? std::string{} : head.substr(eol1 + 1, eol2 - eol1 - 1);
        std::istringstream l2(line2);
        size_t numbers = 0;
        while (l2 >> tok) {
            uint64_t v = 0;
            if (!parseCount(tok, v))
                return fileError(path,
                                 "malformed OFF header: line 2 must hold the vertex, face "
                                 "and edge counts and nothing else, got '" +
                                     tok.substr(0, 16) + "'");
            ++numbers;
        }
        // Exactly the counts: the reader takes a fourth number as the first coordinate.
        if (numbers != (magic.find('n') != std::string::npos ? 4u : 3u))
            return fileError(path,
                             "malformed OFF header: line 2 must hold the vertex, face and "
                             "edge counts, no more (no comment or blank line before them)");
    }
    const size_t wanted = magic.find('n') != std::string::npos ? 4 : 3;  // nOFF: dimension first
    if (binary) {
        // OpenMesh's binary OFF reader trusts every count in the file: the vertex and face
        // counts (it reserved 3.3 GB for garbage ones) and each face's corner count (it
        // looped for ever on a huge one): fuzzer findings. Binary OFF is rare; refused.
        return fileError(path, "binary OFF is not supported (save it as text OFF, OBJ or PLY)");
    }
    std::vector<uint64_t> counts;
    while (counts.size() < wanted && in >> tok) {
        if (tok[0] == '#') {
            std::getline(in, tok);
            continue;
        }
        uint64_t v = 0;
        if (!parseCount(tok, v))
            return fileError(path,
                             "malformed OFF header: expected vertex, face and edge counts, got '" +
                                 tok.substr(0, 16) + "'");
        counts.push_back(v);
    }
    if (counts.size() < wanted)
        return fileError(path, "malformed OFF header: expected vertex, face and edge counts");
    const uint64_t nv = counts[wanted - 3], nf = counts[wanted - 2];
    info.off_vertices = nv;
    info.off_faces = nf;
    // Smallest possible records: "0 0 0\n" (6 bytes) per vertex, "3 0 0 0\n" (8) per face.
    const uint64_t min_bytes =
        std::min(nv, s.max_elements + 1) * 6 + std::min(nf, s.max_elements + 1) * 8;
    info.faces = nf;
    return checkCounts(path, nv, nf, min_bytes, size, s);
}

// A PLY scalar type name (the classic and the sized spellings).
bool plyType(const std::string& t) {
    static const char* const kTypes[] = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                         "float", "double", "int8",    "uint8",  "int16", "uint16",
                                         "int32", "uint32", "float32", "float64"};
    return std::find(std::begin(kTypes), std::end(kTypes), t) != std::end(kTypes);
}

// Bytes of a PLY scalar type in binary data (0: not a type).
uint64_t plyTypeSize(const std::string& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" ||
        t == "float32")
        return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
}

// The list count types OpenMesh's PLY reader reads (text and binary); it refuses a file
// with any other.
bool plyCountTypeRead(const std::string& t) {
    return t == "uchar" || t == "uint8" || t == "uint16" || t == "int";
}

std::string unreadCountType(const std::string& t) {
    return "list count type '" + t.substr(0, 24) +
           "' is not supported (uchar, uint8, uint16 or int)";
}

// Where the PLY header ends: the start of the first line whose first token is
// "end_header", or npos. OpenMesh reads the header token by token until that keyword;
// a header without it (say "comment end_header", or "end_heade" glued to garbage) made
// its reader loop forever at the end of the file (a fuzzer finding).
size_t plyHeaderEnd(const std::string& head) {
    size_t line = 0;
    while (line < head.size()) {
        size_t eol = head.find('\n', line);
        if (eol == std::string::npos) eol = head.size();
        std::istringstream ls(head.substr(line, eol - line));
        std::string key;
        ls >> key;
        if (key == "end_header") return line;
        line = eol + 1;
    }
    return std::string::npos;
}

Status prevalidatePly(const std::string& path, const std::string& head, uint64_t size,
                      HeaderInfo& info, const MeshLoadSettings& s) {
    const size_t end = plyHeaderEnd(head);
    if (head.compare(0, 3, "ply") != 0)
        return fileError(path, "malformed PLY header: the file does not start with 'ply'");
    if (end == std::string::npos)
        return fileError(path, "malformed PLY header: no 'end_header' line in the first " +
                                   countText(kHeadBytes / 1024) + " KiB");
    const size_t bad = firstBinaryByte(head, end);
    if (bad != std::string::npos)
        return fileError(path, "malformed PLY header: binary byte at offset " + countText(bad));
    std::istringstream in(head.substr(0, end));
    std::string line, format;
    uint64_t nv = 0, nf = 0, min_bytes = 0;
    uint64_t* current = nullptr;
    uint64_t current_props = 0;
    bool ascii = true;
    auto closeElement = [&] {
        if (current)
            min_bytes += std::min(*current, s.max_elements + 1) *
                         std::max<uint64_t>(1, current_props) * (ascii ? 2 : 1);
    };
    uint64_t other = 0;
    size_t line_number = 0, line_begin = 0, next_line = 0;
    while (std::getline(in, line)) {
        ++line_number;
        line_begin = next_line;
        next_line += line.size() + 1;
        std::istringstream ls(line);
        std::string key;
        ls >> key;
        // OpenMesh reads the header token by token, not line by line: a word after a
        // line's last field would be read as the next keyword ("format ascii 1.0\v
        // property ..." put a property before any element, and its format probe
        // crashed: a fuzzer finding). So no line may hold more than its fields.
        std::string extra;
        const auto trailing = [&](const char* what) {
            return fileError(path, "malformed PLY header: line " + countText(line_number) + ": '" +
                                       extra.substr(0, 24) + "' after the " + what);
        };
        if (key == "ply" || key == "end_header") {
            if (ls >> extra) return trailing(key == "ply" ? "'ply' magic word" : "'end_header'");
        } else if (key == "format") {
            std::string version;
            ls >> format >> version;
            if (ls >> extra) return trailing("format version");
            if (format != "ascii" && format != "binary_little_endian" &&
                format != "binary_big_endian")
                return fileError(
                    path, "malformed PLY header: unknown format '" + format.substr(0, 24) + "'");
            // OpenMesh reads the version as a float; a failed read (not a number, or out
            // of a float's range: "4444...1.0") made it loop forever (fuzzer findings).
            char* stop = nullptr;
            errno = 0;
            const float v = std::strtof(version.c_str(), &stop);
            if (version.empty() || *stop != '\0' || errno == ERANGE || !std::isfinite(v))
                return fileError(path, "malformed PLY header: format version '" +
                                           version.substr(0, 24) + "' is not a number");
            ascii = format == "ascii";
        } else if (key == "element") {
            closeElement();
            std::string name, count;
            ls >> name >> count;
            if (ls >> extra) return trailing("element count");
            uint64_t n = 0;
            if (!parseCount(count, n))
                return fileError(path, "malformed PLY header: element '" + name.substr(0, 24) +
                                           "' has no valid count ('" + count.substr(0, 24) + "')");
            current = name == "vertex" ? &nv : name == "face" ? &nf : &other;
            *current = n;
            current_props = 0;
            info.ply.push_back({name, n, {}});
            if (n > s.max_elements)
                return fileError(path, "header claims " + countText(n) + " " + name.substr(0, 24) +
                                           " elements (limit " + countText(s.max_elements) + ")");
        } else if (key == "property") {
            // "property TYPE NAME" or "property list COUNT_TYPE ITEM_TYPE NAME": a short
            // line would make OpenMesh take the next line's keyword as the name.
            std::string type, a, b, c;
            ls >> type >> a >> b >> c;
            if (type != "list" && !b.empty()) {
                extra = b;
                return trailing("property name");
            }
            if (type == "list" && (ls >> extra)) return trailing("property name");
            // OpenMesh's format probe crashed (an out-of-bounds copy) on a property that
            // belongs to no element (a fuzzer finding).
            if (!current)
                return fileError(path, "malformed PLY header: line " + countText(line_number) +
                                           ": 'property' before any 'element'");
            const bool list = type == "list";
            if (a.empty() || (list && c.empty()))
                return fileError(path, "malformed PLY header: line " + countText(line_number) +
                                           ": incomplete 'property' line");
            const std::string* types[2] = {list ? &a : &type, list ? &b : nullptr};
            for (const std::string* t : types)
                if (t && !plyType(*t))
                    return fileError(path, "malformed PLY header: line " + countText(line_number) +
                                               ": unknown property type '" + t->substr(0, 24) +
                                               "'");
            ++current_props;
            info.ply.back().props.push_back(
                {list, list ? b : type, list ? a : std::string(), list ? c : a});
        } else if (key == "obj_info") {
            // OpenMesh reads an obj_info line word by word as keywords: an "element" or a
            // "property" in it would declare one.
            std::string word;
            while (ls >> word)
                if (word == "element" || word == "property" || word == "end_header" ||
                    word == "format")
                    return fileError(path, "malformed PLY header: line " + countText(line_number) +
                                               ": obj_info holds the keyword '" + word + "'");
        } else if (!key.empty() && key != "ply" && key != "comment") {
            // A line of no PLY keyword: common exporters write such lines (Blender 2.4x a
            // bare "Created by Blender3D 247 - www.blender.org") and other readers skip
            // them. It is skipped too, with a warning: removed from what OpenMesh reads,
            // which would take each of its words as a keyword. The magic word must come
            // first, and lines of text only (binary bytes were refused above).
            if (line_number == 1)
                return fileError(path, "malformed PLY header: line 1: unknown keyword '" +
                                           key.substr(0, 24) + "'");
            if (info.ply_ignored.empty()) {
                info.ply_ignored_line = line_number;
                info.ply_ignored_text = line.substr(0, 48);
                while (!info.ply_ignored_text.empty() &&
                       std::isspace(static_cast<unsigned char>(info.ply_ignored_text.back())))
                    info.ply_ignored_text.pop_back();
            }
            info.ply_ignored.emplace_back(line_begin, next_line);
        }
    }
    closeElement();
    if (format.empty()) return fileError(path, "malformed PLY header: no 'format' line");
    {
        const size_t eol = head.find('\n', end);
        std::istringstream ls(head.substr(end, eol == std::string::npos ? eol : eol - end));
        std::string key, extra;
        ls >> key >> extra;
        if (!extra.empty())
            return fileError(path, "malformed PLY header: '" + extra.substr(0, 24) +
                                       "' after 'end_header' (the data starts on the next line)");
    }
    info.faces = nf;
    return checkCounts(path, nv, nf, min_bytes, size, s);
}

bool stlLooksAscii(const std::string& head) {
    size_t i = 0;
    while (i < head.size() && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
    return head.compare(i, 5, "solid") == 0 &&
           (head.find("facet") != std::string::npos || head.find("endsolid") != std::string::npos);
}

Status prevalidateStl(const std::string& path, const std::string& head, uint64_t size) {
    if (stlLooksAscii(head)) {
        const size_t bad = firstBinaryByte(head, head.size());
        if (bad != std::string::npos)
            return fileError(path,
                             "not a text STL file (binary byte at offset " + countText(bad) + ")");
        return {};
    }
    if (size < 84)
        return fileError(
            path, "binary STL too short: " + countText(size) + " bytes, the header alone needs 84");
    uint32_t n = 0;
    std::memcpy(&n, head.data() + 80, 4);  // little endian on every supported platform
    const uint64_t expected = 84 + 50 * uint64_t(n);
    if (expected != size)
        return fileError(path, "binary STL header claims " + countText(n) + " triangles (" +
                                   countText(expected) + " bytes) but the file has " +
                                   countText(size) + " bytes");
    return {};
}

// Is this whitespace-separated token a NaN or infinity spelling ("nan", "-inf",
// "Infinity", "nan(ind)")? OpenMesh's text readers cannot parse those: they silently
// skip the vertex (shifting every later index) or stop reading.
bool nonFiniteToken(std::string_view t) {
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.remove_prefix(1);
    std::string low(t.substr(0, 9));
    for (char& c : low) c = char(std::tolower(static_cast<unsigned char>(c)));
    return low == "nan" || low.rfind("nan(", 0) == 0 || low == "inf" || low == "infinity";
}

// Does the whole token parse as a finite number (strtod, nothing left over)?
bool finiteNumberToken(const std::string& t) {
    if (t.empty()) return false;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && std::isfinite(v);
}

// Parses one OBJ index ("12", "-3"); empty means "absent". False if it is not an integer,
// or (when `defined` is given) is zero or names an element not defined above it.
bool objIndexOk(std::string_view t, std::optional<uint64_t> defined, bool may_be_absent) {
    if (t.empty()) return may_be_absent;
    if (t[0] == '-') t.remove_prefix(1);
    if (t.empty() || t.size() > 18) return false;
    uint64_t v = 0;
    for (char c : t) {
        if (c < '0' || c > '9') return false;
        v = v * 10 + uint64_t(c - '0');
    }
    return !defined || (v >= 1 && v <= *defined);
}

// OpenMesh's OBJ reader asserts (aborts the process) on a face whose vertex list it
// cannot parse, and trusts indices. So every OBJ line OpenMesh acts on is checked here:
// 'v', 'vt' and 'vn' need numbers (so the counts below are the reader's counts), and a
// face needs at least three corners "v", "v/t", "v//n" or "v/t/n" of integers, whose
// texture and normal indices name elements defined above it (1-based, or negative =
// relative to the end). A vertex index out of range is the reader's to drop (counted in
// MeshLoadReport::faces_dropped).
struct ObjCounts {
    uint64_t v = 0, vt = 0, vn = 0, faces = 0;
};

Status checkObjLine(const std::string& path, size_t n, std::istringstream& ls,
                    const std::string& key, ObjCounts& c) {
    std::string tok;
    auto bad = [&](const std::string& what) {
        return fileError(path, "line " + countText(n) + ": " + what);
    };
    if (key == "v" || key == "vn" || key == "vt") {
        const size_t need = key == "vt" ? 1 : 3;
        size_t numbers = 0;
        while (ls >> tok) {
            if (nonFiniteToken(tok))
                return bad("non-finite coordinate '" + tok.substr(0, 16) +
                           "' (text readers cannot skip it safely; fix or remove the vertex)");
            if (!finiteNumberToken(tok))
                return bad("'" + key + "' has a non-number '" + tok.substr(0, 16) + "'");
            ++numbers;
        }
        if (numbers < need)
            return bad("'" + key + "' needs " + countText(need) + " numbers, got " +
                       countText(numbers));
        (key == "v" ? c.v : key == "vn" ? c.vn : c.vt)++;
        return {};
    }
    if (key != "f") return {};
    size_t corners = 0;
    while (ls >> tok) {
        const size_t s1 = tok.find('/');
        const size_t s2 = s1 == std::string::npos ? s1 : tok.find('/', s1 + 1);
        const std::string_view t(tok);
        const std::string_view vi = t.substr(0, s1);
        const std::string_view ti =
            s1 == std::string::npos ? std::string_view{} : t.substr(s1 + 1, s2 - s1 - 1);
        const std::string_view ni = s2 == std::string::npos ? std::string_view{} : t.substr(s2 + 1);
        const bool shape_ok =
            (s2 == std::string::npos || tok.find('/', s2 + 1) == std::string::npos) &&
            (s2 == std::string::npos || !ni.empty());
        if (!shape_ok || !objIndexOk(vi, std::nullopt, false) || !objIndexOk(ti, c.vt, true) ||
            !objIndexOk(ni, c.vn, true))
            return bad("face corner '" + tok.substr(0, 24) +
                       "' is not v, v/t, v//n or v/t/n with texture and normal indices of "
                       "elements defined above it (" +
                       countText(c.vt) + " vt, " + countText(c.vn) + " vn so far)");
        if (++corners > kMaxFaceCorners) return bad(tooManyCorners(corners) + "");
    }
    if (corners < 3) return bad("face with " + countText(corners) + " corners (needs 3 or more)");
    ++c.faces;
    return {};
}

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

// A data value of a text OFF or PLY file: a finite number. OpenMesh's text readers do
// not check their stream: a word where a number belongs left a count unset, and the
// reader looped on it for ever (a fuzzer finding).
Status checkDataToken(const std::string& path, size_t line, const std::string& tok) {
    if (nonFiniteToken(tok))
        return fileError(
            path, "line " + countText(line) + ": non-finite coordinate '" + tok.substr(0, 16) +
                      "' (text readers cannot skip it safely; fix or remove the vertex)");
    if (!finiteNumberToken(tok))
        return fileError(
            path, "line " + countText(line) + ": '" + tok.substr(0, 16) + "' is not a number");
    return {};
}

// A decimal number as libstdc++'s `>> float` reads it whole: [sign] digits [. digits]
// [e [sign] digits], within a float's range (or `limit`: a double's, for `>> double`). A
// hex float ("0x1p3") or "1e39" would stop or fail the read part way and leave the stream
// failed.
bool decimalFloatToken(const std::string& t,
                       double limit = double(std::numeric_limits<float>::max())) {
    size_t i = 0, digits = 0;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
    if (i < t.size() && t[i] == '.') {
        ++i;
        while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
    }
    if (digits == 0) return false;
    if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
        ++i;
        if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
        size_t exp = 0;
        while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++exp;
        if (exp == 0) return false;
    }
    if (i != t.size()) return false;
    const double v = std::strtod(t.c_str(), nullptr);
    return std::isfinite(v) && std::abs(v) <= limit;
}

// A decimal integer, [sign] digits (at most 18 of them, so it fits an int64), as `>>`
// into an integer reads it whole; nothing when the token is anything else ("1.5", "1e3",
// "0x10", "nan", a word).
std::optional<int64_t> decimalIntToken(std::string_view t) {
    const bool minus = !t.empty() && t[0] == '-';
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.remove_prefix(1);
    uint64_t v = 0;
    if (t.size() > 18 || !parseCount(std::string(t), v)) return std::nullopt;
    return minus ? -int64_t(v) : int64_t(v);
}

// An integer as `>> unsigned int` reads it whole: [-] digits, magnitude within 32 bits
// (a minus wraps around, as strtoul does, without failing the read).
bool unsignedIntToken(const std::string& t, bool allow_minus) {
    const std::optional<int64_t> v = decimalIntToken(t);
    return v && t[0] != '+' && (allow_minus || t[0] != '-') &&
           uint64_t(std::abs(*v)) <= std::numeric_limits<uint32_t>::max();
}

// The range of a PLY integer type ("uchar": 0..255, "int16": -32768..32767); false for
// float and double.
bool plyIntRange(const std::string& type, int64_t& lo, int64_t& hi) {
    if (type.rfind("float", 0) == 0 || type == "double") return false;
    const uint64_t bits = 8 * plyTypeSize(type);
    if (type[0] == 'u') {
        lo = 0;
        hi = int64_t((uint64_t(1) << bits) - 1);
    } else {
        lo = -int64_t(uint64_t(1) << (bits - 1));
        hi = int64_t((uint64_t(1) << (bits - 1)) - 1);
    }
    return true;
}

// What the tokens of a text PLY property must be: whole numbers in [lo, hi] (integer
// types), or decimal numbers within +-limit. OpenMesh reads positions, normals, texture
// coordinates and colours into floats, whatever their declared type, so a double there
// must also fit a float.
struct PlyValueRule {
    bool integer = false;
    int64_t lo = 0, hi = 0;
    double limit = 0;
    const char* range = "";  // how a float's range is named in messages
};

PlyValueRule plyValueRule(const std::string& type, const std::string& name) {
    PlyValueRule r;
    if (plyIntRange(type, r.lo, r.hi)) {
        r.integer = true;
        return r;
    }
    constexpr std::string_view kReadAsFloat =
        " x y z nx ny nz u v s t red green blue alpha diffuse_red diffuse_green diffuse_blue "
        "diffuse_alpha ";
    const bool as_float = type != "double" && type != "float64";
    const bool read_as_float = kReadAsFloat.find(" " + name + " ") != std::string_view::npos;
    r.limit = as_float || read_as_float ? double(std::numeric_limits<float>::max())
                                        : std::numeric_limits<double>::max();
    r.range = as_float        ? "float's range"
              : read_as_float ? "float's range (the reader reads it as a float)"
                              : "double's range";
    return r;
}

// Why a text PLY token breaks its property's rule (empty if it does not).
std::string plyTokenProblem(const std::string& tok, const PlyValueRule& r) {
    if (r.integer) {
        const std::optional<int64_t> v = decimalIntToken(tok);
        if (v && *v >= r.lo && *v <= r.hi) return {};
        return "'" + tok.substr(0, 24) + "' is not a whole number from " + std::to_string(r.lo) +
               " to " + std::to_string(r.hi);
    }
    if (decimalFloatToken(tok, r.limit)) return {};
    return "'" + tok.substr(0, 24) + "' is not a finite decimal number within a " + r.range;
}

// Walks the data of an ASCII PLY file element by element, property by property, as the
// reader will, and checks every token against its property's type. OpenMesh's text reader
// does not check its stream: a word where a list size belongs left the size unset and it
// looped for ever (a fuzzer finding); a hex float or "1e39" failed the read part way and
// every value after it was read as 0; "1.5" in an int list was read as 1 and then ".5".
// It reads a face's vertex indices as a list but every other list as one token, and it
// drops (with a warning only) a face whose index names no vertex read before it.
Status scanAsciiPly(const std::string& path, size_t data_from_line, const HeaderInfo& info) {
    TokenReader in(path, data_from_line);
    std::string tok;
    uint64_t vertices = 0;  // read before the current element
    for (const HeaderInfo::PlyElement& e : info.ply) {
        const std::string name = "'" + e.name.substr(0, 24) + "'";
        std::vector<PlyValueRule> rules;
        for (const HeaderInfo::PlyProperty& p : e.props) {
            if (p.list && !plyCountTypeRead(p.count_type))
                return fileError(path, "element " + name + ": " + unreadCountType(p.count_type));
            rules.push_back(plyValueRule(p.type, p.name));
        }
        for (uint64_t k = 0; k < e.count; ++k) {
            for (size_t pi = 0; pi < e.props.size(); ++pi) {
                const HeaderInfo::PlyProperty& prop = e.props[pi];
                if (!in.next(tok))
                    return fileError(path, "the data ends inside element " + name + " " +
                                               countText(k) + " of " + countText(e.count) +
                                               " (at property '" + prop.name.substr(0, 24) + "')");
                const auto at = [&] {
                    return "line " + countText(in.line()) + ": element " + name + " " +
                           countText(k) + ", property '" + prop.name.substr(0, 24) + "'";
                };
                if (!prop.list) {
                    const std::string problem = plyTokenProblem(tok, rules[pi]);
                    if (!problem.empty())
                        return fileError(path, at() + " (" + prop.type + "): " + problem);
                    continue;
                }
                const std::optional<int64_t> size = decimalIntToken(tok);
                if (e.name == "face" && size && *size > int64_t(kMaxFaceCorners))
                    return fileError(path, at() + ": " + tooManyCorners(uint64_t(*size)));
                int64_t lo = 0, hi = 0;
                plyIntRange(prop.count_type, lo, hi);
                if (!size || *size < 0 || *size > hi)
                    return fileError(path, at() + ": list size '" + tok.substr(0, 24) +
                                               "' is not a whole number from 0 to " +
                                               std::to_string(hi) + " (" + prop.count_type + ")");
                const uint64_t items = uint64_t(*size);
                const bool indices = e.name == "face" &&
                                     (prop.name == "vertex_indices" || prop.name == "vertex_index");
                if (!indices && items > 0)
                    return fileError(path, at() + ": a list of " + countText(items) +
                                               " items (OpenMesh's text reader reads only a "
                                               "face's vertex_indices as a list: it would read "
                                               "these items as the next values)");
                for (uint64_t i = 0; i < items; ++i) {
                    if (!in.next(tok))
                        return fileError(path, at() + ": a list of " + countText(items) +
                                                   " items runs past the end of the file");
                    const std::string item = at() + " item " + countText(i);
                    const std::string problem = plyTokenProblem(tok, rules[pi]);
                    if (!problem.empty())
                        return fileError(path, item + " (" + prop.type + "): " + problem);
                    // The reader reads an index as an unsigned int, whatever the item type.
                    const std::optional<int64_t> v = decimalIntToken(tok);
                    if (!v || *v < 0 || uint64_t(*v) >= vertices)
                        return fileError(path, item + ": vertex index '" + tok.substr(0, 24) +
                                                   "' is not a whole number below " +
                                                   countText(vertices) +
                                                   " (the vertices before the faces)");
                }
            }
        }
        if (e.name == "vertex") vertices += e.count;
    }
    return {};
}

// Reads a file front to back through a buffer (the binary PLY walk).
class ByteReader {
public:
    ByteReader(const std::string& path, uint64_t from, uint64_t size)
        : f_(path, std::ios::binary), pos_(from), size_(size) {
        f_.seekg(std::streamoff(from));
    }
    uint64_t remaining() const { return size_ > pos_ ? size_ - pos_ : 0; }
    // Skips n bytes; false when fewer remain.
    bool skip(uint64_t n) {
        if (n > remaining()) return false;
        const uint64_t buffered = uint64_t(end_ - next_);
        if (n <= buffered) {
            next_ += n;
        } else {
            f_.seekg(std::streamoff(pos_ + n));
            next_ = end_ = 0;
        }
        pos_ += n;
        return true;
    }
    // Reads n <= 8 bytes; false when fewer remain.
    bool read(unsigned char* out, size_t n) {
        if (n > remaining()) return false;
        for (size_t i = 0; i < n; ++i) {
            if (next_ == end_) {
                f_.read(reinterpret_cast<char*>(buf_), sizeof buf_);
                end_ = size_t(std::max<std::streamsize>(0, f_.gcount()));
                next_ = 0;
                if (end_ == 0) return false;
            }
            out[i] = buf_[next_++];
        }
        pos_ += n;
        return true;
    }
    uint64_t offset() const { return pos_; }

private:
    std::ifstream f_;
    uint64_t pos_ = 0, size_ = 0;
    unsigned char buf_[64 * 1024];
    size_t next_ = 0, end_ = 0;
};

// Walks the data of a binary PLY file element by element from `from`, as OpenMesh's
// reader will: its list count types are uchar, uint8, uint16 or int (it refuses others),
// and it trusts every list count it reads; a negative or huge one made it loop for ever.
// Every list must fit in what is left of the file.
Status scanBinaryPly(const std::string& path, uint64_t from, uint64_t size, bool big_endian,
                     const HeaderInfo& info) {
    ByteReader in(path, from, size);
    for (const HeaderInfo::PlyElement& e : info.ply) {
        const std::string name = "'" + e.name.substr(0, 24) + "'";
        uint64_t row = 0;  // bytes of an item without lists
        bool lists = false;
        for (const HeaderInfo::PlyProperty& p : e.props) {
            if (p.list) {
                lists = true;
                if (!plyCountTypeRead(p.count_type))
                    return fileError(
                        path, "binary PLY: element " + name + ": " + unreadCountType(p.count_type));
            } else {
                row += plyTypeSize(p.type);
            }
        }
        if (!lists) {
            // (an element without properties takes no bytes, however many it has)
            if (row > 0 && (e.count > in.remaining() / row || !in.skip(e.count * row)))
                return fileError(path, "binary PLY: the data ends inside element " + name + " (" +
                                           countText(e.count) + " items of " + countText(row) +
                                           " bytes need more than the " +
                                           countText(in.remaining()) + " bytes left)");
            continue;
        }
        for (uint64_t k = 0; k < e.count; ++k) {
            for (const HeaderInfo::PlyProperty& p : e.props) {
                const uint64_t item = plyTypeSize(p.type);
                if (!p.list) {
                    if (!in.skip(item))
                        return fileError(path, "binary PLY: the data ends inside element " + name +
                                                   " " + countText(k) + " of " +
                                                   countText(e.count));
                    continue;
                }
                const size_t n = size_t(plyTypeSize(p.count_type));
                unsigned char b[4] = {0, 0, 0, 0};
                if (!in.read(b, n))
                    return fileError(path, "binary PLY: the data ends inside element " + name +
                                               " " + countText(k) + " of " + countText(e.count));
                uint32_t raw = 0;
                for (size_t i = 0; i < n; ++i)
                    raw |= uint32_t(b[big_endian ? n - 1 - i : i]) << (8 * i);
                const int64_t count = p.count_type == "int" ? int64_t(int32_t(raw)) : int64_t(raw);
                const uint64_t at = in.offset() - n;
                if (count < 0)
                    return fileError(path, "binary PLY: element " + name + " " + countText(k) +
                                               ": negative list size " + std::to_string(count) +
                                               " at byte " + countText(at));
                if (e.name == "face" && uint64_t(count) > kMaxFaceCorners)
                    return fileError(path, "binary PLY: face " + countText(k) + ": " +
                                               tooManyCorners(uint64_t(count)));
                if (uint64_t(count) > in.remaining() / std::max<uint64_t>(item, 1) ||
                    !in.skip(uint64_t(count) * item))
                    return fileError(path, "binary PLY: element " + name + " " + countText(k) +
                                               ": a list of " + std::to_string(count) +
                                               " items at byte " + countText(at) +
                                               " runs past the end of the file");
            }
        }
    }
    return {};
}

// Where OpenMesh starts reading a binary PLY file's data: 12 bytes after the end of the
// token before "end_header" (14 when that is followed by CR LF), or 12 bytes after the
// start of the "end_header" line when a comment line (read whole) comes before it. Only
// "TOKEN\nend_header\n" (or CR LF both times) after a line that is not a comment puts
// it right after the header; anything else (trailing blanks, a blank line, a comment
// last) would make it read from the wrong byte, so it is refused.
Result<uint64_t> binaryPlyDataStart(const std::string& path, const std::string& head,
                                    size_t end_header_line) {
    const auto at = [&](size_t from, const char* what) {
        const size_t n = std::char_traits<char>::length(what);
        return from <= head.size() && head.compare(from, n, what) == 0;
    };
    const auto solid = [&](size_t i) { return !std::isspace(static_cast<unsigned char>(head[i])); };
    const size_t l = end_header_line;
    uint64_t start = 0;
    size_t prev_end = 0;  // end of the line before (its newline)
    if (l >= 2 && at(l - 1, "\nend_header\n") && solid(l - 2)) {
        start = l + 11;
        prev_end = l - 1;
    } else if (l >= 3 && at(l - 2, "\r\nend_header\r\n") && solid(l - 3)) {
        start = l + 12;
        prev_end = l - 2;
    } else {
        return fileError(path,
                         "malformed binary PLY header: 'end_header' must follow the last header "
                         "line directly, alone on its line (no blanks, no blank line before it)");
    }
    const size_t prev = head.rfind('\n', prev_end - 1);
    const size_t from = prev == std::string::npos ? 0 : prev + 1;
    std::istringstream ls(head.substr(from, prev_end - from));
    std::string key;
    ls >> key;
    if (key == "comment")
        return fileError(path,
                         "malformed binary PLY header: a comment line right before 'end_header' "
                         "(OpenMesh then reads the data from the wrong byte; move the comment up)");
    return start;
}

// The data of a text OFF file, as OpenMesh's text reader takes it: it reads a vertex's
// three coordinates (six with normals, NOFF) as floats and skips the rest of the line
// (colours, texture coordinates); it reads a face's corner count and its corners as
// unsigned ints, token after token, and skips the rest of the line only when the file
// has colours (COFF). So a vertex line needs its coordinates on it; a face line holds
// exactly its count and its corners (in COFF, then anything); every value is a number
// the read takes whole. A read that fails leaves its stream failed and the corner count
// stale, and the reader looped on it for ever (a fuzzer finding: a 130-digit number read
// as a corner count after a face line with extra values).
Status scanAsciiOff(const std::string& path, const HeaderInfo& info, const std::string& magic) {
    const std::string prefix = magic.substr(0, magic.size() - 3);  // "ST", "C", "N"...
    const bool normals = prefix.find('N') != std::string::npos;
    const bool colours = prefix.find('C') != std::string::npos;
    TokenReader in(path, 3);
    std::string tok;
    const uint64_t records = info.off_vertices + info.off_faces;
    for (uint64_t r = 0; r < records; ++r) {
        const bool face = r >= info.off_vertices;
        if (!in.nextLine())
            return fileError(path, "the data ends after " + countText(r) + " of " +
                                       countText(records) + " vertex and face lines");
        const std::string at = "line " + countText(in.line()) + ": ";
        uint64_t values = 0, need = face ? 1 : (normals ? 6 : 3);
        while (in.nextOnLine(tok)) {
            if (Status st = checkDataToken(path, in.line(), tok); !st) return st;
            if (face && values == 0) {
                uint64_t k = 0;
                if (!parseCount(tok, k) || !unsignedIntToken(tok, false))
                    return fileError(path, at + "face size '" + tok.substr(0, 16) +
                                               "' is not a whole number below 2^32");
                if (k > kMaxFaceCorners) return fileError(path, at + tooManyCorners(k));
                need = 1 + k;
            } else if (face && values < need && !unsignedIntToken(tok, true)) {
                return fileError(path, at + "corner '" + tok.substr(0, 16) +
                                           "' is not a whole number below 2^32");
            } else if (!face && values < need && !decimalFloatToken(tok)) {
                return fileError(path, at + "coordinate '" + tok.substr(0, 16) +
                                           "' is not a decimal number within a float's range");
            }
            ++values;
            if (face && !colours && values > need)
                return fileError(path, at + "values after the face's " + countText(need - 1) +
                                           " corners (the reader would take them for the next "
                                           "face; face colours need a COFF header)");
        }
        if (values < need)
            return fileError(path, at + (face ? "a face needs " : "a vertex needs ") +
                                       countText(need) + " values, got " + countText(values));
    }
    return {};
}

// Scans the lines of a text mesh: NaN/inf tokens in coordinates (all formats), and the
// OBJ lines OpenMesh acts on (checkObjLine). Streams the file once (no whole-file
// buffer). `data_from_line`: first line that holds numbers (OFF, PLY).
Status scanTextCoordinates(const std::string& path, const std::string& ext, size_t data_from_line,
                           HeaderInfo& info) {
    std::ifstream f(path, std::ios::binary);
    std::string line;
    size_t n = 0;
    ObjCounts obj;
    const bool is_obj = ext == ".obj";
    while (std::getline(f, line)) {
        ++n;
        if (n < data_from_line) continue;
        if (is_obj) {
            // Only lines that can start with "v" or "f" matter to the reader's counts.
            const size_t first = line.find_first_not_of(" \t\r\f\v");
            if (first == std::string::npos || (line[first] != 'v' && line[first] != 'f')) continue;
            std::istringstream ls(line);
            std::string key;
            ls >> key;
            if (Status st = checkObjLine(path, n, ls, key, obj); !st) return st;
            continue;
        }
        // Fast path: a NaN or inf spelling needs an 'n' or an 'N' ("nan", "inf"); most
        // coordinate lines have none, so the tokenizer runs on few lines.
        if (line.find_first_of("nN") == std::string::npos) continue;
        std::istringstream ls(line);
        std::string tok;
        if (!(ls >> tok) || tok[0] == '#') continue;
        if (ext == ".stl" && tok != "vertex") continue;
        // STL lines start with a keyword; OFF and PLY data lines with a number.
        bool is_data = ext == ".off" || ext == ".ply";
        do {
            if (is_data && nonFiniteToken(tok))
                return fileError(
                    path, "line " + countText(n) + ": non-finite coordinate '" + tok.substr(0, 16) +
                              "' (text readers cannot skip it safely; fix or remove the vertex)");
            is_data = true;
        } while (ls >> tok);
    }
    if (is_obj) info.faces = obj.faces;
    return {};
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
        if (head.find("format ascii") == std::string::npos) {
            auto start = binaryPlyDataStart(path, head, size_t(end));
            if (!start.ok()) return Error{start.error()};
            return scanBinaryPly(path, *start, size,
                                 head.find("format binary_big_endian") != std::string::npos, info);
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
