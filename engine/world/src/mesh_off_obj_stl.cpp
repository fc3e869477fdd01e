// OFF, OBJ and STL checks: the header pre-validation and the data walks.
//
// OpenMesh's text readers do not check their streams: a count on the wrong line, a word
// or a NaN where a number belongs, or a face corner they cannot parse made them reserve
// gigabytes, loop for ever, skip a vertex (shifting every later index) or abort (fuzzer
// findings, each named where it is refused). So each line the reader acts on is read
// here first, as it will read it. The front end (mesh_io.cpp) calls these.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>

#include "mesh_check.h"

namespace tarsus::world::detail {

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

namespace {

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

// An integer as `>> unsigned int` reads it whole: [-] digits, magnitude within 32 bits
// (a minus wraps around, as strtoul does, without failing the read).
bool unsignedIntToken(const std::string& t, bool allow_minus) {
    const std::optional<int64_t> v = decimalIntToken(t);
    return v && t[0] != '+' && (allow_minus || t[0] != '-') &&
           uint64_t(std::abs(*v)) <= std::numeric_limits<uint32_t>::max();
}

}  // namespace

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

}  // namespace tarsus::world::detail
