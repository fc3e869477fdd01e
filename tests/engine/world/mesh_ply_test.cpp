// Text PLY files: every value checked against its property's type, random files with one
// bad token, and the header lines of no keyword (mesh_ply.cpp). The binary walk's tests
// are in mesh_ply_binary_test.cpp.
#include "tarsus/world/mesh_io.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "mesh_test_util.h"
#include "tarsus/core/rng.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::world;
using tarsus::world::test::binaryPly;
using tarsus::world::test::bytesOf;
using tarsus::world::test::requireFileError;
using tarsus::world::test::TempDir;

TEST_CASE("text PLY values are checked against their property's type", "[world][mesh_io][ply]") {
    // OpenMesh's text PLY reader does not check its stream: a hex float failed the read part
    // way and every value after it was read as 0; "1.5" in an int list was read as 1, then
    // ".5" as the next index. Each token must be a value of its property's declared type.
    TempDir dir;
    const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\n";
    const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
    const std::string faces =
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const std::string verts = "0 0 0\n1 0 0\n0 0 -1\n";
    struct Case {
        const char* file;
        std::string text;
        const char* needle;
    };
    const Case cases[] = {
        // integer properties: decimal integers in their type's range only
        {"float_in_int.ply",
         head + "property int x\nproperty float y\nproperty float z\n" + faces +
             "1.5 0 0\n1 0 0\n0 0 -1\n3 0 1 2\n",
         "element 'vertex' 0, property 'x' (int): '1.5' is not a whole number from -2147483648 "
         "to 2147483647"},
        {"exp_in_short.ply",
         head + xyz + "property short q\n" + faces + "0 0 0 1e3\n1 0 0 0\n0 0 -1 0\n3 0 1 2\n",
         "element 'vertex' 0, property 'q' (short): '1e3' is not a whole number"},
        {"hex_in_uchar.ply",
         head + xyz + "property uchar red\n" + faces + "0 0 0 7\n1 0 0 0x10\n0 0 -1 0\n3 0 1 2\n",
         "element 'vertex' 1, property 'red' (uchar): '0x10' is not a whole number from 0 to 255"},
        {"nan_in_int32.ply",
         head + xyz + "property int32 q\n" + faces + "0 0 0 1\n1 0 0 2\n0 0 -1 nan\n3 0 1 2\n",
         "element 'vertex' 2, property 'q' (int32): 'nan' is not a whole number"},
        {"word_in_ushort.ply",
         head + xyz + "property ushort q\n" + faces + "0 0 0 one\n1 0 0 2\n0 0 -1 3\n3 0 1 2\n",
         "element 'vertex' 0, property 'q' (ushort): 'one' is not a whole number from 0 to 65535"},
        {"over_uchar.ply",
         head + xyz + "property uchar q\n" + faces + "0 0 0 256\n1 0 0 2\n0 0 -1 3\n3 0 1 2\n",
         "property 'q' (uchar): '256' is not a whole number from 0 to 255"},
        {"negative_uint.ply",
         head + xyz + "property uint q\n" + faces + "0 0 0 1\n1 0 0 -1\n0 0 -1 3\n3 0 1 2\n",
         "property 'q' (uint): '-1' is not a whole number from 0 to 4294967295"},
        {"under_int8.ply",
         head + xyz + "property int8 q\n" + faces + "0 0 0 1\n1 0 0 -129\n0 0 -1 3\n3 0 1 2\n",
         "property 'q' (int8): '-129' is not a whole number from -128 to 127"},
        // float properties: finite decimal numbers in range
        {"hex_float.ply", head + xyz + faces + "0 0x1p3 0\n1 0 0\n0 0 -1\n3 0 1 2\n",
         "element 'vertex' 0, property 'y' (float): '0x1p3' is not a finite decimal number "
         "within a float's range"},
        {"nan_float.ply", head + xyz + faces + "0 0 0\nnan 0 0\n0 0 -1\n3 0 1 2\n",
         "element 'vertex' 1, property 'x' (float): 'nan' is not a finite decimal number"},
        {"beyond_float.ply", head + xyz + faces + "0 0 0\n1 0 0\n0 0 1e39\n3 0 1 2\n",
         "element 'vertex' 2, property 'z' (float): '1e39' is not a finite decimal number "
         "within a float's range"},
        {"double_x_beyond_float.ply",
         head + "property double x\nproperty double y\nproperty double z\n" + faces +
             "0 0 0\n1e300 0 0\n0 0 -1\n3 0 1 2\n",
         "property 'x' (double): '1e300' is not a finite decimal number within a float's range "
         "(the reader reads it as a float)"},
        {"beyond_double.ply",
         head + xyz + "property float64 quality\n" + faces +
             "0 0 0 1\n1 0 0 1e400\n0 0 -1 1\n3 0 1 2\n",
         "property 'quality' (float64): '1e400' is not a finite decimal number within a "
         "double's range"},
        // list sizes: whole numbers in the size type's range
        {"negative_size.ply",
         head + xyz + "element face 1\nproperty list int int vertex_indices\nend_header\n" + verts +
             "-1 0 1 2\n",
         "element 'face' 0, property 'vertex_indices': list size '-1' is not a whole number "
         "from 0 to 2147483647 (int)"},
        {"float_size.ply", head + xyz + faces + verts + "3.0 0 1 2\n",
         "element 'face' 0, property 'vertex_indices': list size '3.0' is not a whole number "
         "from 0 to 255 (uchar)"},
        {"over_uint8_size.ply",
         head + xyz + "element face 1\nproperty list uint8 int vertex_indices\nend_header\n" +
             verts + "256 0 1 2\n",
         "list size '256' is not a whole number from 0 to 255 (uint8)"},
        // (OpenMesh refuses a file with any other list count type: named here)
        {"uint_size_type.ply",
         head + xyz + "element face 1\nproperty list uint int vertex_indices\nend_header\n" +
             verts + "3 0 1 2\n",
         "element 'face': list count type 'uint' is not supported (uchar, uint8, uint16 or int)"},
        // list items: of the item type, and vertex indices of vertices read before
        {"float_index.ply", head + xyz + faces + verts + "3 0 1.5 2\n",
         "element 'face' 0, property 'vertex_indices' item 1 (int): '1.5' is not a whole number"},
        {"short_index.ply",
         head + xyz + "element face 1\nproperty list uchar short vertex_indices\nend_header\n" +
             verts + "3 0 1 40000\n",
         "property 'vertex_indices' item 2 (short): '40000' is not a whole number from -32768 "
         "to 32767"},
        {"index_out_of_range.ply", head + xyz + faces + verts + "3 0 1 3\n",
         "element 'face' 0, property 'vertex_indices' item 2: vertex index '3' is not a whole "
         "number below 3"},
        {"negative_index.ply", head + xyz + faces + verts + "3 -1 1 2\n",
         "property 'vertex_indices' item 0: vertex index '-1' is not a whole number below 3"},
        {"float_typed_index.ply",
         head + xyz + "element face 1\nproperty list uchar float vertex_indices\nend_header\n" +
             verts + "3 0 1 2.0\n",
         "property 'vertex_indices' item 2: vertex index '2.0' is not a whole number below 3"},
        {"faces_first.ply",
         "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
         "element vertex 3\n" +
             xyz + "end_header\n3 0 1 2\n" + verts,
         "element 'face' 0, property 'vertex_indices' item 0: vertex index '0' is not a whole "
         "number below 0"},
        // a list OpenMesh's text reader reads as one token
        {"texcoord_list.ply",
         head + xyz +
             "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar float "
             "texcoord\nend_header\n" +
             verts + "3 0 1 2 6 0 0 1 0 0 1\n",
         "element 'face' 0, property 'texcoord': a list of 6 items (OpenMesh's text reader reads "
         "only a face's vertex_indices as a list"},
    };
    for (const Case& c : cases) {
        const auto path = dir.write(c.file, c.text);
        INFO(c.text);
        requireFileError(loadMesh(path), path, c.needle);
    }
    SECTION("what the reader reads right still loads") {
        const std::pair<const char*, std::string> fine[] = {
            // integers with a sign, leading zeros; a float property holding an integer
            {"signs.ply", head + xyz + "property int q\nproperty uchar r\n" + faces +
                              "0 0 0 +5 007\n1 0 0 -0 255\n0 0 -1 -2147483648 0\n3 0 1 2\n"},
            // a double that only a double holds, in a property the reader skips
            {"double.ply", head + xyz + "property double quality\n" + faces +
                               "0 0 0 1e300\n1 0 0 -2.5e-300\n0 0 -1 0\n3 0 1 2\n"},
            // an empty extra list is one token, which is how the reader reads it
            {"empty_list.ply",
             head + xyz +
                 "element face 1\nproperty list uchar int vertex_index\nproperty list uchar "
                 "float texcoord\nend_header\n" +
                 verts + "3 0 1 2 0\n"},
            // a uint16 size type; indices in a uint list
            {"uint_list.ply",
             head + xyz + "element face 1\nproperty list uint16 uint vertex_indices\nend_header\n" +
                 verts + "3 0 1 2\n"},
        };
        for (const auto& [file, text] : fine) {
            const auto path = dir.write(file, text);
            INFO(text);
            auto r = loadMesh(path);
            CAPTURE(r.ok() ? std::string() : r.error());
            REQUIRE(r.ok());
            CHECK(r->report.file_vertices == 3);
            CHECK(r->report.file_faces == 1);
            CHECK_FALSE(r->report.repaired());
        }
    }
}

namespace {

// PLY integer types and their ranges, and the float types.
struct IntType {
    const char* name;
    int64_t lo, hi;
};
constexpr IntType kIntTypes[] = {{"char", -128, 127},
                                 {"uchar", 0, 255},
                                 {"short", -32768, 32767},
                                 {"ushort", 0, 65535},
                                 {"int", INT32_MIN, INT32_MAX},
                                 {"uint", 0, UINT32_MAX},
                                 {"int8", -128, 127},
                                 {"uint8", 0, 255},
                                 {"int16", -32768, 32767},
                                 {"uint16", 0, 65535},
                                 {"int32", INT32_MIN, INT32_MAX},
                                 {"uint32", 0, UINT32_MAX}};
const char* const kFloatTypes[] = {"float", "double", "float32", "float64"};
const char* const kCountTypes[] = {"uchar", "uint8", "uint16", "int"};  // those OpenMesh reads

const IntType* intType(const std::string& t) {
    for (const IntType& i : kIntTypes)
        if (t == i.name) return &i;
    return nullptr;
}

// One value of a random text PLY, with what it belongs to.
struct PlyToken {
    enum Kind { kScalar, kSize, kIndex };
    std::string text;
    std::string element;
    uint64_t item = 0;
    std::string property;
    std::string type;  // the value's type; a list size's count type
    Kind kind = kScalar;
    bool read_as_float = false;  // x, y, z: OpenMesh reads them into floats
};

// A random text PLY grid of n x n vertices, as quads or triangle pairs: coordinates and
// extra properties of random integer and float types, a random list count type and index
// type, an empty extra list, an extra element; tokens split over lines at random.
struct RandomTextPly {
    std::string header;
    std::vector<PlyToken> tokens;
    std::vector<std::string> separators;  // after each token
    size_t vertices = 0, faces = 0, triangles = 0;
    std::string text() const {
        std::string s = header;
        for (size_t i = 0; i < tokens.size(); ++i) s += tokens[i].text + separators[i];
        return s;
    }
};

// prefix + number (GCC 12 warns falsely, -Wrestrict, on `"q" + std::to_string(k)`)
std::string prefixed(const char* prefix, int64_t v) {
    std::string s(prefix);
    s.append(std::to_string(v));
    return s;
}

std::string randomType(Rng& rng) {
    const uint32_t k = rng.below(16);
    return k < 12 ? kIntTypes[k].name : kFloatTypes[k - 12];
}

// A valid token of `type` near `v` (integers: v itself, or anything in range when v < 0).
std::string randomValue(Rng& rng, const std::string& type, double v, bool read_as_float) {
    if (const IntType* t = intType(type)) {
        if (v >= 0) return std::to_string(int64_t(v));
        switch (rng.below(4)) {
            case 0: return std::to_string(t->lo);
            case 1: return std::to_string(t->hi);
            case 2: return prefixed("+", t->hi);
            default:
                return std::to_string(t->lo + int64_t(rng.below(uint32_t(
                                                  std::min<int64_t>(t->hi - t->lo, 1000000)))));
        }
    }
    if (v < 0) {  // anything: big, small, with exponents and signs
        const bool dbl = (type == "double" || type == "float64") && !read_as_float;
        const char* any[] = {"-3.4e38", "1e-40", "+.5", "7.", "-0", "2E+5", "1e300", "-1e-300"};
        const std::string s = any[rng.below(dbl ? 8 : 6)];
        return s;
    }
    char buf[64];
    switch (rng.below(3)) {
        case 0: std::snprintf(buf, sizeof buf, "%.9g", v); break;
        case 1: std::snprintf(buf, sizeof buf, "%.6e", v); break;
        default: std::snprintf(buf, sizeof buf, "%.3f", v); break;
    }
    return buf;
}

RandomTextPly randomTextPly(Rng& rng) {
    RandomTextPly out;
    const int n = 2 + int(rng.below(5));
    const bool quads = rng.below(2) == 1;
    const std::string xyz_types[3] = {randomType(rng), randomType(rng), randomType(rng)};
    const uint32_t vertex_extras = rng.below(3);
    std::vector<std::string> vertex_extra_types;
    for (uint32_t k = 0; k < vertex_extras; ++k) vertex_extra_types.push_back(randomType(rng));
    const std::string count_type = kCountTypes[rng.below(4)];
    // Index types that hold every index (n * n <= 36).
    const std::string index_type = randomType(rng);
    const bool face_flags = rng.below(2) == 1;
    const std::string flags_type = randomType(rng);
    const bool face_list = rng.below(2) == 1;  // an empty extra list
    const std::string texcoord_count = kCountTypes[rng.below(4)];
    const uint32_t materials = rng.below(3);
    const std::string material_type = randomType(rng);

    out.vertices = size_t(n * n);
    out.faces = size_t((n - 1) * (n - 1) * (quads ? 1 : 2));
    out.triangles = size_t(2 * (n - 1) * (n - 1));
    std::string& h = out.header;
    h = "ply\nformat ascii 1.0\ncomment random grid\nelement vertex " +
        std::to_string(out.vertices) + "\n";
    const char* xyz[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; ++c) h += "property " + xyz_types[c] + " " + xyz[c] + "\n";
    for (uint32_t k = 0; k < vertex_extras; ++k)
        h += "property " + vertex_extra_types[k] + " q" + std::to_string(k) + "\n";
    h += "element face " + std::to_string(out.faces) + "\nproperty list " + count_type + " " +
         index_type + " vertex_indices\n";
    if (face_flags) h += "property " + flags_type + " flags\n";
    if (face_list) h += "property list " + texcoord_count + " float texcoord\n";
    h += "element material " + std::to_string(materials) + "\nproperty " + material_type +
         " shine\nend_header\n";

    auto add = [&](PlyToken t) {
        out.tokens.push_back(std::move(t));
        const uint32_t s = rng.below(10);
        out.separators.push_back(s == 0 ? "\n" : s == 1 ? "\t" : s == 2 ? "   " : " ");
    };
    auto endRow = [&] { out.separators.back() = rng.below(4) ? "\n" : " \r\n"; };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const uint64_t item = uint64_t(j * n + i);
            const double v[3] = {intType(xyz_types[0]) ? i : i + 0.25 * rng.uniform(),
                                 intType(xyz_types[1]) ? double(rng.below(2)) : 0.1 * rng.uniform(),
                                 intType(xyz_types[2]) ? j : j + 0.25 * rng.uniform()};
            for (int c = 0; c < 3; ++c)
                add({randomValue(rng, xyz_types[c], v[c], true), "vertex", item, xyz[c],
                     xyz_types[c], PlyToken::kScalar, true});
            for (uint32_t k = 0; k < vertex_extras; ++k)
                add({randomValue(rng, vertex_extra_types[k], -1, false), "vertex", item,
                     prefixed("q", k), vertex_extra_types[k]});
            endRow();
        }
    uint64_t face = 0;
    auto addFace = [&](std::vector<int> corners) {
        add({std::to_string(corners.size()), "face", face, "vertex_indices", count_type,
             PlyToken::kSize});
        for (int c : corners)
            add({rng.below(8) ? std::to_string(c) : prefixed("+", c), "face", face,
                 "vertex_indices", index_type, PlyToken::kIndex});
        if (face_flags)
            add({randomValue(rng, flags_type, -1, false), "face", face, "flags", flags_type});
        if (face_list) add({"0", "face", face, "texcoord", texcoord_count, PlyToken::kSize});
        endRow();
        ++face;
    };
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            const int v = j * n + i;
            if (quads) {
                addFace({v, v + n, v + n + 1, v + 1});
            } else {
                addFace({v, v + n, v + 1});
                addFace({v + 1, v + n, v + n + 1});
            }
        }
    for (uint32_t k = 0; k < materials; ++k) {
        add({randomValue(rng, material_type, -1, false), "material", k, "shine", material_type});
        endRow();
    }
    return out;
}

// A token of the kind `t` must refuse.
std::string badToken(Rng& rng, const PlyToken& t, size_t vertices) {
    const IntType* it = intType(t.type);
    if (t.kind == PlyToken::kIndex && rng.below(3) == 0) {
        // a value of the item type that names no vertex
        if (it) return rng.below(2) && it->lo < 0 ? "-1" : std::to_string(vertices + rng.below(5));
        return rng.below(2) ? "2.5" : std::to_string(vertices) + ".0";
    }
    if (t.kind == PlyToken::kSize) {
        const char* bad[] = {"-1", "1.5", "word", "0x3", "3e0", "nan"};
        if (rng.below(3) == 0) return std::to_string(it->hi + 1);
        return bad[rng.below(6)];
    }
    if (it) {
        const char* bad[] = {"1.5", "1e3", "0x10", "nan", "word", "-inf", "3.", "1_000"};
        switch (rng.below(3)) {
            case 0: return std::to_string(it->hi + 1);
            case 1: return std::to_string(it->lo - 1);
            default: return bad[rng.below(8)];
        }
    }
    const bool dbl = (t.type == "double" || t.type == "float64") && !t.read_as_float;
    const char* bad[] = {"0x1p3", "nan", "inf", "-inf", "word", "1.5.2", "1e", "--1", "0x10"};
    if (rng.below(3) == 0) return dbl ? (rng.below(2) ? "1e400" : "-1e309") : "3.5e38";
    return bad[rng.below(9)];
}

}  // namespace

TEST_CASE("random text PLY files load, and any one bad token is refused by name",
          "[world][mesh_io][ply]") {
    TempDir dir;
    for (uint64_t seed = 1; seed <= 300; ++seed) {
        Rng rng(seed);
        INFO("seed " << seed);
        const RandomTextPly ply = randomTextPly(rng);
        const auto good = dir.write("good" + std::to_string(seed) + ".ply", ply.text());
        INFO(ply.header);
        auto r = loadMesh(good);
        CAPTURE(r.ok() ? std::string() : r.error());
        REQUIRE(r.ok());
        CHECK(r->report.file_vertices == ply.vertices);
        CHECK(r->report.file_faces == ply.faces);
        CHECK(r->mesh.triangleCount() == ply.triangles);
        CHECK_FALSE(r->report.repaired());

        RandomTextPly bad = ply;
        PlyToken& t = bad.tokens[rng.below(uint32_t(bad.tokens.size()))];
        t.text = badToken(rng, t, ply.vertices);
        INFO("token " << t.text << " in " << t.element << " " << t.item << ", " << t.property
                      << " (" << t.type << ")");
        const auto path = dir.write("bad" + std::to_string(seed) + ".ply", bad.text());
        auto rb = loadMesh(path);
        REQUIRE_FALSE(rb.ok());
        INFO(rb.error());
        CHECK(rb.error().rfind(path + ": ", 0) == 0);
        CHECK(rb.error().find('\n') == std::string::npos);
        CHECK(rb.error().find("element '" + t.element + "' " + std::to_string(t.item) + ",") !=
              std::string::npos);
        CHECK(rb.error().find("property '" + t.property + "'") != std::string::npos);
        CHECK(rb.error().find(t.text) != std::string::npos);
    }
}

namespace {

// Header lines of no PLY keyword, as exporters write them.
const char* const kExporterLines[] = {"Created by Blender3D 247 - www.blender.org",
                                      "Created by Blender3D 249", "Generated by MyTool 2.0",
                                      "VCGLIB generated", "element-free note: 3 property list"};

// `header` with `n` exporter lines inserted after random lines (never before line 2, never
// after end_header); the first inserted line's text in *first.
std::string withExporterLines(Rng& rng, const std::string& header, int n, std::string* first) {
    std::vector<std::string> lines;
    size_t at = 0;
    while (at < header.size()) {
        const size_t eol = header.find('\n', at);
        lines.push_back(header.substr(at, eol - at + 1));
        at = eol + 1;
    }
    std::vector<size_t> inserted;  // positions in the growing list
    for (int k = 0; k < n; ++k) {
        // Between line 1 ("ply") and the last line ("end_header").
        const size_t pos = 1 + rng.below(uint32_t(lines.size() - 1));
        lines.insert(lines.begin() + long(pos), std::string(kExporterLines[rng.below(5)]) + "\n");
        for (size_t& p : inserted)
            if (p >= pos) ++p;
        inserted.push_back(pos);
    }
    const size_t first_pos = *std::min_element(inserted.begin(), inserted.end());
    *first = lines[first_pos].substr(0, lines[first_pos].size() - 1);
    std::string out;
    for (const std::string& l : lines) out += l;
    return out;
}

}  // namespace

TEST_CASE("PLY header lines of no keyword are skipped with a warning, as other readers do",
          "[world][mesh_io][ply]") {
    TempDir dir;
    SECTION("text PLY: the same mesh as without them, and the report says which") {
        for (uint64_t seed = 1; seed <= 120; ++seed) {
            Rng rng(seed * 7 + 1);
            INFO("seed " << seed);
            const RandomTextPly ply = randomTextPly(rng);
            const auto clean =
                loadMesh(dir.write(prefixed("c", int64_t(seed)) + ".ply", ply.text()));
            REQUIRE(clean.ok());
            RandomTextPly noted = ply;
            std::string first;
            const int n = 1 + int(rng.below(3));
            noted.header = withExporterLines(rng, ply.header, n, &first);
            INFO(noted.header);
            const auto path = dir.write(prefixed("n", int64_t(seed)) + ".ply", noted.text());
            const auto r = loadMesh(path);
            CAPTURE(r.ok() ? std::string() : r.error());
            REQUIRE(r.ok());
            CHECK(r->report.ignored_header_lines == size_t(n));
            CHECK(r->report.repaired());
            CHECK(r->report.repairsText().find(first.substr(0, 40)) != std::string::npos);
            REQUIRE(r->mesh.positions.size() == clean->mesh.positions.size());
            CHECK(r->mesh.positions == clean->mesh.positions);
            CHECK(r->mesh.triangles == clean->mesh.triangles);
        }
    }
    SECTION("binary PLY: the data after the header is read from the right byte") {
        for (uint64_t seed = 1; seed <= 60; ++seed) {
            Rng rng(seed * 13 + 5);
            INFO("seed " << seed);
            std::vector<vec3> v;
            std::vector<std::array<int32_t, 3>> f;
            const int quads = 1 + int(rng.below(20));
            for (int q = 0; q < quads; ++q) {
                const vec3 o(rng.uniform(-50.0f, 50.0f), rng.uniform(-5.0f, 5.0f),
                             rng.uniform(-50.0f, 50.0f));
                const int32_t b = int32_t(v.size());
                v.insert(v.end(), {o, o + vec3(1, 0, 0), o + vec3(0, 0, 1)});
                f.push_back({b, b + 2, b + 1});
            }
            const std::string bytes = binaryPly(v, f);
            const size_t end = bytes.find("end_header\n") + 11;
            std::string first;
            const std::string header =
                withExporterLines(rng, bytes.substr(0, end), 1 + int(rng.below(3)), &first);
            const auto path =
                dir.write(prefixed("b", int64_t(seed)) + ".ply", header + bytes.substr(end));
            const auto r = loadMesh(path);
            CAPTURE(r.ok() ? std::string() : r.error());
            REQUIRE(r.ok());
            CHECK(r->report.file_vertices == v.size());
            CHECK(r->mesh.triangleCount() == f.size());
            CHECK(r->report.ignored_header_lines >= 1);
        }
    }
    SECTION("still refused: a first line that is not 'ply', and an unknown word in line 1") {
        const auto a =
            dir.write("a.ply", "Created by Blender3D 247\nply\nformat ascii 1.0\nend_header\n");
        requireFileError(loadMesh(a), a, "does not start with 'ply'");
        const auto b = dir.write("b.ply", "plyx\nformat ascii 1.0\nend_header\n");
        requireFileError(loadMesh(b), b, "malformed PLY header");
    }
}
