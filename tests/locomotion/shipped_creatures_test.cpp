// Every shipped creature (assets/creatures/*.json, loaded through tarsus::scene) walking
// toward a goal over several seeds on flat ground, a ramp at 80% of its slope limit,
// stairs, boulders and random rolling hills (Terrain::generate in an Embree World),
// checked against the quality bars: stance slide <= 0.1 mm on static ground,
// penetration <= 5 mm, IK error p99 <= 1 mm, no NaN, every leg steps, and progress
// toward the goal.
//
// Terrain features scale with the creature (a 2 mm mite does not climb 6 cm stairs):
// step rise 60% of the standing height, step run 1.2 leg spans, boulders 1.5 to 3
// standing heights across, hills one standing height high and 8 spans long. The goal is
// 12 leg spans away, or less for slow creatures (35% of what their top speed covers in
// the run).
//
// Cases that do not meet a bar yet are listed in kKnownIssues with the measured number
// and run only in the hidden test tagged [known-issue]; the rest must pass.
//
// TARSUS_SHIPPED_PLAUSIBILITY=1 also prints, per ground, a Markdown table of the
// plausibility metrics of each creature over its seeds (the worst maximum, the mean share).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tarsus/core/rng.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/scene/assets.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/world/terrain.h"
#include "tarsus/world/world.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {

constexpr float kDt = 1.0f / 60.0f;
constexpr float kSeconds = 10.0f;
// Seeds 1..N per creature and ground: 6 in ctest; TARSUS_SHIPPED_SEEDS=N runs a wider
// sweep (README, "Tests").
int seedCount() {
    static const int n = [] {
        const char* env = std::getenv("TARSUS_SHIPPED_SEEDS");
        const int v = env ? std::atoi(env) : 0;
        return v > 0 ? std::min(v, 1000) : 6;
    }();
    return n;
}

struct Shipped {
    std::string file;  // e.g. "spider"
    CreatureDesc creature;
    GaitDesc gait;
};

const std::string& assetsDir() {
    // TARSUS_ASSETS when set (as tarsus-sim reads it: an edited copy of the assets can be
    // swept with a built binary), else the source tree's.
    static const std::string dir = [] {
        const char* env = std::getenv("TARSUS_ASSETS");
        return env && *env ? std::string(env) : std::string(TARSUS_SOURCE_DIR) + "/assets";
    }();
    return dir;
}

// Every creature file in assets/creatures, sorted by name, with its default gait.
const std::vector<Shipped>& shipped() {
    static const std::vector<Shipped> all = [] {
        std::vector<std::string> files;
        for (const auto& e : std::filesystem::directory_iterator(assetsDir() + "/creatures"))
            if (e.path().extension() == ".json") files.push_back(e.path().string());
        std::sort(files.begin(), files.end());
        std::vector<Shipped> out;
        for (const std::string& f : files) {
            auto c = scene::loadCreature(f);
            INFO(f << ": " << (c.ok() ? std::string() : c.error()));
            REQUIRE(c.ok());
            auto g = scene::loadGaitRef(c->default_gait, assetsDir(), assetsDir());
            INFO(c->default_gait << ": " << (g.ok() ? std::string() : g.error()));
            REQUIRE(g.ok());
            out.push_back({std::filesystem::path(f).stem().string(), *c, *g});
        }
        return out;
    }();
    return all;
}

enum class Ground { kFlat, kRamp, kStairs, kBoulders, kHills };
const char* groundName(Ground g) {
    switch (g) {
        case Ground::kFlat: return "flat";
        case Ground::kRamp: return "ramp";
        case Ground::kStairs: return "stairs";
        case Ground::kBoulders: return "boulders";
        case Ground::kHills: return "hills";
    }
    return "?";
}

float goalDistance(const CreatureDesc& c) {
    return std::min(12.0f * legSpan(c), 0.35f * c.limits.max_speed_mps * kSeconds);
}

world::TerrainSettings terrainFor(Ground g, const CreatureDesc& c, uint64_t seed) {
    const float span = legSpan(c);
    const float h = c.body.standing_height_m;
    const float d = goalDistance(c);
    world::TerrainSettings s;
    s.seed = seed;
    s.size_m = 3.0f * d + 8.0f * span;
    s.cells = 8;
    switch (g) {
        case Ground::kFlat: s.kind = world::TerrainKind::kFlat; break;
        case Ground::kRamp: {
            // Up along +x from -d/4 to +d/4, at 80% of the slope limit.
            s.kind = world::TerrainKind::kRamp;
            s.ramp_slope_deg = 0.8f * glm::degrees(c.limits.max_slope_rad);
            s.ramp_height_m = std::tan(glm::radians(s.ramp_slope_deg)) * 0.5f * d;
            s.cells = 64;
            break;
        }
        case Ground::kStairs:
            s.kind = world::TerrainKind::kStairs;
            s.stair_rise_m = 0.6f * h;
            s.stair_run_m = 1.2f * span;
            s.stair_count = std::max(2, int(std::ceil(0.5f * d / s.stair_run_m)));
            s.cells = 64;
            break;
        case Ground::kBoulders: {
            s.kind = world::TerrainKind::kBoulders;
            s.boulder_radius_min_m = 1.5f * h;
            s.boulder_radius_max_m = 3.0f * h;
            const float r = s.boulder_radius_max_m;
            s.boulder_count = std::clamp(int(0.15f * s.size_m * s.size_m / (r * r)), 1, 400);
            s.cells = std::clamp(int(s.size_m / (0.3f * s.boulder_radius_min_m)), 8, 384);
            break;
        }
        case Ground::kHills:
            s.kind = world::TerrainKind::kHills;
            s.hills_amplitude_m = h;
            s.hills_wavelength_m = 8.0f * span;
            s.cells = std::clamp(int(s.size_m / (0.05f * s.hills_wavelength_m)), 8, 384);
            break;
    }
    return s;
}

struct Run {
    Metrics metrics;
    std::vector<uint64_t> touchdowns;
    float start_distance_m = 0.0f;
    float end_distance_m = 0.0f;
    bool finite = true;
};

Run walk(const Shipped& sc, Ground g, uint64_t seed) {
    const CreatureDesc& c = sc.creature;
    auto terrain = world::Terrain::generate(terrainFor(g, c, seed));
    INFO("terrain: " << (terrain.ok() ? std::string() : terrain.error()));
    REQUIRE(terrain.ok());
    world::World w;
    REQUIRE(w.setTerrain(terrain->mesh()).ok());
    w.commit();
    CrowdSettings cs;
    cs.seed = seed;
    Crowd crowd(w, cs);
    Rng rng(seed * 7919u + 13u);
    const float d = goalDistance(c);
    const float span = legSpan(c);
    // Start at -d/2 (off the ramp and stairs, which start at about -d/4), a little off
    // the x axis and facing about +x (crabs turn to walk sideways); the goal is d away
    // along +x.
    const float z = rng.uniform(-0.5f, 0.5f) * span;
    const vec3 start(-0.5f * d, terrain->heightAt(-0.5f * d, z), z);
    const vec3 goal(0.5f * d, terrain->heightAt(0.5f * d, z), z);
    const float heading = 0.5f * kPi + rng.uniform(-0.3f, 0.3f);
    auto id = crowd.spawn(c, sc.gait, SpawnDesc{start, heading, vec3(0, 1, 0)});
    INFO("spawn: " << (id.ok() ? std::string() : id.error()));
    REQUIRE(id.ok());
    crowd.setGoal(*id, goal);
    Run r;
    const size_t legs = crowd.pose(*id).leg_count;
    r.touchdowns.assign(legs, 0);
    std::vector<bool> swing(legs, false);
    auto planar = [](const vec3& a, const vec3& b) {
        return glm::length(vec2(a.x - b.x, a.z - b.z));
    };
    r.start_distance_m = planar(crowd.position(*id), goal);
    for (int f = 0; f < int(kSeconds / kDt); ++f) {
        crowd.step(kDt);
        const PoseView p = crowd.pose(*id);
        for (size_t i = 0; i < legs; ++i) {
            const LegPoseView l = p.leg(i);
            if (swing[i] && l.in_stance) ++r.touchdowns[i];
            swing[i] = !l.in_stance;
            for (const vec3& j : l.joints_ws) r.finite &= isFinite(j);
        }
    }
    r.end_distance_m = planar(crowd.position(*id), goal);
    r.metrics = crowd.metrics();
    return r;
}

bool printPlausibility() {
    static const bool on = std::getenv("TARSUS_SHIPPED_PLAUSIBILITY") != nullptr;
    return on;
}

// One creature's plausibility over the seeds of one ground.
struct Plausibility {
    int runs = 0;
    double beyond2 = 0, cone = 0, twist = 0, hinge = 0, contacts = 0, contact_mm = 0;
    double swaps = 0, swap_mm = 0, tilt_p99 = 0, accel = 0, jump = 0, few = 0, progress = 0;
    double stuck = 0, slide = 0, pen = 0, ik = 0;
    uint64_t over3g = 0, reached = 0, tasks = 0;

    void add(const Metrics& m) {
        ++runs;
        beyond2 += m.joint_limit_beyond_2deg_share;
        cone = std::max(cone, m.joint_limit_cone_deg_max);
        twist = std::max(twist, m.joint_limit_twist_deg_max);
        hinge = std::max(hinge, m.joint_limit_hinge_deg_max);
        contacts += m.leg_contact_share;
        contact_mm = std::max(contact_mm, m.leg_contact_depth_mm_max);
        swaps += m.foot_order_swap_share;
        swap_mm = std::max(swap_mm, m.foot_order_swap_mm_max);
        tilt_p99 = std::max(tilt_p99, m.tilt_rate_degps_p99);
        accel = std::max(accel, m.vertical_accel_g_max);
        over3g += m.vertical_accel_over_3g;
        jump = std::max(jump, m.height_jump_mm_max);
        few += m.few_planted_share;
        reached += m.goals_reached;
        tasks += m.goal_tasks;
        progress += m.progress_share;
        stuck += m.stuck_s;
        slide = std::max(slide, m.stance_slide_mm_max);
        pen = std::max(pen, m.penetration_mm_max);
        ik = std::max(ik, m.ik_error_mm_p99);
    }
    void print(const std::string& creature, Ground g) const {
        const double n = std::max(1, runs);
        std::printf(
            "| %s | %s | %d | %.1f%% | %.0f / %.0f / %.0f | %.1f%% | %.1f | %.1f%% | %.0f | %.0f | "
            "%.2f | %llu | %.1f | %.1f%% | %llu/%llu | %.0f%% | %.1f | %.3f | %.2f | %.3f |\n",
            creature.c_str(), groundName(g), runs, 100.0 * beyond2 / n, cone, twist, hinge,
            100.0 * contacts / n, contact_mm, 100.0 * swaps / n, swap_mm, tilt_p99, accel,
            static_cast<unsigned long long>(over3g), jump, 100.0 * few / n,
            static_cast<unsigned long long>(reached), static_cast<unsigned long long>(tasks),
            100.0 * progress / n, stuck / n, slide, pen, ik);
    }
};

void printPlausibilityHeader() {
    std::printf(
        "| creature | ground | seeds | limits >2 deg | max deg cone / twist / hinge | leg contacts "
        "| contact mm | foot swaps | swap mm | tilt p99 deg/s | accel max g | frames > 3 g | "
        "jump mm | < 3 planted | goals | progress | stuck s | slide mm | pen mm | ik p99 mm |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

void check(const Shipped& sc, Ground g, uint64_t seed, Plausibility* plausibility) {
    const Run r = walk(sc, g, seed);
    if (plausibility) plausibility->add(r.metrics);
    const Metrics& m = r.metrics;
    INFO(sc.file << " on " << groundName(g) << ", seed " << seed << ": slide max "
                 << m.stance_slide_mm_max << " mm, penetration " << m.penetration_mm_max
                 << " mm, ik p99 " << m.ik_error_mm_p99 << " mm (max " << m.ik_error_mm_max
                 << "), overextensions " << m.overextension_count << ", failures "
                 << m.footstep_failures << ", steps " << m.steps_taken << ", distance to goal "
                 << r.start_distance_m << " -> " << r.end_distance_m << " m");
    CHECK(m.stance_slide_mm_max <= 0.1);
    CHECK(m.penetration_mm_max <= 5.0);
    CHECK(m.ik_error_mm_p99 <= 1.0);
    CHECK(m.nan_count == 0);
    CHECK(r.finite);
    // A rung wins only where it ran, and `blocked` keeps another rung's pose.
    for (size_t k = 0; k < kRecoveryRungs; ++k) {
        INFO("rung " << recoveryRungName(RecoveryRung(k)) << ": ran " << m.recovery[k] << ", won "
                     << m.recovery_wins[k]);
        CHECK(m.recovery_wins[k] <= m.recovery[k]);
    }
    CHECK(m.recovery_wins[size_t(RecoveryRung::kBlocked)] == 0);
    CHECK(m.recovery_wins[size_t(RecoveryRung::kFirstOnTarget)] ==
          m.recovery[size_t(RecoveryRung::kFirstOnTarget)]);
    CHECK(*std::min_element(r.touchdowns.begin(), r.touchdowns.end()) >= 1);
    // At least half of the way in the time given (the goal needs at most 35% of the top
    // speed's distance).
    CHECK(r.end_distance_m <= 0.5f * r.start_distance_m);
}

// Cases that miss a bar today, with what they measured (release build). None at the
// moment: crab and beetle on boulders (seed 2, a hip under a boulder's flank: 7.4 and
// 6.0 mm) and crab on the ramp (seed 3, a held leg stretched straight: 0.38 mm slide)
// were fixed in stagePelvis.
struct KnownIssue {
    const char* creature;
    Ground ground;
    uint64_t seed;
    const char* measured;
};
const std::vector<KnownIssue> kKnownIssues = {};

const KnownIssue* knownIssue(const std::string& creature, Ground g, uint64_t seed) {
    for (const KnownIssue& k : kKnownIssues)
        if (creature == k.creature && g == k.ground && seed == k.seed) return &k;
    return nullptr;
}

void runGround(Ground g, bool known) {
    if (printPlausibility()) printPlausibilityHeader();
    for (const Shipped& sc : shipped()) {
        Plausibility p;
        for (uint64_t seed = 1; seed <= uint64_t(seedCount()); ++seed) {
            const KnownIssue* k = knownIssue(sc.file, g, seed);
            if ((k != nullptr) != known) continue;
            if (k)
                WARN(sc.file << " on " << groundName(g) << ", seed " << seed << ": "
                             << k->measured);
            check(sc, g, seed, &p);
        }
        if (printPlausibility() && p.runs > 0) p.print(sc.file, g);
    }
}

}  // namespace

TEST_CASE("Shipped creatures load and are all tested", "[locomotion][shipped]") {
    REQUIRE(shipped().size() >= 8);
    for (const char* name :
         {"spider", "ant", "beetle", "crab", "centipede", "harvestman", "robot5", "mite"}) {
        INFO(name);
        CHECK(std::any_of(shipped().begin(), shipped().end(),
                          [&](const Shipped& s) { return s.file == name; }));
    }
}

TEST_CASE("Shipped creatures walk on flat ground", "[locomotion][shipped]") {
    runGround(Ground::kFlat, false);
}
TEST_CASE("Shipped creatures walk up a ramp", "[locomotion][shipped]") {
    runGround(Ground::kRamp, false);
}
TEST_CASE("Shipped creatures climb stairs", "[locomotion][shipped]") {
    runGround(Ground::kStairs, false);
}
TEST_CASE("Shipped creatures cross boulders", "[locomotion][shipped]") {
    runGround(Ground::kBoulders, false);
}
TEST_CASE("Shipped creatures walk over rolling hills", "[locomotion][shipped]") {
    runGround(Ground::kHills, false);
}

// Run with: tarsus-locomotion-tests "[known-issue]"
TEST_CASE("Shipped creatures: known issues", "[.][known-issue]") {
    for (Ground g :
         {Ground::kFlat, Ground::kRamp, Ground::kStairs, Ground::kBoulders, Ground::kHills})
        runGround(g, true);
}
