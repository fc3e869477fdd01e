#include "tarsus/world/mesh_io.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tarsus/core/rng.h"
#include "tarsus/world/terrain.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::world;
using tarsus::world::test::bytesOf;
using tarsus::world::test::TempDir;

namespace {

// A one-line error naming the file first.
void requireFileError(const Result<LoadedMesh>& r, const std::string& path,
                      const std::string& needle) {
    REQUIRE_FALSE(r.ok());
    INFO(r.error());
    CHECK(r.error().rfind(path + ": ", 0) == 0);
    CHECK(r.error().find('\n') == std::string::npos);
    CHECK(r.error().find(needle) != std::string::npos);
}

std::string binaryStl(const std::vector<std::array<vec3, 3>>& tris, uint32_t claimed) {
    std::string s(80, ' ');
    s += bytesOf(claimed);
    for (const auto& t : tris) {
        s += bytesOf(vec3(0, 0, 1));
        for (const vec3& v : t) s += bytesOf(v);
        s += std::string(2, '\0');
    }
    return s;
}

std::string binaryPly(const std::vector<vec3>& v, const std::vector<std::array<int32_t, 3>>& f) {
    std::string s =
        "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(v.size()) +
        "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
        std::to_string(f.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const vec3& p : v) s += bytesOf(p);
    for (const auto& t : f) {
        s += char(3);
        for (int32_t i : t) s += bytesOf(i);
    }
    return s;
}

}  // namespace

TEST_CASE("loadMesh reads every format", "[world][mesh_io]") {
    TempDir dir;
    SECTION("OBJ quad is triangulated, normals face up") {
        const auto p =
            dir.write("quad.obj", "# quad\nv 0 0 0\nv 1 0 0\nv 1 0 -1\nv 0 0 -1\nf 1 2 3 4\n");
        auto r = loadMesh(p);
        REQUIRE(r.ok());
        CHECK(r->report.file_faces == 1);
        CHECK(r->mesh.triangleCount() == 2);
        CHECK(r->report.triangles == 2);
        CHECK_FALSE(r->report.repaired());
        for (const vec3& n : r->mesh.normals) CHECK(n.y == Approx(1.0f));
        CHECK(r->report.bounds.min_ws.z == Approx(-1.0f));
        CHECK(r->report.bounds.max_ws.x == Approx(1.0f));
    }
    SECTION("OFF pentagon gives 3 triangles") {
        const auto p =
            dir.write("pent.off", "OFF\n5 1 0\n0 0 0\n2 0 0\n3 0 1\n1 0 2\n-1 0 1\n5 0 1 2 3 4\n");
        auto r = loadMesh(p);
        REQUIRE(r.ok());
        CHECK(r->mesh.triangleCount() == 3);
    }
    SECTION("PLY ascii and binary") {
        const auto a = dir.write(
            "tri.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        auto ra = loadMesh(a);
        REQUIRE(ra.ok());
        CHECK(ra->mesh.triangleCount() == 1);
        const auto b =
            dir.write("tri_bin.ply", binaryPly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}));
        auto rb = loadMesh(b);
        REQUIRE(rb.ok());
        CHECK(rb->mesh.triangleCount() == 1);
    }
    SECTION("STL ascii and binary") {
        const auto a =
            dir.write("tri.stl",
                      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                      "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
        auto ra = loadMesh(a);
        REQUIRE(ra.ok());
        CHECK(ra->mesh.triangleCount() == 1);
        const auto b =
            dir.write("two.stl", binaryStl({{vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 1, 0)},
                                            {vec3(1, 0, 0), vec3(1, 1, 0), vec3(0, 1, 0)}},
                                           2));
        auto rb = loadMesh(b);
        REQUIRE(rb.ok());
        CHECK(rb->mesh.triangleCount() == 2);
    }
    SECTION("up axis z rotates file +z to world +y, scale multiplies") {
        const auto p = dir.write("zup.obj", "v 0 0 0\nv 1 0 0\nv 0 1 3\nf 1 2 3\n");
        MeshLoadSettings s;
        s.up = UpAxis::kZ;
        s.scale = 2.0f;
        auto r = loadMesh(p, s);
        REQUIRE(r.ok());
        CHECK(r->report.bounds.max_ws.y == Approx(6.0f));   // file z = 3, scaled
        CHECK(r->report.bounds.min_ws.z == Approx(-2.0f));  // file y = 1 -> world -z
        CHECK(r->report.bounds.max_ws.x == Approx(2.0f));
    }
}

TEST_CASE("loadMesh refuses or repairs bad input", "[world][mesh_io]") {
    TempDir dir;
    SECTION("empty file") {
        const auto p = dir.write("empty.obj", "");
        requireFileError(loadMesh(p), p, "empty");
    }
    SECTION("missing file") {
        const auto p = dir.file("nothing.ply");
        requireFileError(loadMesh(p), p, "no such file");
    }
    SECTION("point cloud (no faces)") {
        const auto p = dir.write("cloud.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 3 3 3\n");
        requireFileError(loadMesh(p), p, "no faces");
        const auto q = dir.write("cloud.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
        requireFileError(loadMesh(q), q, "no faces");
    }
    SECTION("malformed headers") {
        const auto a = dir.write("bad.off", "OFX\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        requireFileError(loadMesh(a), a, "malformed OFF header");
        const auto b = dir.write("bad2.off", "OFF\nthree 1 0\n0 0 0\n");
        requireFileError(loadMesh(b), b, "malformed OFF header");
        const auto c =
            dir.write("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
        requireFileError(loadMesh(c), c, "end_header");
        const auto d = dir.write("nomagic.ply", "plx\nformat ascii 1.0\nend_header\n");
        requireFileError(loadMesh(d), d, "malformed PLY header");
        const auto e =
            dir.write("badcount.ply", "ply\nformat ascii 1.0\nelement vertex -5\nend_header\n");
        requireFileError(loadMesh(e), e, "no valid count");
        const auto f =
            dir.write("badformat.ply", "ply\nformat utf7 1.0\nelement vertex 1\nend_header\n");
        requireFileError(loadMesh(f), f, "unknown format");
        const auto h = dir.write("orphan.ply",
                                 "ply\nformat ascii 1.0\n\nproperty list uchar int vertex_indices\n"
                                 "end_header\n00 1\n3 0 1 2\n");
        requireFileError(loadMesh(h), h, "line 4: 'property' before any 'element'");
        // OpenMesh reads the header token by token: no line may hold more than its fields
        // (a vertical tab put a property on the format line: a fuzzer finding).
        const std::string rest =
            "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0\n1 0 0\n0 0 1\n3 0 1 2\n";
        const std::pair<std::string, const char*> extra_cases[] = {
            {"ply\nformat ascii 1.00\vproperty list uchar int v\n" + rest,
             "line 2: 'property' after the format version"},
            {"ply extra\nformat ascii 1.0\n" + rest, "after the 'ply' magic word"},
            // A version out of a float's range failed OpenMesh's read: it hung.
            {"ply\nformat ascii 4" + std::string(100, '4') + "1.0\n" + rest, "is not a number"},
            {"ply\nformat ascii 1e-60\n" + rest, "is not a number"},
            {"ply\nformat ascii 1.0\nelement vertex 3 x\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 0 1\n3 0 1 2\n",
             "'x' after the element count"},
            {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x y\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 0 1\n3 0 1 2\n",
             "'y' after the property name"},
            {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header 0 0 0\n1 0 0\n0 0 1\n3 0 1 2\n",
             "'0' after 'end_header'"},
        };
        int n_extra = 0;
        for (const auto& [text, message] : extra_cases) {
            const auto path = dir.write("extra" + std::to_string(n_extra++) + ".ply", text);
            INFO(text);
            requireFileError(loadMesh(path), path, message);
        }
        CHECK(loadMesh(dir.write("fine.ply", "ply\nformat ascii 1.0\n" + rest)).ok());
        const auto g = dir.write("short.stl", std::string(40, 'x'));
        requireFileError(loadMesh(g), g, "too short");
    }
    SECTION("absurd counts are refused before any allocation") {
        const auto a =
            dir.write("huge.off", "OFF\n1000000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        requireFileError(loadMesh(a), a, "1000000000000 vertices");
        const auto b =
            dir.write("huge.ply",
                      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
                      "property float x\nproperty float y\nproperty float z\n"
                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n");
        requireFileError(loadMesh(b), b, "1000000000000");
        // Under the element limit but more than the file can hold.
        const auto c =
            dir.write("lying.ply",
                      "ply\nformat ascii 1.0\nelement vertex 40000000\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n0 0 0\n");
        requireFileError(loadMesh(c), c, "but the file has");
        const auto d = dir.write("lying.stl",
                                 binaryStl({{vec3(0), vec3(1, 0, 0), vec3(0, 1, 0)}}, 4000000000u));
        requireFileError(loadMesh(d), d, "4000000000 triangles");
    }
    SECTION("NaN coordinates: vertices and their triangles dropped, counted") {
        const float nan = std::numeric_limits<float>::quiet_NaN();
        const auto p = dir.write(
            "nan.ply", binaryPly({{0, 0, 0}, {1, 0, 0}, {0, 0, -1}, {nan, 0, 0}, {1, 0, -1}},
                                 {{0, 1, 2}, {1, 3, 2}, {1, 4, 2}}));
        auto r = loadMesh(p);
        REQUIRE(r.ok());
        CHECK(r->report.nonfinite_vertices == 1);
        CHECK(r->report.nonfinite_triangles == 1);
        CHECK(r->mesh.triangleCount() == 2);
        for (const vec3& v : r->mesh.positions) CHECK(isFinite(v));
        CHECK(r->report.repairsText().find("NaN") != std::string::npos);
        // Every vertex NaN: nothing left, an error rather than an empty mesh.
        const auto q = dir.write("allnan.stl", binaryStl({{vec3(nan), vec3(nan), vec3(nan)}}, 1));
        auto rq = loadMesh(q);
        REQUIRE_FALSE(rq.ok());
        CHECK(rq.error().rfind(q + ": ", 0) == 0);
        // NaN as text: OpenMesh's text readers would silently drop the vertex and shift
        // every later index, so text NaN/inf is refused with its line number.
        const auto o =
            dir.write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 0 -1\nv 0 0 -1\nf 1 2 4\nf 1 2 3\n");
        requireFileError(loadMesh(o), o, "line 3: non-finite coordinate 'nan'");
        const auto f = dir.write("inf.off", "OFF\n3 1 0\n0 0 0\n-inf 1 0\n0 1 0\n3 0 1 2\n");
        requireFileError(loadMesh(f), f, "line 4: non-finite coordinate '-inf'");
        const auto a = dir.write("nan.stl",
                                 "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                 "vertex 1 0 NaN\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
        requireFileError(loadMesh(a), a, "line 5: non-finite coordinate 'NaN'");
        // A comment mentioning "info" or "nan" is not a coordinate.
        const auto c =
            dir.write("comment.obj", "# nan info inf\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        CHECK(loadMesh(c).ok());
    }
    SECTION("OBJ lines the reader would choke on are refused with their line") {
        // OpenMesh's OBJ reader aborts the process (an assertion) on a face whose corner
        // list it cannot parse, and trusts indices: each case must be a one-line error.
        const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 0 -1\nv 0 0 -1\n";
        const std::pair<const char*, const char*> cases[] = {
            {"f /5 2 3 4\n", "line 5: face corner '/5'"},  // the fuzzer's find
            {"f\n", "line 5: face with 0 corners"},
            {"f 1 2\n", "face with 2 corners"},
            {"f 1 2 3/1\n", "face corner '3/1'"},    // no vt defined
            {"f 1 2 3//1\n", "face corner '3//1'"},  // no vn defined
            {"f 1 2 3x\n", "face corner '3x'"},
            {"f 1 2 3/1/1/1\n", "face corner '3/1/1/1'"},
            {"v 1 2\nf 1 2 3\n", "line 5: 'v' needs 3 numbers, got 2"},
            {"vn 1 x 0\nf 1 2 3\n", "line 5: 'vn' has a non-number 'x'"},
            {"f 1 2 3 \\\n4\n", "face corner '\\'"},
        };
        int i = 0;
        for (const auto& [tail, message] : cases) {
            const auto path = dir.write("bad" + std::to_string(i++) + ".obj", quad + tail);
            INFO(tail);
            requireFileError(loadMesh(path), path, message);
        }
        // OpenMesh's importer compares every pair of a face's corners: a face of more
        // than 4096 is refused in every format (a million took minutes).
        std::string huge = "f";
        for (int k = 0; k < 5000; ++k) huge.append(1, ' ').append(std::to_string(1 + k % 4));
        const auto h = dir.write("huge.obj", quad + huge + "\n");
        requireFileError(loadMesh(h), h, "line 5: a face with 4097 corners (limit 4096");
        std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n5000";
        for (int k = 0; k < 5000; ++k) off.append(1, ' ').append(std::to_string(k % 3));
        const auto o = dir.write("huge.off", off + "\n");
        requireFileError(loadMesh(o), o, "line 6: a face with 5000 corners (limit 4096");
        // The same faces written correctly load: relative indices, v/t, v//n, v/t/n.
        const auto ok =
            dir.write("good.obj", quad +
                                      "vt 0 0\nvt 1 0\nvn 0 1 0\nf 1/1/1 2/2/1 3//1\nf -4 -2 -1\n"
                                      "f\t1/1 3/2 4/1\n");
        auto r = loadMesh(ok);
        REQUIRE(r.ok());
        CHECK(r->mesh.triangleCount() == 3);
        // Vertex indices out of range are the reader's to drop, counted (next section).
    }
    SECTION("OFF counts exactly on line 2, as the reader takes them") {
        // OpenMesh reads line 2 as the counts: anything else left them unset and it
        // reserved gigabytes for "OFF 0 1 2" (a fuzzer finding).
        const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
        const std::pair<std::string, const char*> cases[] = {
            {"OFF 0 1 2\n", "line 1 must hold only 'OFF'"},
            {"OFF 3 1 0\n" + body, "line 1 must hold only 'OFF'"},
            {"OFF\n# comment\n3 1 0\n" + body, "line 2 must hold"},
            {"OFF\n\n3 1 0\n" + body, "no comment or blank line"},
            {"OFF\n3 1 0 # x\n" + body, "got '#'"},
            {"OFF\n3 1\n" + body, "line 2 must hold"},
            {"\nOFF\n3 1 0\n" + body, "line 2 must hold"},
            // "BINARY" not right after the magic word: text to OpenMesh (a fuzzer finding).
            {"OFF 0\xca"
             "BINARY\xca\xca\xca 1",
             "line 1 must hold only 'OFF'"},
            {"OFF  BINARY\n3 1 0\n" + body, "line 1 must hold only 'OFF'"},
            {"OFF", "malformed OFF header"},
            // Binary OFF: OpenMesh trusts its counts (3.3 GB reserved, endless loops).
            {"OFF BINARY\n1 \n1*1 0\n" + std::string(40, '\0'), "binary OFF is not supported"},
            {"OFF\vBINARY01 0\n" + std::string(40, '\0'), "binary OFF is not supported"},
            {"OFF BINAR", "malformed OFF header"},
        };
        int i = 0;
        for (const auto& [text, message] : cases) {
            const auto path = dir.write("hdr" + std::to_string(i++) + ".off", text);
            INFO(text);
            requireFileError(loadMesh(path), path, message);
        }
        {
            // Binary OFF is refused: OpenMesh's reader trusts its counts (fuzzer findings).
            std::string bin = "OFF BINARY\n";
            const int32_t counts[3] = {3, 1, 0};
            const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 0, -1};
            const int32_t face[5] = {3, 0, 1, 2, 0};
            bin.append(reinterpret_cast<const char*>(counts), sizeof counts);
            bin.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
            bin.append(reinterpret_cast<const char*>(face), sizeof face);
            const auto path = dir.write("bin.off", bin);
            requireFileError(loadMesh(path), path, "binary OFF is not supported");
        }
        const auto ok =
            dir.write("crlf.off", "OFF\r\n3 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n");
        CHECK(loadMesh(ok).ok());
    }
    SECTION("text OFF and PLY data: numbers only, lists as long as they say") {
        // OpenMesh's text readers do not check their stream: a word where a number belongs
        // left a list size unset and the PLY reader looped for ever (a fuzzer finding).
        const std::string ply_head =
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n";
        const std::string verts = "0 0 0\n1 0 0\n0 0 -1\n";
        std::string int_list_head = ply_head;
        int_list_head.replace(int_list_head.find("uchar"), 5, "int");
        const std::pair<std::string, const char*> ply_cases[] = {
            {ply_head + verts + "\x9a\x01v 1 2\n",
             "line 13: element 'face' 0, property 'vertex_indices': list size '"},
            {ply_head + verts + "3 0 1\n", "runs past the end of the file"},
            {ply_head + verts + "4000000000 0 1 2\n", "a face with 4000000000 corners (limit 4096"},
            {ply_head + verts + "5000 0 1 2\n",
             "line 13: element 'face' 0, property 'vertex_indices': a face with 5000 corners"},
            // (OpenMesh reads any list size as an unsigned int: 4000 items in a uchar list
            // would be read.)
            {ply_head + verts + "4000 0 1 2\n",
             "list size '4000' is not a whole number from 0 to 255"},
            {int_list_head + verts + "4000 0 1 2\n",
             "a list of 4000 items runs past the end of the file"},
            {ply_head + verts + "-3 0 1 2\n", "list size '-3' is not a whole number"},
            {ply_head + verts + "3 0 x 2\n",
             "line 13: element 'face' 0, property 'vertex_indices' item 1 (int): 'x' is not a "
             "whole number"},
            {ply_head + "0 0 0\n1 0 0\n", "the data ends inside element 'vertex' 2 of 3"},
            {ply_head + "0 0 0\n1 inf 0\n0 0 -1\n3 0 1 2\n",
             "line 11: element 'vertex' 1, property 'y' (float): 'inf' is not a finite decimal "
             "number"},
        };
        int i = 0;
        for (const auto& [text, message] : ply_cases) {
            const auto path = dir.write("data" + std::to_string(i++) + ".ply", text);
            INFO(text);
            requireFileError(loadMesh(path), path, message);
        }
        // Elements on shared lines, or split over lines, are fine: the reader is token based.
        const auto ok = dir.write("tokens.ply", ply_head + "0 0 0 1 0 0\n0 0\n-1 3 0\n1 2\n");
        CHECK(loadMesh(ok).ok());
        const std::pair<std::string, const char*> off_cases[] = {
            {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "a face needs 4 values, got 3"},
            {"OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "line 4: a vertex needs 3 values, got 2"},
            {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nthree 0 1 2\n", "'three' is not a number"},
            {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", "face size '-3'"},
            {"OFF\n3 1 0\n0 0 0\n1 0 0\n" + std::string(40, ' ') + "\n",
             "the data ends after 2 of 4"},
            // OpenMesh reads faces token after token: values after the corners (without
            // COFF) would be the next face's count; a 130-digit one hung it (a fuzzer
            // finding). Likewise a fourth count on line 2 is read as a coordinate.
            {"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 0" + std::string(130, '6') + " 1 0\n3 0 1 2\n",
             "line 6: values after the face's 0 corners"},
            {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n",
             "values after the face's 3 corners (the reader would take them for the next face"},
            {"OFF\n3 1 0 7\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
             "line 2 must hold the vertex, face and edge counts, no more"},
            {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", "corner '1.5' is not a whole number"},
            {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n5000000000 0 1 2\n",
             "face size '5000000000' is not a whole number below 2^32"},
            {"OFF\n3 1 0\n0 0x1p3 0\n1 0 0\n0 1 0\n3 0 1 2\n",
             "coordinate '0x1p3' is not a decimal number"},
            {"OFF\n3 1 0\n0 1e39 0\n1 0 0\n0 1 0\n3 0 1 2\n",
             "coordinate '1e39' is not a decimal number within a float's range"},
            {"NOFF\n3 1 0\n0 0 0\n1 0 0 0 1 0\n0 1 0 0 1 0\n3 0 1 2\n",
             "line 3: a vertex needs 6 values, got 3"},
        };
        for (const auto& [text, message] : off_cases) {
            const auto path = dir.write("data" + std::to_string(i++) + ".off", text);
            INFO(text);
            requireFileError(loadMesh(path), path, message);
        }
        const auto coff = dir.write("c.off",
                                    "COFF\n3 1 0\n0 0 0 255 0 0 255\n\n1 0 0 0 255 0 255\n"
                                    "0 1 0 0 0 255 255\n3 0 1 2 1 1 1\n");
        CHECK(loadMesh(coff).ok());
        // With normals, six coordinates; negative corners wrap around in the reader (no
        // failed read) and are dropped as invalid.
        const auto noff = dir.write("n.off",
                                    "NOFF\n3 2 0\n0 0 0 0 1 0\n1 0 0 0 1 0\n0 1 0 0 1 0 9\n"
                                    "3 0 1 2\n3 0 -1 2\n");
        CHECK(loadMesh(noff).ok());
    }
    SECTION("degenerate triangles dropped and counted") {
        const auto p = dir.write(
            "degen.obj", "v 0 0 0\nv 1 0 0\nv 0 0 -1\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 4 2\n");
        auto r = loadMesh(p);
        REQUIRE(r.ok());
        CHECK(r->report.degenerate_triangles >= 1);
        CHECK(r->mesh.triangleCount() == 1);
        CHECK(r->report.repaired());
        const auto q = dir.write("alldegen.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
        requireFileError(loadMesh(q), q, "no valid triangles");
    }
    SECTION("non-manifold edge noted, faces kept") {
        // Three triangles sharing the edge (0,0,0)-(1,0,0).
        const auto p = dir.write(
            "fan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
        auto r = loadMesh(p);
        REQUIRE(r.ok());
        CHECK(r->report.nonmanifold_edges == 1);
        CHECK(r->mesh.triangleCount() == 3);  // OpenMesh duplicates vertices to add them
        CHECK(r->report.repairsText().find("non-manifold") != std::string::npos);
    }
    SECTION("invalid vertex indices: faces dropped and counted, or an error if none is left") {
        const auto p =
            dir.write("oor.obj", "v 0 0 0\nv 1 0 0\nv 0 0 -1\nf 1 2 3\nf 1 2 99\nf 0 1 2\n");
        auto r = loadMesh(p);
        REQUIRE(r.ok());
        CHECK(r->mesh.triangleCount() == 1);
        CHECK(r->report.faces_dropped == 2);
        CHECK(r->report.repairsText().find("2 faces dropped") != std::string::npos);
        const auto q = dir.write("oor.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
        requireFileError(loadMesh(q), q, "none of its 1 faces");
        const auto b = dir.write(
            "oor.ply", binaryPly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 1, 1000000}}));
        auto rb = loadMesh(b);
        REQUIRE(rb.ok());
        CHECK(rb->report.faces_dropped == 1);
    }
    SECTION("UTF-16 text, with and without byte-order mark") {
        const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        std::string le = "\xFF\xFE", be = "\xFE\xFF", bare;
        for (char c : text) {
            le += c;
            le += '\0';
            be += '\0';
            be += c;
            bare += c;
            bare += '\0';
        }
        for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"le.obj", le},
                                          {"be.off", be},
                                          {"bare.obj", bare},
                                          {"le.ply", le},
                                          {"le.stl", le}}) {
            const auto p = dir.write(name, bytes);
            requireFileError(loadMesh(p), p, "UTF-16");
        }
    }
    SECTION("unknown extension") {
        const auto p = dir.write("mesh.xyz", "v 0 0 0\n");
        requireFileError(loadMesh(p), p, "unknown extension '.xyz'");
        const auto q = dir.write("noext", "v 0 0 0\n");
        requireFileError(loadMesh(q), q, "unknown extension");
    }
    SECTION("binary garbage in a text format") {
        const auto p = dir.write("garbage.obj", std::string("v 0 0 0\n\x01\x02\x00\x7f", 12));
        requireFileError(loadMesh(p), p, "binary byte");
    }
    SECTION("bad scale") {
        const auto p = dir.write("ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        MeshLoadSettings s;
        s.scale = 0.0f;
        requireFileError(loadMesh(p, s), p, "scale");
        s.scale = std::numeric_limits<float>::quiet_NaN();
        requireFileError(loadMesh(p, s), p, "scale");
    }
}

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
        const auto good = dir.write("good" + std::to_string(seed) + ".ply", ply.bytes);
        auto r = loadMesh(good);
        CAPTURE(r.ok() ? std::string() : r.error());
        REQUIRE(r.ok());
        CHECK(r->mesh.triangleCount() == ply.triangles);
        // A lying list count in a random face: negative (int only) or past the end.
        std::string bad = ply.bytes;
        const size_t at = ply.list_counts[rng.below(uint32_t(ply.list_counts.size()))];
        const bool big = bad.find("binary_big_endian") != std::string::npos;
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

TEST_CASE("loadMesh survives random bytes", "[world][mesh_io][property]") {
    TempDir dir;
    const char* exts[] = {".obj", ".off", ".ply", ".stl"};
    const char* heads[] = {
        "", "OFF\n",
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n",
        "solid x\nfacet normal 0 0 1\n", "v 1 2 3\nf 1 2 3\n"};
    for (uint64_t seed = 1; seed <= 60; ++seed) {
        Rng rng(seed);
        std::string bytes = heads[rng.below(5)];
        const uint32_t n = rng.below(400);
        for (uint32_t i = 0; i < n; ++i) bytes += char(rng.below(256));
        const std::string p = dir.write("fuzz" + std::to_string(seed) + exts[seed % 4], bytes);
        auto r = loadMesh(p);  // must neither crash nor hang
        if (r.ok()) {
            CHECK(r->mesh.triangleCount() > 0);
            for (const vec3& v : r->mesh.positions) CHECK(isFinite(v));
        } else {
            CHECK(r.error().rfind(p + ": ", 0) == 0);
            CHECK(r.error().find('\n') == std::string::npos);
        }
    }
}

TEST_CASE("saveMesh round trip through OBJ and PLY", "[world][mesh_io]") {
    TempDir dir;
    TerrainSettings s = defaultTerrainSettings(TerrainKind::kStairs);
    s.size_m = 8.0f;
    s.cells = 16;
    auto t = Terrain::generate(s);
    REQUIRE(t.ok());
    for (const char* ext : {".obj", ".ply"}) {
        SECTION(std::string("format ") + ext) {
            const std::string p = dir.file(std::string("stairs") + ext);
            REQUIRE(saveMesh(t->mesh(), p).ok());
            auto r = loadMesh(p);
            REQUIRE(r.ok());
            REQUIRE(r->mesh.triangleCount() == t->mesh().triangleCount());
            REQUIRE(r->mesh.vertexCount() == t->mesh().vertexCount());
            CHECK(r->report.bounds.min_ws == t->mesh().bounds().min_ws);
            CHECK(r->report.bounds.max_ws == t->mesh().bounds().max_ws);
            CHECK_FALSE(r->report.repaired());
        }
    }
    SECTION("refuses an unknown extension and an empty mesh, keeps an old file") {
        const std::string p = dir.write("keep.obj", "old");
        CHECK_FALSE(saveMesh(TriangleMesh{}, p).ok());
        CHECK_FALSE(saveMesh(t->mesh(), dir.file("x.stl")).ok());
        std::ifstream f(p);
        std::string contents((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        CHECK(contents == "old");
    }
}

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
            const auto clean = loadMesh(dir.write(prefixed("c", int64_t(seed)) + ".ply", ply.text()));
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
