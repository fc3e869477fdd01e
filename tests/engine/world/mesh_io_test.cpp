#include "tarsus/world/mesh_io.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "mesh_test_util.h"
#include "tarsus/core/rng.h"
#include "tarsus/world/terrain.h"
#include "test_util.h"

using namespace tarsus;
using namespace tarsus::world;
using tarsus::world::test::binaryPly;
using tarsus::world::test::bytesOf;
using tarsus::world::test::requireFileError;
using tarsus::world::test::TempDir;

namespace {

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
        // OpenMesh reads a second vertex or face element with the first one's layout (a
        // binary file's face list size came from a vertex's bytes and asked for 2 GB: a
        // fuzzer finding), in either format.
        for (const char* format : {"ascii", "binary_little_endian"})
            for (const char* twice : {"vertex", "face"}) {
                const std::string second =
                    std::string("element ") + twice + " 1\n" +
                    (std::string(twice) == "vertex" ? "property float x\n"
                                                    : "property list uchar int vertex_indices\n");
                const auto t =
                    dir.write(std::string("twice-") + twice + "-" + format + ".ply",
                              std::string("ply\nformat ") + format +
                                  " 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 1\n"
                                  "property list uchar int vertex_indices\n" +
                                  second + "end_header\n");
                requireFileError(loadMesh(t), t,
                                 std::string("line 9: a second '") + twice + "' element");
            }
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
