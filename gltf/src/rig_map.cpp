// Rig maps: the JSON file (parseRigMap, rigMapToJson) and the name-pattern auto-map.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "rig_data.h"
#include "tarsus/core/atomic_file.h"
#include "tarsus/scene/json_file.h"

namespace tarsus::gltf {

namespace {

using scene::Json;

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool hasAny(const std::string& name, std::initializer_list<const char*> words) {
    const std::string l = lower(name);
    for (const char* w : words)
        if (l.find(w) != std::string::npos) return true;
    return false;
}

bool isTwist(const std::string& n) { return hasAny(n, {"twist", "roll", "helper"}); }
bool isNonLeg(const std::string& n) {
    return hasAny(n, {"head", "tail", "abdomen", "neck", "jaw", "antenna", "spinneret", "palp",
                      "mandible", "chelicer", "eye"});
}
bool isBodyName(const std::string& n) {
    return hasAny(n,
                  {"body", "pelvis", "hips", "root", "torso", "thorax", "spine", "chest", "trunk"});
}

struct Reader {
    const std::string& label;
    std::string error;

    bool fail(const std::string& path, const std::string& what) {
        if (error.empty()) error = label + ": " + path + ": " + what;
        return false;
    }
    bool keys(const Json& o, const std::string& path, std::initializer_list<const char*> known) {
        for (auto it = o.begin(); it != o.end(); ++it) {
            bool ok = false;
            for (const char* k : known) ok |= it.key() == k;
            if (!ok) {
                std::string list;
                for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
                return fail(path.empty() ? it.key() : path + "." + it.key(),
                            "unknown key (known: " + list + ")");
            }
        }
        return true;
    }
    bool string(const Json& o, const char* key, const std::string& path, std::string& out,
                bool required) {
        const auto it = o.find(key);
        if (it == o.end()) return required ? fail(path, "missing (a bone name)") : true;
        if (!it->is_string())
            return fail(path, "expected a string, got " + std::string(it->type_name()));
        out = it->get<std::string>();
        if (required && out.empty()) return fail(path, "must not be empty");
        return true;
    }
    bool number(const Json& o, const char* key, float lo, float hi, float& out) {
        const auto it = o.find(key);
        if (it == o.end()) return true;
        if (!it->is_number())
            return fail(key, "expected a number, got " + std::string(it->type_name()));
        const double v = it->get<double>();
        if (!std::isfinite(v) || v < lo || v > hi)
            return fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                 "], got " + it->dump());
        out = float(v);
        return true;
    }
    bool direction(const Json& o, const char* key, vec3& out) {
        const auto it = o.find(key);
        if (it == o.end()) return true;
        if (!it->is_array() || it->size() != 3)
            return fail(key, "expected [x, y, z], got " + it->dump().substr(0, 40));
        vec3 v;
        for (int i = 0; i < 3; ++i) {
            if (!(*it)[size_t(i)].is_number()) return fail(key, "expected numbers");
            v[i] = (*it)[size_t(i)].get<float>();
        }
        if (!isFinite(v) || !(glm::length(v) > 1e-6f))
            return fail(key, "must be a finite, non-zero vector");
        out = glm::normalize(v);
        return true;
    }
};

}  // namespace

Result<RigMap> parseRigMap(std::string_view text, const std::string& label) {
    Json j;
    try {
        j = Json::parse(text.begin(), text.end(), nullptr, true, false);
    } catch (const Json::parse_error& e) {
        return Error{label + ": not valid JSON (byte " + std::to_string(e.byte) + ")"};
    }
    if (!j.is_object()) return Error{label + ": expected a JSON object"};
    Reader r{label, {}};
    RigMap m;
    r.keys(j, "",
           {"name", "body", "legs", "up", "forward", "standing_height_m", "hinge_range_deg", "gait",
            "max_speed_mps"});
    r.string(j, "name", "name", m.name, false);
    r.string(j, "body", "body", m.body, true);
    r.string(j, "gait", "gait", m.gait, false);
    r.direction(j, "up", m.up);
    r.direction(j, "forward", m.forward);
    r.number(j, "standing_height_m", 0.0f, 1e4f, m.standing_height_m);
    r.number(j, "hinge_range_deg", 1.0f, 180.0f, m.hinge_range_deg);
    r.number(j, "max_speed_mps", 0.0f, 1e4f, m.max_speed_mps);
    if (r.error.empty() && glm::length(glm::cross(m.up, m.forward)) < 1e-3f)
        r.fail("forward", "must not be parallel to up");
    const auto legs = j.find("legs");
    if (r.error.empty() && (legs == j.end() || !legs->is_array() || legs->empty()))
        r.fail("legs", "expected a non-empty array of legs");
    for (size_t i = 0; r.error.empty() && i < legs->size(); ++i) {
        const std::string path = "legs[" + std::to_string(i) + "]";
        const Json& l = (*legs)[i];
        if (!l.is_object()) {
            r.fail(path, "expected an object with \"bones\"");
            break;
        }
        RigLegMap leg;
        r.keys(l, path, {"name", "bones", "foot"});
        r.string(l, "name", path + ".name", leg.name, false);
        r.string(l, "foot", path + ".foot", leg.foot, false);
        const auto bones = l.find("bones");
        if (bones == l.end() || !bones->is_array() || bones->size() < 2 || bones->size() > 6) {
            r.fail(path + ".bones", "expected an array of 2 to 6 bone names");
            break;
        }
        for (size_t k = 0; k < bones->size(); ++k) {
            const Json& b = (*bones)[k];
            if (!b.is_string() || b.get<std::string>().empty()) {
                r.fail(path + ".bones[" + std::to_string(k) + "]", "expected a bone name");
                break;
            }
            leg.bones.push_back(b.get<std::string>());
        }
        m.legs.push_back(std::move(leg));
    }
    if (!r.error.empty()) return Error{r.error};
    return m;
}

Result<RigMap> loadRigMap(const std::string& path) {
    auto text = readFile(path, scene::kMaxJsonFileBytes);
    if (!text.ok()) return Error{text.error()};
    return parseRigMap(*text, path);
}

std::string rigMapToJson(const RigMap& m) {
    Json j;
    if (!m.name.empty()) j["name"] = m.name;
    j["body"] = m.body;
    j["up"] = {m.up.x, m.up.y, m.up.z};
    j["forward"] = {m.forward.x, m.forward.y, m.forward.z};
    if (m.standing_height_m > 0.0f) j["standing_height_m"] = m.standing_height_m;
    j["hinge_range_deg"] = m.hinge_range_deg;
    if (!m.gait.empty()) j["gait"] = m.gait;
    if (m.max_speed_mps > 0.0f) j["max_speed_mps"] = m.max_speed_mps;
    Json legs = Json::array();
    for (const RigLegMap& l : m.legs) {
        Json o;
        if (!l.name.empty()) o["name"] = l.name;
        o["bones"] = l.bones;
        if (!l.foot.empty()) o["foot"] = l.foot;
        legs.push_back(o);
    }
    j["legs"] = legs;
    return scene::prettyJson(j);
}

Result<RigMap> autoMapRig(const Rig& rig, std::vector<std::string>* report) {
    const Rig::Data& d = rig.data();
    const size_t n = d.nodes.size();
    std::vector<std::vector<size_t>> children(n);
    for (size_t i = 0; i < n; ++i)
        if (d.nodes[i].parent >= 0) children[size_t(d.nodes[i].parent)].push_back(i);
    std::vector<uint8_t> skinned(n, 0);
    for (const auto& v : d.vertices) skinned[size_t(v.node)] = 1;
    auto say = [&](const std::string& line) {
        if (report) report->push_back("auto-map: " + line);
    };
    // The nearest non-twist joints below a node, looking through twist bones and
    // non-joint nodes.
    std::function<void(size_t, std::vector<size_t>&)> next = [&](size_t i,
                                                                 std::vector<size_t>& out) {
        for (size_t c : children[i]) {
            if (d.joint[c] && !isTwist(d.nodes[c].name))
                out.push_back(c);
            else
                next(c, out);
        }
    };
    struct Chain {
        std::vector<size_t> bones;
        int foot = -1;
        std::string why;  ///< empty: a leg
    };
    const vec3 up(0, 1, 0);
    auto chainFrom = [&](size_t start) {
        Chain c;
        size_t at = start;
        while (true) {
            c.bones.push_back(at);
            std::vector<size_t> nx;
            next(at, nx);
            if (nx.empty()) break;
            if (nx.size() > 1) {
                c.why = "branches at '" + d.nodes[at].name + "' (not a chain)";
                return c;
            }
            at = nx[0];
        }
        if (isNonLeg(d.nodes[start].name)) {
            c.why = "named like a body part that is not a leg";
            return c;
        }
        if (c.bones.size() >= 2 && !skinned[c.bones.back()] && children[c.bones.back()].empty()) {
            c.foot = int(c.bones.back());
            c.bones.pop_back();
        }
        if (c.bones.size() < 2 || c.bones.size() > 6) {
            c.why = std::to_string(c.bones.size()) + " bones (a leg has 2 to 6)";
            return c;
        }
        const vec3 tip =
            c.foot >= 0 ? rig.restPosition(size_t(c.foot)) : rig.restPosition(c.bones.back());
        if (!(glm::dot(tip - rig.restPosition(start), up) < 0.0f))
            c.why = "its end is not below its start";
        return c;
    };
    auto legsBelow = [&](size_t body, std::vector<Chain>& legs, std::vector<Chain>& skipped) {
        std::vector<size_t> starts;
        next(body, starts);
        for (size_t s : starts) {
            Chain c = chainFrom(s);
            (c.why.empty() ? legs : skipped).push_back(std::move(c));
        }
    };
    int body = -1;
    std::vector<Chain> legs, skipped;
    std::string body_why;
    for (size_t i = 0; i < n && body < 0; ++i) {
        if (!d.joint[i] || !isBodyName(d.nodes[i].name)) continue;
        std::vector<Chain> l, s;
        legsBelow(i, l, s);
        if (l.size() >= 2) {
            body = int(i);
            legs = std::move(l);
            skipped = std::move(s);
            body_why = "named like a body";
        }
    }
    if (body < 0)
        for (size_t i = 0; i < n; ++i) {
            if (!d.joint[i]) continue;
            std::vector<Chain> l, s;
            legsBelow(i, l, s);
            if (l.size() >= 2 && l.size() > legs.size()) {
                body = int(i);
                legs = std::move(l);
                skipped = std::move(s);
                body_why = "the joint most leg chains hang from";
            }
        }
    if (body < 0)
        return Error{rig.path() +
                     ": auto-map: no joint with two leg chains or more below it "
                     "(give a map with --rig-map)"};
    RigMap m;
    m.name = std::filesystem::path(rig.path()).stem().string();
    m.body = d.nodes[size_t(body)].name;
    say("body '" + m.body + "' (" + body_why + ", " + std::to_string(legs.size()) + " legs)");
    // The front: toward a head (or away from a tail) when the rig has one, else glTF's +z.
    const vec3 pb = rig.restPosition(size_t(body));
    vec3 fwd(0.0f, 0.0f, 1.0f);
    std::string fwd_why = "glTF's front, +z";
    for (const Chain& c : skipped) {
        const std::string& name = d.nodes[c.bones[0]].name;
        const bool head =
            hasAny(name, {"head", "neck", "jaw", "mandible", "chelicer", "antenna", "eye"});
        const bool tail = hasAny(name, {"tail", "abdomen", "spinneret"});
        const vec3 to = projectOnPlane(rig.restPosition(c.bones.back()) - pb, up);
        if (!(head || tail) || !(glm::length(to) > 1e-6f)) continue;
        fwd = glm::normalize(to) * (head ? 1.0f : -1.0f);
        fwd_why = std::string(head ? "toward '" : "away from '") + name + "'";
        break;
    }
    m.forward = fwd;
    const vec3 right_axis = glm::cross(up, fwd);
    char fbuf[96];
    std::snprintf(fbuf, sizeof fbuf, "front (%.3g, %.3g, %.3g): ", double(fwd.x), double(fwd.y),
                  double(fwd.z));
    say(fbuf + fwd_why);
    // Names: side from the hip, numbered from the front.
    std::vector<size_t> order(legs.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto hip = [&](size_t i) { return rig.restPosition(legs[i].bones[0]) - pb; };
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return glm::dot(hip(a), fwd) > glm::dot(hip(b), fwd);
    });
    int right = 0, left = 0, center = 0;
    for (size_t i : order) {
        const float x = glm::dot(hip(i), right_axis);
        RigLegMap l;
        l.name = x > 1e-6f    ? "R" + std::to_string(++right)
                 : x < -1e-6f ? "L" + std::to_string(++left)
                              : "C" + std::to_string(++center);
        std::string line = "leg " + l.name + ":";
        for (size_t b : legs[i].bones) {
            l.bones.push_back(d.nodes[b].name);
            line += (l.bones.size() == 1 ? " '" : " > '") + d.nodes[b].name + "'";
        }
        if (legs[i].foot >= 0) {
            l.foot = d.nodes[size_t(legs[i].foot)].name;
            line += ", foot '" + l.foot + "'";
        }
        say(line);
        m.legs.push_back(std::move(l));
    }
    for (const Chain& c : skipped) say("not a leg: '" + d.nodes[c.bones[0]].name + "': " + c.why);
    std::string twists;
    for (size_t i = 0; i < n; ++i)
        if (d.joint[i] && isTwist(d.nodes[i].name))
            twists += (twists.empty() ? "'" : ", '") + d.nodes[i].name + "'";
    if (!twists.empty()) say("twist bones, left to follow their parent: " + twists);
    return m;
}

}  // namespace tarsus::gltf
