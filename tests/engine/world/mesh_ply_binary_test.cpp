// Binary PLY files: the data walk, the lists, the types the reader converts, and the
// header rules that keep OpenMesh reading the data as it is laid out (mesh_ply.cpp).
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

namespace {

// A random binary PLY grid of quads (as triangle pairs) in either byte order, with any of
// the list count types OpenMesh reads, extra scalar properties of random types, and an
// extra element after the faces.
struct RandomPly {
    std::string bytes;
    size_t triangles = 0;
    std::vector<size_t> list_counts;  // byte offsets of every face's list count
    std::string count_type;
};

template <typename T>
std::string ordered(T v, bool big) {
    std::string b = bytesOf(v);
    if (big) std::reverse(b.begin(), b.end());
    return b;
}

RandomPly randomBinaryPly(Rng& rng) {
    RandomPly out;
    const bool big = rng.below(2) == 1;
    const int n = 2 + int(rng.below(6));  // n x n vertices
    const char* count_types[] = {"uchar", "uint8", "uint16", "int"};
    out.count_type = count_types[rng.below(4)];
    const char* extra_types[] = {"uchar", "short", "int", "double", "float"};
    const char* vertex_extra = rng.below(2) ? extra_types[rng.below(5)] : nullptr;
    const char* face_extra = rng.below(2) ? extra_types[rng.below(5)] : nullptr;
    const uint32_t extra_count = rng.below(3);
    std::string h = "ply\nformat " +
                    std::string(big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\ncomment random grid\nelement vertex " + std::to_string(n * n) +
                    "\nproperty float x\nproperty float y\nproperty float z\n";
    if (vertex_extra) h += std::string("property ") + vertex_extra + " quality\n";
    const int faces = 2 * (n - 1) * (n - 1);
    h += "element face " + std::to_string(faces) + "\nproperty list " + out.count_type +
         " int vertex_indices\n";
    if (face_extra) h += std::string("property ") + face_extra + " flags\n";
    h += "element material " + std::to_string(extra_count) + "\nproperty uchar red\n";
    h += "end_header\n";
    std::string d;
    auto scalar = [&](const char* type) {
        const std::string t = type;
        if (t == "uchar") d += char(rng.below(256));
        if (t == "short") d += ordered(int16_t(rng.below(1000)), big);
        if (t == "int") d += ordered(int32_t(rng.below(1000)), big);
        if (t == "double") d += ordered(double(rng.uniform()), big);
        if (t == "float") d += ordered(float(rng.uniform()), big);
    };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            d += ordered(float(i), big) + ordered(0.1f * rng.uniform(), big) +
                 ordered(float(j), big);
            if (vertex_extra) scalar(vertex_extra);
        }
    auto face = [&](int32_t a, int32_t b, int32_t c) {
        out.list_counts.push_back(h.size() + d.size());
        if (out.count_type == "uint16")
            d += ordered(uint16_t(3), big);
        else if (out.count_type == "int")
            d += ordered(int32_t(3), big);
        else
            d += char(3);
        d += ordered(a, big) + ordered(b, big) + ordered(c, big);
        if (face_extra) scalar(face_extra);
    };
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            const int32_t v = j * n + i;
            face(v, v + n, v + 1);
            face(v + 1, v + n, v + n + 1);
        }
    for (uint32_t k = 0; k < extra_count; ++k) d += char(rng.below(256));
    out.bytes = h + d;
    out.triangles = size_t(faces);
    return out;
}

// Writes `bytes` as NAME and requires it to load with `triangles` triangles.
void requireLoads(TempDir& dir, const std::string& name, const std::string& bytes,
                  size_t triangles) {
    const auto path = dir.write(name, bytes);
    auto r = loadMesh(path);
    CAPTURE(r.ok() ? std::string() : r.error());
    REQUIRE(r.ok());
    CHECK(r->mesh.triangleCount() == triangles);
}

// Where a random face's list count is in a random file, and the file's byte order.
struct ListCount {
    size_t at = 0;
    bool big = false;
};
ListCount randomListCount(const RandomPly& ply, Rng& rng) {
    return {ply.list_counts[rng.below(uint32_t(ply.list_counts.size()))],
            ply.bytes.find("binary_big_endian") != std::string::npos};
}

bool floatingType(const std::string& t) { return t.rfind("float", 0) == 0 || t == "double"; }
bool integerType(const std::string& t) { return !floatingType(t); }
bool notDoubleType(const std::string& t) { return t != "double" && t != "float64"; }
bool anyType(const std::string&) { return true; }

}  // namespace

TEST_CASE("binary PLY data is walked as the reader will read it", "[world][mesh_io][ply]") {
    // OpenMesh's binary PLY reader trusts each face's list count: a negative or huge one
    // made it loop for ever. Every list must fit in the file, and the data must start
    // where OpenMesh starts reading it.
    TempDir dir;
    for (uint64_t seed = 1; seed <= 40; ++seed) {
        Rng rng(seed);
        INFO("seed " << seed);
        RandomPly ply = randomBinaryPly(rng);
        INFO("count type " << ply.count_type);
        requireLoads(dir, "good" + std::to_string(seed) + ".ply", ply.bytes, ply.triangles);
        // A lying list count in a random face: negative (int only) or past the end.
        std::string bad = ply.bytes;
        const auto [at, big] = randomListCount(ply, rng);
        const char* expected = "runs past the end of the file";
        if (ply.count_type == "int") {
            const int32_t v = rng.below(2) ? -int32_t(1 + rng.below(1000))
                                           : int32_t(0x7fffffff - rng.below(1000));
            expected = v < 0 ? "negative list size" : "corners (limit 4096";
            bad.replace(at, 4, ordered(v, big));
        } else if (ply.count_type == "uint16") {
            const uint16_t v = 0xffff;
            expected = "a face with 65535 corners (limit 4096";
            bad.replace(at, 2, ordered(v, big));
        } else {
            if (bad.size() - at > 4 * 255) continue;  // 255 items may still fit
            bad[at] = char(255);
        }
        const auto lie = dir.write("lie" + std::to_string(seed) + ".ply", bad);
        requireFileError(loadMesh(lie), lie, expected);
        // Cut anywhere in the data: refused or read, never a hang.
        const size_t header = ply.bytes.find("end_header\n") + 11;
        const size_t cut = header + rng.below(uint32_t(ply.bytes.size() - header));
        const auto cut_path =
            dir.write("cut" + std::to_string(seed) + ".ply", ply.bytes.substr(0, cut));
        auto rc = loadMesh(cut_path);
        if (!rc.ok()) {
            CHECK(rc.error().rfind(cut_path + ": ", 0) == 0);
            CHECK(rc.error().find('\n') == std::string::npos);
        }
    }
    SECTION("headers whose data OpenMesh would start reading at the wrong byte") {
        Rng rng(7);
        const std::string bytes = randomBinaryPly(rng).bytes;
        const size_t e = bytes.find("end_header\n");
        const std::pair<std::string, const char*> cases[] = {
            {bytes.substr(0, e - 1) + "  \nend_header\n" + bytes.substr(e + 11),
             "alone on its line"},
            {bytes.substr(0, e) + "\nend_header\n" + bytes.substr(e + 11), "alone on its line"},
            {bytes.substr(0, e) + "comment last\nend_header\n" + bytes.substr(e + 11),
             "a comment line right before 'end_header'"},
            {bytes.substr(0, e) + "end_header \n" + bytes.substr(e + 11), "alone on its line"},
        };
        int i = 0;
        for (const auto& [text, message] : cases) {
            const auto path = dir.write("start" + std::to_string(i++) + ".ply", text);
            requireFileError(loadMesh(path), path, message);
        }
        // CR LF line ends throughout are fine.
        std::string crlf;
        const std::string head = bytes.substr(0, e + 11);
        for (char c : head) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
        const auto ok = dir.write("crlf.ply", crlf + bytes.substr(e + 11));
        auto r = loadMesh(ok);
        CAPTURE(r.ok() ? std::string() : r.error());
        CHECK(r.ok());
    }
    SECTION("elements without lists: skipped whole, a property-less one takes no bytes") {
        const std::string head =
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
            "property float y\nproperty float z\nelement nothing 5\nelement face 1\n"
            "property list uchar int vertex_indices\nend_header\n";
        std::string data;
        for (const vec3& p : {vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 0, -1)}) data += bytesOf(p);
        std::string face(1, char(3));
        for (int32_t i : {0, 1, 2}) face += bytesOf(i);
        const auto ok = dir.write("nothing.ply", head + data + face);
        auto r = loadMesh(ok);
        CAPTURE(r.ok() ? std::string() : r.error());
        REQUIRE(r.ok());
        CHECK(r->mesh.triangleCount() == 1);
        const auto cut = dir.write("cutverts.ply", head + data.substr(0, 20));
        requireFileError(loadMesh(cut), cut,
                         "binary PLY: the data ends inside element 'vertex' (3 items of 12 bytes");
    }
    SECTION("a list count type OpenMesh does not read, and keywords hidden in obj_info") {
        const std::string tail =
            "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uint int vertex_indices\nend_header\n" +
            std::string(12 * 3 + 4 + 12, '\0');
        const auto u = dir.write("uint.ply", "ply\nformat binary_little_endian 1.0\n" + tail);
        requireFileError(loadMesh(u), u, "list count type 'uint' is not supported");
        const auto o = dir.write("objinfo.ply",
                                 "ply\nformat ascii 1.0\nobj_info property "
                                 "list uchar int vertex_indices\nend_header\n");
        requireFileError(loadMesh(o), o, "obj_info holds the keyword 'property'");
    }
}

TEST_CASE("a binary PLY file is walked as binary whatever text its data holds",
          "[world][mesh_io][ply]") {
    // The walk's format is the header's: binary data (here, bytes after the faces) that
    // spell "format ascii 1.0" once made the check walk a binary file as text, where a
    // lying list count passed and the binary reader then asked for gigabytes.
    TempDir dir;
    for (uint64_t seed = 1; seed <= 30; ++seed) {
        Rng rng(seed);
        INFO("seed " << seed);
        RandomPly ply = randomBinaryPly(rng);
        const std::string text = rng.below(2) ? "format ascii 1.0\n" : "\nformat ascii 1.0 ";
        requireLoads(dir, "good" + std::to_string(seed) + ".ply", ply.bytes + text, ply.triangles);
        // A face's list count past the end of the file: refused by the binary walk.
        std::string bad = ply.bytes;
        const auto [at, big] = randomListCount(ply, rng);
        const char* expected = "runs past the end of the file";
        if (ply.count_type == "int") {
            bad.replace(at, 4, ordered(int32_t(4000), big));
        } else if (ply.count_type == "uint16") {
            bad.replace(at, 2, ordered(uint16_t(4000), big));
        } else {
            if (bad.size() - at > 4 * 255) continue;
            bad[at] = char(255);
        }
        const auto lie = dir.write("lie" + std::to_string(seed) + ".ply", bad + text);
        requireFileError(loadMesh(lie), lie, expected);
    }
    SECTION("a second format line is refused") {
        const auto two = dir.write("two.ply",
                                   "ply\nformat ascii 1.0\nformat binary_little_endian 1.0\n"
                                   "element vertex 0\nend_header\n");
        requireFileError(loadMesh(two), two, "line 3: a second 'format' line");
    }
}

TEST_CASE("binary PLY properties OpenMesh reads are refused in types it cannot convert",
          "[world][mesh_io][ply]") {
    // OpenMesh's binary reader converts coordinates, normals and texture coordinates only
    // from float or double, colours only from integers or float, vertex indices only from
    // integers: any other type it reads as 0 (an int32 y once made it read the faces from
    // the wrong byte and ask for 2 GiB). Every type for every such property: refused by
    // name exactly where the reader cannot convert it; otherwise the triangle is read with
    // its true corners.
    TempDir dir;
    const char* const kTypes[] = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                  "float", "double", "int8",    "uint8",  "int16", "uint16",
                                  "int32", "uint32", "float32", "float64"};
    // Writes value v in a PLY type.
    const auto value = [](const std::string& t, double v) {
        const std::string c = t == "char" || t == "int8"        ? "b"
                              : t == "uchar" || t == "uint8"    ? "B"
                              : t == "short" || t == "int16"    ? "h"
                              : t == "ushort" || t == "uint16"  ? "H"
                              : t == "int" || t == "int32"      ? "i"
                              : t == "uint" || t == "uint32"    ? "I"
                              : t == "double" || t == "float64" ? "d"
                                                                : "f";
        if (c == "b") return bytesOf(int8_t(v));
        if (c == "B") return bytesOf(uint8_t(v));
        if (c == "h") return bytesOf(int16_t(v));
        if (c == "H") return bytesOf(uint16_t(v));
        if (c == "i") return bytesOf(int32_t(v));
        if (c == "I") return bytesOf(uint32_t(v));
        if (c == "d") return bytesOf(double(v));
        return bytesOf(float(v));
    };
    struct Case {
        const char* element;  // "vertex" or "face"
        const char* name;     // the property (for "face": after the indices; "items": theirs)
        bool (*converts)(const std::string& type);
    };
    const Case cases[] = {
        {"vertex", "y", floatingType},  {"vertex", "nz", floatingType},
        {"vertex", "u", floatingType},  {"vertex", "red", notDoubleType},
        {"vertex", "quality", anyType}, {"face", "alpha", notDoubleType},
        {"face", "items", integerType},
    };
    const vec3 corners[3] = {vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 0, -1)};
    int k = 0;
    for (const Case& cs : cases) {
        for (const std::string type : kTypes) {
            const std::string name = cs.name;
            INFO(cs.element << " " << name << " " << type);
            const bool vertex_y = std::string(cs.element) == "vertex" && name == "y";
            const bool vertex_extra = std::string(cs.element) == "vertex" && !vertex_y;
            const bool items = name == "items";
            std::string head =
                "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                "property float x\nproperty " +
                std::string(vertex_y ? type : "float") + " y\nproperty float z\n";
            if (vertex_extra) head += "property " + type + " " + name + "\n";
            head += "element face 1\nproperty list uchar " + std::string(items ? type : "int") +
                    " vertex_indices\n";
            if (std::string(cs.element) == "face" && !items)
                head += "property " + type + " " + name + "\n";
            head += "end_header\n";
            std::string data;
            for (const vec3& p : corners) {
                data += bytesOf(p.x) + (vertex_y ? value(type, p.y) : bytesOf(p.y)) + bytesOf(p.z);
                if (vertex_extra) data += value(type, 1.0);
            }
            data += char(3);
            for (int i : {0, 1, 2}) data += items ? value(type, i) : bytesOf(int32_t(i));
            if (std::string(cs.element) == "face" && !items) data += value(type, 1.0);
            const auto path = dir.write("t" + std::to_string(k++) + ".ply", head + data);
            auto r = loadMesh(path);
            if (!cs.converts(type)) {
                requireFileError(r, path, "OpenMesh's binary reader reads");
                continue;
            }
            CAPTURE(r.ok() ? std::string() : r.error());
            REQUIRE(r.ok());
            REQUIRE(r->mesh.triangleCount() == 1);
            REQUIRE(r->mesh.vertexCount() == 3);
            for (const vec3& p : r->mesh.positions) {
                bool found = false;
                for (const vec3& q : corners) found |= glm::length(p - q) < 1e-6f;
                CHECK(found);
            }
        }
    }
}

TEST_CASE("a PLY element with two properties of one name is refused at the header",
          "[world][mesh_io][ply]") {
    // OpenMesh's reader finds properties by name: a face with a second 'vertex_indices'
    // list made it take a count of 2^31 and run out of time and memory. Any property
    // line of a random file, repeated, in text and binary: refused, naming the line.
    TempDir dir;
    for (uint64_t seed = 1; seed <= 40; ++seed) {
        Rng rng(seed);
        INFO("seed " << seed);
        const std::string bytes = randomBinaryPly(rng).bytes;
        const size_t end = bytes.find("end_header\n");
        std::vector<size_t> starts;  // property lines
        size_t at = 0;
        while ((at = bytes.find("\nproperty ", at)) != std::string::npos && at < end)
            starts.push_back(++at);
        REQUIRE(!starts.empty());
        const size_t pick = starts[rng.below(uint32_t(starts.size()))];
        const size_t eol = bytes.find('\n', pick) + 1;
        const std::string line = bytes.substr(pick, eol - pick);
        const std::string name =
            line.substr(line.rfind(' ') + 1, line.size() - line.rfind(' ') - 2);
        const size_t line_number = size_t(std::count(bytes.begin(), bytes.begin() + eol, '\n')) + 1;
        std::string twice = bytes.substr(0, eol) + line + bytes.substr(eol);
        if (rng.below(2))
            twice.replace(twice.find("binary_"),
                          twice.find(' ', twice.find("binary_")) - twice.find("binary_"), "ascii");
        const auto path = dir.write("twice" + std::to_string(seed) + ".ply", twice);
        requireFileError(
            loadMesh(path), path,
            "line " + std::to_string(line_number) + ": a second property '" + name + "'");
    }
}

TEST_CASE("binary PLY lists other than a face's vertex indices are read as the reader reads them",
          "[world][mesh_io][ply]") {
    // OpenMesh's binary reader skips any list but a face's vertex_indices as one value of
    // the list's item type. Such a list is accepted only where both readings take the same
    // bytes (empty, its count as wide as one item), and nothing after the faces is read at
    // all. A face property declared before the indices is dropped from the reader's layout
    // (a list there made it take the indices' count from the wrong bytes and ask for
    // gigabytes): refused at the header, list or not.
    TempDir dir;
    const char* count_types[] = {"uchar", "uint8", "uint16", "int"};
    const char* item_types[] = {"uchar", "ushort", "int", "float", "double"};
    const auto width = [](const std::string& t) -> size_t {
        if (t == "uchar" || t == "uint8") return 1;
        if (t == "ushort" || t == "uint16") return 2;
        if (t == "double") return 8;
        return 4;
    };
    const auto count = [](const std::string& t, uint32_t n) {
        if (t == "uint16") return bytesOf(uint16_t(n));
        if (t == "int") return bytesOf(int32_t(n));
        return std::string(1, char(n));
    };
    int accepted = 0, refused = 0;
    for (uint64_t seed = 1; seed <= 60; ++seed) {
        Rng rng(seed);
        const std::string ct = count_types[rng.below(4)];
        const std::string it = item_types[rng.below(5)];
        const uint32_t items = rng.below(3) == 0 ? 0 : 1 + rng.below(3);
        const bool in_vertex = rng.below(3) == 0;
        const bool before = rng.below(2) == 1;  // in a face: before the indices
        const bool trailing = rng.below(2) == 1;
        INFO("seed " << seed << ": list " << ct << " " << it << " of " << items
                     << (in_vertex ? " in the vertices"
                         : before  ? " before"
                                   : " after"));
        std::string h =
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
            "property float y\nproperty float z\n";
        const std::string list = "property list " + ct + " " + it + " extra\n";
        if (in_vertex) h += list;
        h += "element face 1\n";
        if (!in_vertex && before) h += list;
        h += "property list uchar int vertex_indices\n";
        if (!in_vertex && !before) h += list;
        if (trailing) h += "element note 2\nproperty list int int words\n";
        h += "end_header\n";
        const std::string extra = count(ct, items) + std::string(items * width(it), '\x7f');
        std::string d;
        for (const vec3& p : {vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 0, -1)}) {
            d += bytesOf(p);
            if (in_vertex) d += extra;
        }
        std::string face(1, char(3));
        for (int32_t i : {0, 1, 2}) face += bytesOf(i);
        d += !in_vertex && before ? extra + face : !in_vertex ? face + extra : face;
        if (trailing) d += bytesOf(int32_t(0x7fffffff));  // never read
        const auto path = dir.write("list" + std::to_string(seed) + ".ply", h + d);
        auto r = loadMesh(path);
        if (!in_vertex && before) {
            requireFileError(r, path, "face property 'extra' before 'vertex_indices'");
            ++refused;
        } else if (items == 0 && width(ct) == width(it)) {
            CAPTURE(r.ok() ? std::string() : r.error());
            REQUIRE(r.ok());
            CHECK(r->mesh.triangleCount() == 1);
            ++accepted;
        } else {
            requireFileError(r, path, "reads only a face's vertex_indices as a list");
            CHECK(r.error().find("'extra'") != std::string::npos);
            ++refused;
        }
    }
    CHECK(accepted > 0);
    CHECK(refused > 0);
    SECTION("a scalar face property before the indices, in text or binary") {
        const std::string head =
            "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty int flags\nproperty list uchar int vertex_indices\n"
            "end_header\n";
        const auto text = dir.write(
            "flags.ply", "ply\nformat ascii 1.0\n" + head + "0 0 0\n1 0 0\n0 0 -1\n7 3 0 1 2\n");
        requireFileError(loadMesh(text), text, "face property 'flags' before 'vertex_indices'");
        std::string d;
        for (const vec3& p : {vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 0, -1)}) d += bytesOf(p);
        d += bytesOf(int32_t(7)) + std::string(1, char(3));
        for (int32_t i : {0, 1, 2}) d += bytesOf(i);
        const auto bin =
            dir.write("flags-bin.ply", "ply\nformat binary_little_endian 1.0\n" + head + d);
        requireFileError(loadMesh(bin), bin, "face property 'flags' before 'vertex_indices'");
    }
}
