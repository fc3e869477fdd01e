// PLY checks: the header pre-validation and the walks of the text and binary data.
//
// OpenMesh's PLY reader trusts its input: a lying count, a word where a number belongs or
// a header line it reads as another keyword made it reserve gigabytes, loop for ever or
// crash (fuzzer findings, each named where it is refused). So the header is read here
// as the reader will read it, and the data is walked element by element, property by
// property, before the reader sees the file. The front end (mesh_io.cpp) calls these.

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>

#include "mesh_check.h"

namespace tarsus::world::detail {
namespace {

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

// The properties OpenMesh's PLY reader reads into floats, by name: coordinates, normals
// and texture coordinates (geometry), and colours.
bool plyGeometryName(const std::string& name) {
    constexpr std::string_view kNames = " x y z nx ny nz u v s t ";
    return kNames.find(" " + name + " ") != std::string_view::npos;
}
bool plyColourName(const std::string& name) {
    constexpr std::string_view kNames =
        " red green blue alpha diffuse_red diffuse_green diffuse_blue diffuse_alpha ";
    return kNames.find(" " + name + " ") != std::string_view::npos;
}

// 'NAME', shortened to 24 characters, for messages. Built by append: GCC 12 warns falsely
// (-Wrestrict) on `"'" + std::string&&` once it is inlined into the data walks.
std::string quotedName(const std::string& name) {
    std::string s(1, '\'');
    s.append(name, 0, 24);
    s += '\'';
    return s;
}

std::string unreadCountType(const std::string& t) {
    return "list count type '" + t.substr(0, 24) +
           "' is not supported (uchar, uint8, uint16 or int)";
}

}  // namespace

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
            // The header has one format; the data walk and the reader must read the same.
            if (!format.empty())
                return fileError(path, "malformed PLY header: line " + countText(line_number) +
                                           ": a second 'format' line");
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
            // OpenMesh keeps one vertex and one face element: a second one's data is read
            // with the first one's layout, and a face list size taken from a vertex's
            // coordinates asked for gigabytes (a fuzzer finding).
            for (const auto& e : info.ply)
                if ((name == "vertex" || name == "face") && e.name == name)
                    return fileError(path, "malformed PLY header: line " + countText(line_number) +
                                               ": a second '" + name + "' element");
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
            // OpenMesh's reader drops a face property declared before the vertex indices
            // from its layout but not from the data, and reads every face from the wrong
            // byte (a fuzzer finding: a list before them gave a count of gigabytes).
            const std::string& prop_name = list ? c : a;
            // Each property of an element has a name of its own: OpenMesh's reader finds
            // properties by name, and does not read two of one name as they are laid out.
            for (const HeaderInfo::PlyProperty& q : info.ply.back().props)
                if (q.name == prop_name)
                    return fileError(path, "malformed PLY header: line " + countText(line_number) +
                                               ": a second property " + quotedName(prop_name) +
                                               " in element " + quotedName(info.ply.back().name));
            const bool indices = prop_name == "vertex_indices" || prop_name == "vertex_index";
            if (current == &nf && !indices) {
                bool after_indices = false;
                for (const HeaderInfo::PlyProperty& q : info.ply.back().props)
                    after_indices |= q.name == "vertex_indices" || q.name == "vertex_index";
                if (!after_indices)
                    return fileError(path, "malformed PLY header: line " + countText(line_number) +
                                               ": face property " + quotedName(prop_name) +
                                               " before 'vertex_indices' (OpenMesh's reader "
                                               "would read every face from the wrong byte; "
                                               "declare vertex_indices first)");
            }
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
    info.ply_format = format;
    return checkCounts(path, nv, nf, min_bytes, size, s);
}

namespace {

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
    const bool as_float = type != "double" && type != "float64";
    const bool read_as_float = plyGeometryName(name) || plyColourName(name);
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

}  // namespace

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
        const std::string name = quotedName(e.name);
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

namespace {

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

// Why OpenMesh's binary reader would not convert a property it reads (empty if it
// would). It reads coordinates, normals and texture coordinates only from float or
// double, colours only from integers or float, and vertex indices only from integers;
// any other type it reports as an unsupported conversion and reads as 0, and then goes on
// from the wrong byte. (The text reader converts every type.)
std::string binaryPlyUnconverted(const std::string& element, const HeaderInfo::PlyProperty& p) {
    const bool floating = p.type.rfind("float", 0) == 0 || p.type == "double";
    const bool is_double = p.type == "double" || p.type == "float64";
    if (element == "vertex" && plyGeometryName(p.name) && !floating)
        return "type '" + p.type +
               "' (OpenMesh's binary reader reads coordinates, normals "
               "and texture coordinates only as float or double)";
    if ((element == "vertex" || element == "face") && plyColourName(p.name) && is_double)
        return "type '" + p.type +
               "' (OpenMesh's binary reader reads colours only as "
               "integers or float)";
    if (element == "face" && p.list && (p.name == "vertex_indices" || p.name == "vertex_index") &&
        floating)
        return "item type '" + p.type +
               "' (OpenMesh's binary reader reads vertex indices "
               "only as integers)";
    return {};
}

}  // namespace

// Walks the data of a binary PLY file element by element from `from`, as OpenMesh's
// reader will: its list count types are uchar, uint8, uint16 or int (it refuses others),
// and it trusts every list count it reads; a negative or huge one made it loop for ever.
// Every list must fit in what is left of the file. The reader reads only a face's
// vertex_indices as a list: it skips any other list as one value of the list's item type.
// Such a list is accepted only where the two readings take the same bytes (empty, its
// count as wide as one item); anything else would be read from the wrong byte on, so it is
// refused. The reader stops after the faces, and so does the walk.
Status scanBinaryPly(const std::string& path, uint64_t from, uint64_t size, bool big_endian,
                     const HeaderInfo& info) {
    ByteReader in(path, from, size);
    for (const HeaderInfo::PlyElement& e : info.ply) {
        const std::string name = quotedName(e.name);
        uint64_t row = 0;  // bytes of an item without lists
        bool lists = false;
        for (const HeaderInfo::PlyProperty& p : e.props) {
            const std::string problem = binaryPlyUnconverted(e.name, p);
            if (!problem.empty())
                return fileError(path, "binary PLY: element " + name + ", property " +
                                           quotedName(p.name) + ": " + problem);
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
            if (e.name == "face") break;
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
                const bool indices =
                    e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index");
                if (!indices) {
                    if (count != 0 || n != item)
                        return fileError(
                            path, "binary PLY: element " + name + " " + countText(k) + ": list " +
                                      quotedName(p.name) + " of " + std::to_string(count) +
                                      " items at byte " + countText(at) +
                                      " (OpenMesh's binary reader reads only a face's "
                                      "vertex_indices as a list; it would read the rest of the "
                                      "file from the wrong byte)");
                    continue;
                }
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
        if (e.name == "face") break;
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

}  // namespace tarsus::world::detail
