// What the mesh file checks share: errors, counts and number tokens (mesh_check.h).

#include "mesh_check.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

namespace tarsus::world::detail {

std::string tooManyCorners(uint64_t n) {
    return "a face with " + std::to_string(n) + " corners (limit " +
           std::to_string(kMaxFaceCorners) + ": the reader compares every pair of them)";
}

Error fileError(const std::string& path, const std::string& problem) {
    return Error{path + ": " + problem};
}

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

bool decimalFloatToken(const std::string& t, double limit) {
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

std::optional<int64_t> decimalIntToken(std::string_view t) {
    const bool minus = !t.empty() && t[0] == '-';
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.remove_prefix(1);
    uint64_t v = 0;
    if (t.size() > 18 || !parseCount(std::string(t), v)) return std::nullopt;
    return minus ? -int64_t(v) : int64_t(v);
}

}  // namespace tarsus::world::detail
