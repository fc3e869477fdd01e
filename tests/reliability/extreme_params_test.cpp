// The extreme-parameter catalogue: creature and gait files with one field at
// an extreme (zero, enormous, NaN written as a string, 1e999, a wrong type) go through
// scene::parseCreature / scene::parseGait. Each must either be refused with a one-line message
// naming the file and the field, or be accepted and then walk for two simulated seconds
// through loco::Crowd without producing a NaN (Metrics::nan_count == 0, every body
// transform and joint finite, the body near the ground it stands on).
//
// With TARSUS_CATALOGUE_OUT=FILE in the environment, the outcome of every case is
// appended to FILE as tab-separated "case, outcome, message" lines (docs/reliability.md
// quotes them).

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "tarsus/core/log.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/world/analytic_ground.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

namespace {

using namespace tarsus;
using Json = nlohmann::ordered_json;

std::string readText(const std::string& relative) {
    std::ifstream in(std::string(TARSUS_SOURCE_DIR) + "/" + relative, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// A value written into the file as raw text (1e999, NaN) replaces this placeholder.
constexpr const char* kRawMark = "@@raw@@";

enum class Ground { kPlane, kSmallWorld };

struct Case {
    std::string name;  // what is extreme, e.g. "gait stride_scale = 0"
    bool gait = true;  // the gait file is modified (else the creature file)
    std::function<void(Json&)> edit;
    std::string raw;    // when not empty: text that replaces kRawMark
    std::string field;  // what a refusal must name, e.g. "stride_scale"
    Ground ground = Ground::kPlane;
    std::string creature = "spider";
    /// Not empty: a known library problem, reported with this note; the case runs only
    /// in the hidden test "[known-issue]" (so that `make test` stays green until fixed).
    std::string known_issue = {};
};

// Multiplies every length of a creature (legs, body, speed) by `k`.
void scaleCreature(Json& c, float k) {
    auto scale3 = [k](Json& v) {
        for (auto& x : v) x = x.get<double>() * k;
    };
    c["body"]["standing_height"] = c["body"]["standing_height"].get<double>() * k;
    for (auto& p : c["body"]["parts"]) {
        scale3(p["center"]);
        scale3(p["radii"]);
    }
    c["limits"]["max_speed_mps"] = c["limits"]["max_speed_mps"].get<double>() * k;
    c["limits"]["max_accel_mps2"] = c["limits"]["max_accel_mps2"].get<double>() * k;
    for (auto& leg : c["legs"]) {
        scale3(leg["hip"]);
        scale3(leg["rest_foot"]);
        leg["foot_radius"] = leg["foot_radius"].get<double>() * k;
        for (auto& s : leg["segments"]) {
            s["length"] = s["length"].get<double>() * k;
            s["radius"] = s["radius"].get<double>() * k;
        }
    }
}

std::vector<Case> catalogue() {
    std::vector<Case> cases;
    auto gaitField = [&](const std::string& key, Json value, std::string field = {}) {
        cases.push_back({"gait " + key + " = " + value.dump(), true,
                         [key, value](Json& g) { g[key] = value; }, "",
                         field.empty() ? key : field});
    };
    auto gaitRaw = [&](const std::string& key, const std::string& raw) {
        cases.push_back(
            {"gait " + key + " = " + raw, true, [key](Json& g) { g[key] = kRawMark; }, raw, key});
    };
    // Stride, tempo and duty factor at and beyond their ends.
    gaitField("stride_scale", 0);
    gaitField("stride_scale", -1);
    gaitField("stride_scale", 1e-9);
    gaitField("stride_scale", 4);
    gaitField("stride_scale", 1e30);
    gaitField("tempo_min_hz", 0);
    gaitField("tempo_max_hz", 0, "tempo");
    gaitField("tempo_min_hz", 1e-9);
    gaitField("tempo_max_hz", 1e9);
    cases.push_back({"gait tempo 0..0", true,
                     [](Json& g) {
                         g["tempo_min_hz"] = 0;
                         g["tempo_max_hz"] = 0;
                     },
                     "", "tempo_m"});
    cases.push_back({"gait tempo 1e-6..1e-6 (almost frozen)", true,
                     [](Json& g) {
                         g["tempo_min_hz"] = 1e-6;
                         g["tempo_max_hz"] = 1e-6;
                     },
                     "", "tempo_m"});
    cases.push_back({"gait tempo 1e6..1e6", true,
                     [](Json& g) {
                         g["tempo_min_hz"] = 1e6;
                         g["tempo_max_hz"] = 1e6;
                     },
                     "", "tempo_m"});
    gaitField("duty_factor_slow", 0, "duty_factor");
    gaitField("duty_factor_slow", 1, "duty_factor");
    gaitField("duty_factor_fast", 0, "duty_factor_fast");
    gaitField("duty_factor_fast", 1, "duty_factor");
    cases.push_back({"gait duty factor 1e-6 slow and fast", true,
                     [](Json& g) {
                         g["duty_factor_slow"] = 1e-6;
                         g["duty_factor_fast"] = 1e-6;
                     },
                     "", "duty_factor"});
    cases.push_back({"gait duty factor 0.999999 slow and fast", true,
                     [](Json& g) {
                         g["duty_factor_slow"] = 0.999999;
                         g["duty_factor_fast"] = 0.999999;
                     },
                     "", "duty_factor"});
    gaitField("step_height_scale", 0);
    gaitField("step_height_scale", 2);
    gaitField("step_height_scale", 1e9);
    gaitField("feet_spacing_scale", 0);
    gaitField("feet_spacing_scale", 2);
    gaitField("feet_spacing_scale", 1e-9);
    gaitField("stand_speed_mps", 1e30);
    gaitField("stand_speed_mps", -1);
    // Non-numbers where numbers belong.
    gaitField("stride_scale", "NaN");
    gaitField("tempo_max_hz", "inf");
    gaitField("duty_factor_slow", nullptr);
    gaitField("duty_factor_fast", Json::array());
    gaitField("step_height_scale", true);
    gaitRaw("stride_scale", "1e999");
    gaitRaw("tempo_min_hz", "-1e999");
    gaitRaw("duty_factor_slow", "1e-999");
    gaitRaw("feet_spacing_scale", "3.5e38");
    cases.push_back({"gait explicit phase_offsets with 1 and NaN", true,
                     [](Json& g) {
                         g["pattern"] = "explicit";
                         g["phase_offsets"] = Json::array({0, 0.5, 1, "NaN", 0.25, 0.75, 0, 0.5});
                     },
                     "", "phase_offsets[3]"});
    cases.push_back({"gait explicit phase_offsets with 1", true,
                     [](Json& g) {
                         g["pattern"] = "explicit";
                         g["phase_offsets"] = Json::array({0, 0.5, 1, 0.5, 0.25, 0.75, 0, 0.5});
                     },
                     "", "phase_offsets[2]"});
    cases.push_back({"gait explicit, all legs in phase", true,
                     [](Json& g) {
                         g["pattern"] = "explicit";
                         g["phase_offsets"] = Json::array({0, 0, 0, 0, 0, 0, 0, 0});
                     },
                     "", "phase_offsets"});

    auto creatureEdit = [&](const std::string& name, std::function<void(Json&)> edit,
                            const std::string& field, Ground ground = Ground::kPlane,
                            std::string raw = {}) {
        cases.push_back(
            {"creature " + name, false, std::move(edit), std::move(raw), field, ground});
    };
    // Speed, acceleration and turn rate at their extremes.
    creatureEdit(
        "max_speed_mps = 0", [](Json& c) { c["limits"]["max_speed_mps"] = 0; },
        "limits.max_speed_mps");
    creatureEdit(
        "max_speed_mps = 1e30", [](Json& c) { c["limits"]["max_speed_mps"] = 1e30; },
        "limits.max_speed_mps");
    creatureEdit(
        "max_speed_mps = 1e30, max_accel_mps2 = 1e30",
        [](Json& c) {
            c["limits"]["max_speed_mps"] = 1e30;
            c["limits"]["max_accel_mps2"] = 1e30;
        },
        "limits.max_");
    creatureEdit(
        "max_speed_mps = 1e-30", [](Json& c) { c["limits"]["max_speed_mps"] = 1e-30; },
        "limits.max_speed_mps");
    creatureEdit(
        "max_turn_rate_degps = 1e30", [](Json& c) { c["limits"]["max_turn_rate_degps"] = 1e30; },
        "limits.max_turn_rate");
    creatureEdit(
        "max_slope_deg = 0", [](Json& c) { c["limits"]["max_slope_deg"] = 0; }, "limits.max_slope");
    creatureEdit(
        "max_slope_deg = 90", [](Json& c) { c["limits"]["max_slope_deg"] = 90; },
        "limits.max_slope");
    creatureEdit(
        "max_speed_mps = 1e999", [](Json& c) { c["limits"]["max_speed_mps"] = kRawMark; },
        "limits.max_speed_mps", Ground::kPlane, "1e999");
    creatureEdit(
        "max_speed_mps = \"NaN\"", [](Json& c) { c["limits"]["max_speed_mps"] = "NaN"; },
        "limits.max_speed_mps");
    // Segments: zero, negative, tiny, NaN.
    creatureEdit(
        "legs[0].segments[1].length = 0",
        [](Json& c) { c["legs"][0]["segments"][1]["length"] = 0; }, "legs[0].segments[1].length");
    creatureEdit(
        "legs[0].segments[1].length = -2",
        [](Json& c) { c["legs"][0]["segments"][1]["length"] = -2; }, "legs[0].segments[1].length");
    creatureEdit(
        "legs[0].segments[1].length = 1e-30",
        [](Json& c) { c["legs"][0]["segments"][1]["length"] = 1e-30; }, "legs[0]");
    creatureEdit(
        "legs[0].segments[1].length = 1e999",
        [](Json& c) { c["legs"][0]["segments"][1]["length"] = kRawMark; },
        "legs[0].segments[1].length", Ground::kPlane, "1e999");
    creatureEdit(
        "legs[0].segments[1].length = \"NaN\"",
        [](Json& c) { c["legs"][0]["segments"][1]["length"] = "NaN"; },
        "legs[0].segments[1].length");
    creatureEdit(
        "every segment 1e-30 long",
        [](Json& c) {
            for (auto& leg : c["legs"])
                for (auto& s : leg["segments"]) s["length"] = 1e-30;
        },
        "legs[0]");
    creatureEdit(
        "legs[0].segments[0].radius = 0",
        [](Json& c) { c["legs"][0]["segments"][0]["radius"] = 0; }, "legs[0].segments[0].radius");
    // One segment left: the rest foot is then out of reach, and the message says so.
    creatureEdit(
        "legs[0] with one segment",
        [](Json& c) {
            Json& segs = c["legs"][0]["segments"];
            segs = Json::array({segs[0]});
        },
        "legs[0]");
    creatureEdit(
        "legs[0] with 7 segments",
        [](Json& c) {
            Json& segs = c["legs"][0]["segments"];
            while (segs.size() < 7) segs.push_back(segs.back());
        },
        "legs[0].segments");
    creatureEdit(
        "legs[0] with no segment", [](Json& c) { c["legs"][0]["segments"] = Json::array(); },
        "legs[0].segments");
    creatureEdit(
        "rest_foot at the hip", [](Json& c) { c["legs"][0]["rest_foot"] = c["legs"][0]["hip"]; },
        "legs[0].rest_foot");
    creatureEdit(
        "bend_hint = [0, 0, 0]",
        [](Json& c) {
            c["legs"][0]["bend_hint"] = Json::array({0, 0, 0});
        },
        "legs[0].bend_hint");
    creatureEdit(
        "hinge min_deg = max_deg = 0 (locked knees)",
        [](Json& c) {
            for (auto& leg : c["legs"])
                for (auto& s : leg["segments"])
                    if (s["joint"]["kind"] == "hinge") {
                        s["joint"]["min_deg"] = 0;
                        s["joint"]["max_deg"] = 0;
                    }
        },
        "legs[0]");
    creatureEdit(
        "hinge min_deg > max_deg",
        [](Json& c) {
            c["legs"][0]["segments"][1]["joint"]["min_deg"] = 50;
            c["legs"][0]["segments"][1]["joint"]["max_deg"] = -50;
        },
        "legs[0].segments[1].joint");
    creatureEdit(
        "hinge range 1e30 degrees",
        [](Json& c) {
            c["legs"][0]["segments"][1]["joint"]["min_deg"] = -1e30;
            c["legs"][0]["segments"][1]["joint"]["max_deg"] = 1e30;
        },
        "legs[0].segments[1].joint");
    creatureEdit(
        "foot_radius = 1e6", [](Json& c) { c["legs"][0]["foot_radius"] = 1e6; },
        "legs[0].foot_radius");
    // The body.
    creatureEdit(
        "standing_height = 0", [](Json& c) { c["body"]["standing_height"] = 0; },
        "body.standing_height");
    creatureEdit(
        "standing_height = 1e6", [](Json& c) { c["body"]["standing_height"] = 1e6; },
        "body.standing_height");
    creatureEdit(
        "body radii = 0",
        [](Json& c) {
            c["body"]["parts"][0]["radii"] = Json::array({0, 0, 0});
        },
        "body.parts[0].radii");
    creatureEdit(
        "no legs", [](Json& c) { c["legs"] = Json::array(); }, "legs");
    creatureEdit(
        "a single leg",
        [](Json& c) {
            Json leg = c["legs"][0];
            leg.erase("mirror");
            c["legs"] = Json::array({leg});
        },
        "legs");
    // Legs longer than the world: a spider scaled up 1000 times (3-segment legs of
    // about 300 m) on a flat terrain 8 m across, and 10^5 times on an endless plane.
    creatureEdit(
        "scaled x1000 on an 8 m world", [](Json& c) { scaleCreature(c, 1000.0f); }, "legs",
        Ground::kSmallWorld);
    creatureEdit(
        "scaled x1e5 on a plane", [](Json& c) { scaleCreature(c, 1e5f); }, "legs");
    creatureEdit(
        "scaled x1e-5 (10 micrometre legs)", [](Json& c) { scaleCreature(c, 1e-5f); }, "legs");
    return cases;
}

bool finite3(const vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

struct Walk {
    std::string failure;  // empty when the walk produced no NaN
    double distance_m = 0.0;
};

// Two simulated seconds at 60 Hz toward a goal 3 leg spans ahead, then a check of every
// pose value.
Walk walk(const loco::CreatureDesc& creature, const loco::GaitDesc& gait, Ground kind,
          std::string* refusal) {
    std::unique_ptr<world::GroundQuery> ground;
    if (kind == Ground::kPlane) {
        ground = std::make_unique<world::AnalyticGround>(world::AnalyticGround::plane());
    } else {
        world::TerrainSettings ts = world::defaultTerrainSettings(world::TerrainKind::kFlat);
        ts.size_m = 8.0f;
        ts.cells = 8;
        auto terrain = world::Terrain::generate(ts);
        REQUIRE(terrain.ok());
        auto w = std::make_unique<world::World>();
        REQUIRE(w->setTerrain(terrain->mesh()).ok());
        w->commit();
        ground = std::move(w);
    }
    loco::Crowd crowd(*ground, loco::CrowdSettings{});
    auto id = crowd.spawn(creature, gait, {vec3(0.0f), 0.0f, vec3(0, 1, 0)});
    if (!id.ok()) {
        *refusal = id.error();
        return {};
    }
    float span = 0.0f;
    for (const loco::LegDesc& leg : creature.legs) span = std::max(span, loco::legReach(leg));
    crowd.setGoal(*id, vec3(0.0f, 0.0f, 3.0f * span));
    const vec3 start = crowd.position(*id);
    Walk result;
    for (int frame = 0; frame < 120; ++frame) crowd.step(1.0f / 60.0f);
    const loco::Metrics m = crowd.metrics();
    if (m.nan_count != 0) result.failure = "Metrics::nan_count = " + std::to_string(m.nan_count);
    const loco::PoseView pose = crowd.pose(*id);
    for (const loco::BodyTransform& b : pose.body)
        if (!finite3(b.position_ws)) result.failure += " non-finite body position;";
    for (size_t l = 0; l < pose.leg_count; ++l)
        for (const vec3& j : pose.leg(l).joints_ws)
            if (!finite3(j)) {
                result.failure += " non-finite joint in leg " + std::to_string(l) + ";";
                break;
            }
    const vec3 end = crowd.position(*id);
    if (!finite3(end)) result.failure += " non-finite pelvis position;";
    // The body stays within a few leg spans of the ground it stands on.
    if (finite3(end) && std::abs(end.y - start.y) > 4.0f * span + 0.01f)
        result.failure += " pelvis height moved by " + std::to_string(end.y - start.y) + " m;";
    result.distance_m = double(glm::length(end - start));
    return result;
}

void record(const std::string& name, const std::string& outcome, const std::string& detail) {
    const char* out = std::getenv("TARSUS_CATALOGUE_OUT");
    if (!out || !*out) return;
    std::ofstream f(out, std::ios::app);
    f << name << '\t' << outcome << '\t' << detail << '\n';
}

// Parses the case's file and either checks the refusal or walks the creature.
void runCase(const Case& c, const std::string& gait_text, const std::string& creature_text,
             const loco::GaitDesc& base_gait, const loco::CreatureDesc& base_creature) {
    Json doc = Json::parse(c.gait ? gait_text : creature_text);
    c.edit(doc);
    std::string text = doc.dump(2);
    if (!c.raw.empty()) {
        const std::string mark = std::string("\"") + kRawMark + "\"";
        const size_t at = text.find(mark);
        REQUIRE(at != std::string::npos);
        text.replace(at, mark.size(), c.raw);
    }
    const std::string label = c.gait ? "extreme/gait.json" : "extreme/creature.json";
    std::string refusal;
    std::optional<loco::GaitDesc> gait;
    std::optional<loco::CreatureDesc> creature;
    if (c.gait) {
        auto g = scene::parseGait(text, label);
        if (g.ok())
            gait = *g;
        else
            refusal = g.error();
        creature = base_creature;
    } else {
        auto cr = scene::parseCreature(text, label);
        if (cr.ok())
            creature = *cr;
        else
            refusal = cr.error();
        gait = base_gait;
    }
    INFO(c.name << "\n" << text);
    if (!refusal.empty()) {
        // Refused by the loader: one line, the file, then the field.
        INFO("refusal: " << refusal);
        CHECK(refusal.rfind(label + ": ", 0) == 0);
        CHECK(refusal.find(c.field) != std::string::npos);
        CHECK(refusal.find('\n') == std::string::npos);
        record(c.name, "refused by the loader", refusal);
        return;
    }
    REQUIRE(creature.has_value());
    REQUIRE(gait.has_value());
    const Walk w = walk(*creature, *gait, c.ground, &refusal);
    if (!refusal.empty()) {
        // Refused by Crowd::spawn (validateCreature/validateGait): names the field.
        INFO("spawn refusal: " << refusal);
        CHECK(refusal.find(c.field) != std::string::npos);
        CHECK(refusal.find('\n') == std::string::npos);
        record(c.name, "refused by Crowd::spawn", refusal);
        return;
    }
    INFO("walk: " << w.failure);
    CHECK(w.failure.empty());
    char buf[96];
    std::snprintf(buf, sizeof buf, "walked %.3g m in 2 s", w.distance_m);
    record(c.name, w.failure.empty() ? "accepted, no NaN" : "accepted, FAILED",
           w.failure.empty() ? buf : w.failure);
}

struct Files {
    std::string gait_text = readText("assets/gaits/tripod.json");
    std::string creature_text = readText("assets/creatures/spider.json");
};

}  // namespace

TEST_CASE("scene::parse* then loco::Crowd at extreme parameters", "[reliability][extreme]") {
    setLogLevel(LogLevel::kError);
    const Files f;
    const auto base_gait = scene::parseGait(f.gait_text, "tripod.json");
    const auto base_creature = scene::parseCreature(f.creature_text, "spider.json");
    REQUIRE(base_gait.ok());
    REQUIRE(base_creature.ok());
    for (const Case& c : catalogue()) {
        if (!c.known_issue.empty()) continue;
        SECTION(c.name) { runCase(c, f.gait_text, f.creature_text, *base_gait, *base_creature); }
    }
}

// Known library problems found by the catalogue, with their reproducer: run with
//   tarsus-reliability-tests "[known-issue]"
// They fail today; once fixed, their note goes and they join the test above.
TEST_CASE("extreme parameters: known issues", "[.][known-issue]") {
    setLogLevel(LogLevel::kError);
    const Files f;
    const auto base_gait = scene::parseGait(f.gait_text, "tripod.json");
    const auto base_creature = scene::parseCreature(f.creature_text, "spider.json");
    REQUIRE(base_gait.ok());
    REQUIRE(base_creature.ok());
    for (const Case& c : catalogue()) {
        if (c.known_issue.empty()) continue;
        SECTION(c.name) {
            INFO("known issue: " << c.known_issue);
            runCase(c, f.gait_text, f.creature_text, *base_gait, *base_creature);
        }
    }
}
