#pragma once
// Helpers shared by the mesh loader tests (mesh_io_test.cpp, mesh_ply_test.cpp).

#include <catch2/catch.hpp>

#include <array>
#include <string>
#include <vector>

#include "tarsus/world/mesh_io.h"
#include "test_util.h"

namespace tarsus::world::test {

// A one-line error naming the file first.
inline void requireFileError(const Result<LoadedMesh>& r, const std::string& path,
                             const std::string& needle) {
    REQUIRE_FALSE(r.ok());
    INFO(r.error());
    CHECK(r.error().rfind(path + ": ", 0) == 0);
    CHECK(r.error().find('\n') == std::string::npos);
    CHECK(r.error().find(needle) != std::string::npos);
}

// A binary little-endian PLY of float vertices and triangles (uchar count, int indices).
inline std::string binaryPly(const std::vector<vec3>& v,
                             const std::vector<std::array<int32_t, 3>>& f) {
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

}  // namespace tarsus::world::test
