#include "tarsus/locomotion/morphology.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>

#include "tarsus/core/rng.h"
#include "tarsus/locomotion/gait_desc.h"
#include "test_creatures.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {
bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}
}  // namespace

TEST_CASE("validateCreature accepts the test creatures", "[locomotion][morphology]") {
    for (const CreatureDesc& c : test::allCreatures()) {
        INFO(c.name);
        const Status s = validateCreature(c);
        CHECK(s.ok());
    }
}

TEST_CASE("validateCreature names the bad field", "[locomotion][morphology]") {
    CreatureDesc c = test::spider();
    SECTION("negative segment length") {
        c.legs[3].segments[1].length_m = -2.0f;
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[3].segments[1].length_m: must be > 0, got -2"));
    }
    SECTION("NaN segment radius") {
        c.legs[0].segments[0].radius_m = std::numeric_limits<float>::quiet_NaN();
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[0].segments[0].radius_m"));
    }
    SECTION("too few segments") {
        c.legs[2].segments.resize(1);
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[2].segments: must hold 2 to 6 segments, got 1"));
    }
    SECTION("too many segments") {
        c.legs[2].segments.resize(7, c.legs[2].segments[1]);
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[2].segments"));
    }
    SECTION("duplicate leg names") {
        c.legs[1].name = c.legs[0].name;
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[1].name: must be unique"));
    }
    SECTION("no legs") {
        c.legs.clear();
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs: must hold at least one leg"));
    }
    SECTION("hinge axis not unit") {
        c.legs[4].segments[2].joint.axis_lf = vec3(0, 0, 2);
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[4].segments[2].joint.axis_lf: must be a unit vector"));
    }
    SECTION("hinge range inverted") {
        c.legs[4].segments[2].joint.min_rad = 1.0f;
        c.legs[4].segments[2].joint.max_rad = -1.0f;
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[4].segments[2].joint.min_rad: must be <= max_rad"));
    }
    SECTION("rest foot out of reach") {
        c.legs[5].rest_foot_bs = c.legs[5].hip_bs + vec3(1.0f, -0.1f, 0.0f);
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[5].rest_foot_bs: must be within 95% of the leg's reach"));
    }
    SECTION("body segment out of range") {
        c.legs[6].body_segment = 3;
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "legs[6].body_segment: must be < body.segment_count (1), got 3"));
    }
    SECTION("segmented body without spacing") {
        c.body.segment_count = 4;
        c.body.segment_spacing_m = 0.0f;
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "body.segment_spacing_m: must be > 0, got 0"));
    }
    SECTION("motion limits") {
        c.limits.max_speed_mps = 0.0f;
        Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "limits.max_speed_mps: must be > 0, got 0"));
        c.limits.max_speed_mps = 1.0f;
        c.limits.max_slope_rad = 2.0f;
        s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "limits.max_slope_rad: must be in (0, pi/2]"));
        c.limits.max_slope_rad = 0.5f;
        c.limits.preferred_direction_bs = vec3(0, 1, 0);
        s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "limits.preferred_direction_bs"));
    }
    SECTION("no body parts") {
        c.body.parts.clear();
        const Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "body.parts: must hold at least one part"));
    }
    SECTION("standing height beyond the legs' reach") {
        float reach = 0.0f;
        for (const LegDesc& l : c.legs) reach = std::max(reach, legReach(l) - l.hip_bs.y);
        c.body.standing_height_m = 1e6f;
        Status s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "body.standing_height_m: 1e+06 is beyond the legs' reach"));
        CHECK(s.error().find('\n') == std::string::npos);
        c.body.standing_height_m = 1.01f * reach;
        s = validateCreature(c);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "body.standing_height_m"));
        // Within reach it is accepted (a crouched or a tall stance).
        c.body.standing_height_m = 0.99f * reach;
        CHECK(validateCreature(c).ok());
    }
}

TEST_CASE("mirrorLeg reflects across x = 0", "[locomotion][morphology]") {
    Rng rng(7);
    for (int seed = 0; seed < 12; ++seed) {
        LegDesc l = test::makeLeg("R1", Side::kRight, 0,
                                  vec3(rng.uniform(0.01f, 0.1f), 0.0f, rng.uniform(-0.1f, 0.1f)),
                                  rng.uniform(-1.0f, 1.0f), {0.03f, 0.08f, 0.07f}, 0.05f);
        const LegDesc m = mirrorLeg(l, "L1");
        CHECK(m.name == "L1");
        CHECK(m.side == Side::kLeft);
        CHECK(m.hip_bs.x == -l.hip_bs.x);
        CHECK(m.hip_bs.z == l.hip_bs.z);
        CHECK(m.rest_foot_bs.x == -l.rest_foot_bs.x);
        CHECK(m.rest_foot_bs.y == l.rest_foot_bs.y);
        CHECK(legReach(m) == legReach(l));
        const LegDesc back = mirrorLeg(m, "R1");
        CHECK(back.side == Side::kRight);
        CHECK(back.hip_bs == l.hip_bs);
    }
}

TEST_CASE("legReach sums the segments", "[locomotion][morphology]") {
    const LegDesc l =
        test::makeLeg("R1", Side::kRight, 0, vec3(0.05f, 0, 0), 0.0f, {0.1f, 0.2f, 0.3f}, 0.1f);
    CHECK(legReach(l) == Approx(0.6f));
}

TEST_CASE("gaitPatternName and parseGaitPattern round-trip", "[locomotion][gait]") {
    for (GaitPattern p : {GaitPattern::kTripod, GaitPattern::kTetrapod, GaitPattern::kRipple,
                          GaitPattern::kWave, GaitPattern::kMetachronal, GaitPattern::kExplicit}) {
        GaitPattern q = GaitPattern::kExplicit;
        REQUIRE(parseGaitPattern(gaitPatternName(p), &q));
        CHECK(q == p);
    }
    GaitPattern q = GaitPattern::kWave;
    CHECK_FALSE(parseGaitPattern("gallop", &q));
    CHECK(q == GaitPattern::kWave);
}

TEST_CASE("validateGait names the bad field", "[locomotion][gait]") {
    GaitDesc g;
    SECTION("defaults are valid") { CHECK(validateGait(g, 8).ok()); }
    SECTION("duty factor out of (0, 1)") {
        g.duty_factor_slow = 1.5f;
        const Status s = validateGait(g);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "duty_factor_slow: must be in (0, 1), got 1.5"));
        g.duty_factor_slow = 0.6f;
        g.duty_factor_fast = 0.0f;
        const Status s2 = validateGait(g);
        REQUIRE_FALSE(s2.ok());
        CHECK(contains(s2.error(), "duty_factor_fast: must be in (0, 1), got 0"));
    }
    SECTION("duty factor rising with speed") {
        g.duty_factor_slow = 0.5f;
        g.duty_factor_fast = 0.7f;
        const Status s = validateGait(g);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "duty_factor_fast: must be <= duty_factor_slow"));
    }
    SECTION("tempo range inverted") {
        g.tempo_min_hz = 5.0f;
        g.tempo_max_hz = 2.0f;
        const Status s = validateGait(g);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "tempo_min_hz: must be <= tempo_max_hz"));
    }
    SECTION("stride and spacing") {
        g.stride_scale = 0.0f;
        Status s = validateGait(g);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "stride_scale: must be in (0, 4], got 0"));
        g.stride_scale = 1.0f;
        g.feet_spacing_scale = 3.0f;
        s = validateGait(g);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "feet_spacing_scale"));
    }
    SECTION("explicit offsets") {
        g.pattern = GaitPattern::kExplicit;
        Status s = validateGait(g, 6);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "phase_offsets: an explicit gait needs one offset per leg"));
        g.phase_offsets = {0.0f, 0.5f, 0.0f};
        s = validateGait(g, 6);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "phase_offsets: must hold one offset per leg (6), got 3"));
        g.phase_offsets = {0.0f, 0.5f, 0.0f, 0.5f, 1.0f, 0.5f};
        s = validateGait(g, 6);
        REQUIRE_FALSE(s.ok());
        CHECK(contains(s.error(), "phase_offsets[4]: must be in [0, 1), got 1"));
        g.phase_offsets[4] = 0.0f;
        CHECK(validateGait(g, 6).ok());
    }
}
