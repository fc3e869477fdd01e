// Crowd separation: creatures of different species, the centipede among them, on paths
// that cross (every creature of a ring walking to the point opposite, all through the
// centre at once), meet head-on on one line, or converge on one spot, over many seeds.
// Their bodies never overlap (the crowd's own plausibility metric: two creatures' body
// ellipsoids), every goal is reached, no creature is lost, and the quality bars hold.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "shipped.h"
#include "tarsus/core/rng.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/locomotion/gait.h"
#include "tarsus/world/analytic_ground.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {

constexpr float kDt = 1.0f / 60.0f;

struct Species {
    std::string name;
    CreatureDesc creature;
    GaitDesc gait;
};

// Shipped creatures of about one size (the mite is a thousandth of the others and walks
// a few millimetres a second; it has a scene of its own to cross).
const std::vector<Species>& species() {
    static const std::vector<Species> all = [] {
        std::vector<Species> out;
        for (const char* name : {"spider", "ant", "beetle", "crab", "centipede", "harvestman"}) {
            const test::Shipped sh = test::loadShipped(name);
            out.push_back({name, sh.creature, sh.gait});
        }
        return out;
    }();
    return all;
}

const Species& byName(const std::string& name) {
    for (const Species& s : species())
        if (s.name == name) return s;
    FAIL("no species " << name);
    return species().front();
}

struct Walker {
    const Species* species;
    vec3 start, goal;
};

struct Outcome {
    Metrics metrics;
    size_t lost = 0;     // creatures the crowd no longer holds
    size_t arrived = 0;  // creatures within twice their arrive radius of their goal at the end
};

// Walks every creature to its goal; the run lasts until each could have covered its
// path twice and a half at top speed, plus time to turn and start.
Outcome run(const std::vector<Walker>& walkers, uint64_t seed) {
    const world::AnalyticGround ground = world::AnalyticGround::plane();
    CrowdSettings s;
    s.seed = seed;
    Crowd crowd(ground, s);
    std::vector<CreatureId> ids;
    float seconds = 0.0f;
    for (const Walker& w : walkers) {
        const vec3 d = w.goal - w.start;
        const float pd = std::atan2(w.species->creature.limits.preferred_direction_bs.x,
                                    w.species->creature.limits.preferred_direction_bs.z);
        auto id = crowd.spawn(w.species->creature, w.species->gait,
                              SpawnDesc{w.start, std::atan2(d.x, d.z) - pd, vec3(0, 1, 0)});
        REQUIRE(id.ok());
        crowd.setGoal(*id, w.goal);
        ids.push_back(*id);
        seconds =
            std::max(seconds, 2.5f * glm::length(d) / w.species->creature.limits.max_speed_mps);
    }
    seconds += 4.0f;
    for (int f = 0; f < int(seconds / kDt); ++f) crowd.step(kDt);
    Outcome o;
    o.metrics = crowd.metrics();
    for (size_t k = 0; k < ids.size(); ++k) {
        if (!crowd.contains(ids[k])) {
            ++o.lost;
            continue;
        }
        const vec3 p = crowd.position(ids[k]);
        const float left = glm::length(vec2(p.x - walkers[k].goal.x, p.z - walkers[k].goal.z));
        const float arrive = std::max(std::min(0.02f, 2.0f * legSpan(walkers[k].species->creature)),
                                      0.25f * legSpan(walkers[k].species->creature));
        if (left <= 2.0f * arrive) ++o.arrived;
    }
    return o;
}

std::string names(const std::vector<Walker>& walkers) {
    std::string s;
    for (const Walker& w : walkers) s += (s.empty() ? "" : ", ") + w.species->name;
    return s;
}

void checkOutcome(const std::vector<Walker>& walkers, const Outcome& o) {
    const Metrics& m = o.metrics;
    INFO(names(walkers) << ": body overlaps " << m.body_overlap_pair_frames << " pair-frames, "
                        << m.body_overlap_depth_mm_max << " mm deep; joints inside "
                        << m.joint_inside_pair_frames << " pair-frames; feet close "
                        << m.feet_contact_pair_frames << "; goals " << m.goals_reached << "/"
                        << m.goal_tasks << ", arrived " << o.arrived << "/" << walkers.size()
                        << ", lost " << o.lost << "; slide " << m.stance_slide_mm_max
                        << " mm, penetration " << m.penetration_mm_max << " mm, ik p99 "
                        << m.ik_error_mm_p99 << " mm");
    CHECK(m.body_overlap_pair_frames == 0);
    CHECK(o.lost == 0);
    CHECK(m.goals_reached == m.goal_tasks);
    CHECK(m.goal_tasks == walkers.size());
    CHECK(m.stance_slide_mm_max <= 0.1);
    CHECK(m.penetration_mm_max <= 5.0);
    CHECK(m.ik_error_mm_p99 <= 1.0);
    CHECK(m.nan_count == 0);
}

}  // namespace

TEST_CASE("Crowd separation: a ring of mixed species crossing its centre never overlaps",
          "[locomotion][crowd][separation]") {
    // Three to five creatures on a circle, each walking to the point opposite: every
    // path crosses every other at the centre at about the same time.
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        Rng rng(seed * 104729u + 7u);
        const int n = 3 + int(rng.uniform() * 3.0f);
        const float radius = rng.uniform(0.9f, 1.3f);
        const float turn = rng.uniform(0.0f, 2.0f * kPi);
        std::vector<Walker> walkers;
        for (int k = 0; k < n; ++k) {
            // The centipede in every ring; the others drawn at random.
            const Species& s =
                k == 0 ? byName("centipede")
                       : species()[std::min(species().size() - 1,
                                            size_t(rng.uniform() * float(species().size())))];
            const float a = turn + 2.0f * kPi * (float(k) + rng.uniform(-0.15f, 0.15f)) / float(n);
            const vec3 dir(std::cos(a), 0.0f, std::sin(a));
            walkers.push_back({&s, dir * radius, -dir * radius});
        }
        INFO("seed " << seed);
        checkOutcome(walkers, run(walkers, seed));
    }
}

TEST_CASE("Crowd separation: creatures meeting head-on pass each other",
          "[locomotion][crowd][separation]") {
    // Two creatures on one line toward each other's start (no lateral offset at all, or a
    // little), the centipede against each species.
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        Rng rng(seed * 7919u + 3u);
        const Species& other = species()[size_t(seed) % species().size()];
        const float half = rng.uniform(0.8f, 1.2f);
        const float off = seed % 2 == 0 ? 0.0f : rng.uniform(-0.03f, 0.03f);
        const float a = rng.uniform(0.0f, 2.0f * kPi);
        const vec3 dir(std::cos(a), 0.0f, std::sin(a)), side(-dir.z, 0.0f, dir.x);
        std::vector<Walker> walkers = {
            {&byName("centipede"), -dir * half, dir * half},
            {&other, dir * half + side * off, -dir * half + side * off},
        };
        INFO("seed " << seed);
        checkOutcome(walkers, run(walkers, seed));
    }
}

TEST_CASE("Crowd separation: a group converging on one spot never overlaps",
          "[locomotion][crowd][separation]") {
    // Four or five creatures on an arc, each sent to its own place on a small circle on
    // the far side (its goal a third of a metre from the centre): they close in on each
    // other all the way.
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        Rng rng(seed * 6007u + 11u);
        const int n = 4 + int(rng.uniform() * 2.0f);
        const float turn = rng.uniform(0.0f, 2.0f * kPi);
        const vec3 centre(std::cos(turn), 0.0f, std::sin(turn));
        std::vector<Walker> walkers;
        for (int k = 0; k < n; ++k) {
            const Species& s =
                k == 0 ? byName("centipede")
                       : species()[std::min(species().size() - 1,
                                            size_t(rng.uniform() * float(species().size())))];
            const float a = turn + kPi + 0.9f * (float(k) - 0.5f * float(n - 1)) / float(n);
            const float g = turn + 2.0f * kPi * float(k) / float(n);
            const vec3 from = vec3(std::cos(a), 0.0f, std::sin(a)) * 1.2f;
            const vec3 to = centre * 0.6f + vec3(std::cos(g), 0.0f, std::sin(g)) * 0.33f;
            walkers.push_back({&s, from, to});
        }
        INFO("seed " << seed);
        checkOutcome(walkers, run(walkers, seed));
    }
}
