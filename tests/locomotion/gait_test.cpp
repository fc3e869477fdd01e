#include "tarsus/locomotion/gait.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tarsus/core/rng.h"
#include "test_creatures.h"

using namespace tarsus;
using namespace tarsus::loco;

namespace {
std::vector<float> offsets(GaitPattern p, const CreatureDesc& c) {
    std::vector<float> o(c.legs.size());
    gaitPhaseOffsets(p, c.legs, {}, o);
    return o;
}
float circularDistance(float a, float b) {
    const float d = std::abs(wrap01(a - b));
    return std::min(d, 1.0f - d);
}
size_t index(const CreatureDesc& c, const std::string& name) {
    for (size_t i = 0; i < c.legs.size(); ++i)
        if (c.legs[i].name == name) return i;
    FAIL("no leg " << name);
    return 0;
}
}  // namespace

TEST_CASE("gaitPhaseOffsets tripod", "[locomotion][gait]") {
    SECTION("6 legs: L1 R2 L3 against R1 L2 R3") {
        const CreatureDesc c = test::insect();
        const std::vector<float> o = offsets(GaitPattern::kTripod, c);
        const float a = o[index(c, "L1")];
        CHECK(o[index(c, "R2")] == a);
        CHECK(o[index(c, "L3")] == a);
        const float b = o[index(c, "R1")];
        CHECK(o[index(c, "L2")] == b);
        CHECK(o[index(c, "R3")] == b);
        CHECK(circularDistance(a, b) == Approx(0.5f));
    }
    SECTION("8 legs: neighbours and pairs alternate") {
        const CreatureDesc c = test::spider();
        const std::vector<float> o = offsets(GaitPattern::kTripod, c);
        for (int k = 1; k <= 4; ++k) {
            const size_t l = index(c, test::legName("L", k)), r = index(c, test::legName("R", k));
            CHECK(circularDistance(o[l], o[r]) == Approx(0.5f));
            if (k < 4)
                CHECK(circularDistance(o[l], o[index(c, test::legName("L", k + 1))]) ==
                      Approx(0.5f));
        }
    }
}

TEST_CASE("gaitPhaseOffsets for any leg count", "[locomotion][gait]") {
    Rng rng(11);
    for (int seed = 0; seed < 16; ++seed) {
        CreatureDesc c;
        const int pairs = 1 + int(rng.below(20));
        test::addPairs(c, pairs, 0.03f, {0.03f, 0.07f, 0.07f}, 0.05f);
        for (GaitPattern p : {GaitPattern::kTripod, GaitPattern::kTetrapod, GaitPattern::kRipple,
                              GaitPattern::kWave, GaitPattern::kMetachronal}) {
            const std::vector<float> o = offsets(p, c);
            for (float v : o) {
                CHECK(v >= 0.0f);
                CHECK(v < 1.0f);
            }
            if (p == GaitPattern::kWave) {
                // One leg at a time: all offsets distinct and evenly spread.
                std::vector<float> s = o;
                std::sort(s.begin(), s.end());
                for (size_t i = 1; i < s.size(); ++i)
                    CHECK(s[i] - s[i - 1] == Approx(1.0f / float(s.size())).margin(1e-5));
            }
            if (p == GaitPattern::kRipple || p == GaitPattern::kMetachronal) {
                // The two legs of a pair are half a cycle apart.
                for (int k = 1; k <= pairs; ++k)
                    CHECK(circularDistance(o[index(c, test::legName("L", k))],
                                           o[index(c, test::legName("R", k))]) ==
                          Approx(0.5f).margin(1e-5));
            }
        }
    }
}

TEST_CASE("gaitPhaseOffsets wave and ripple run back to front", "[locomotion][gait]") {
    const CreatureDesc c = test::insect();
    for (GaitPattern p : {GaitPattern::kWave, GaitPattern::kRipple}) {
        const std::vector<float> o = offsets(p, c);
        // Lift-off at phase = duty: a larger offset lifts earlier. From the rear leg, the
        // next one forward lifts a fraction of a cycle later.
        const float l3 = o[index(c, "L3")], l2 = o[index(c, "L2")], l1 = o[index(c, "L1")];
        const float lag32 = wrap01(l3 - l2), lag21 = wrap01(l2 - l1);
        CHECK(lag32 > 0.0f);
        CHECK(lag32 < 0.5f);
        CHECK(lag21 == Approx(lag32));
    }
}

TEST_CASE("gaitPhaseOffsets explicit", "[locomotion][gait]") {
    const CreatureDesc c = test::insect();
    const std::vector<float> in = {0.1f, 0.2f, 1.3f, -0.25f};
    std::vector<float> o(c.legs.size());
    gaitPhaseOffsets(GaitPattern::kExplicit, c.legs, in, o);
    CHECK(o[0] == Approx(0.1f));
    CHECK(o[2] == Approx(0.3f));
    CHECK(o[3] == Approx(0.75f));
    CHECK(o[5] == 0.0f);
}

TEST_CASE("gaitTempo and gaitDutyFactor", "[locomotion][gait]") {
    GaitDesc d;
    const GaitParams g = gaitParams(d, 0.2f);
    SECTION("tempo is speed over stride within range") {
        CHECK(gaitTempo(g, 0.0f) == g.tempo_min_hz);
        const float v = 0.5f * (g.tempo_min_hz + g.tempo_max_hz) * g.stride_m;
        CHECK(gaitTempo(g, v) == Approx(v / g.stride_m));
        CHECK(gaitTempo(g, 1e9f) == g.tempo_max_hz);
        CHECK(gaitTempo(g, std::nanf("")) == g.tempo_min_hz);
    }
    SECTION("duty factor falls with speed") {
        float prev = 2.0f;
        for (int i = 0; i <= 10; ++i) {
            const float beta = gaitDutyFactor(g, 0.05f * float(i), 0.5f);
            CHECK(beta <= prev);
            prev = beta;
        }
        CHECK(gaitDutyFactor(g, 0.0f, 0.5f) == Approx(d.duty_factor_slow));
        CHECK(gaitDutyFactor(g, 5.0f, 0.5f) == Approx(d.duty_factor_fast));
    }
    SECTION("extreme descriptions are clamped, never NaN") {
        GaitDesc bad;
        bad.duty_factor_slow = 1.5f;
        bad.duty_factor_fast = -1.0f;
        bad.tempo_min_hz = std::nanf("");
        bad.stride_scale = 100.0f;
        const GaitParams b = gaitParams(bad, 0.2f);
        CHECK(b.duty_slow < 1.0f);
        CHECK(b.duty_fast > 0.0f);
        CHECK(b.duty_fast <= b.duty_slow);
        CHECK(std::isfinite(b.tempo_min_hz));
        CHECK(b.stride_m <= 4.0f * 0.2f);
    }
}

TEST_CASE("blendPhase takes the short way round", "[locomotion][gait]") {
    CHECK(blendPhase(0.9f, 0.1f, 0.5f) == Approx(0.0f).margin(1e-6));
    CHECK(blendPhase(0.1f, 0.3f, 0.5f) == Approx(0.2f));
    CHECK(blendPhase(0.2f, 0.7f, 0.0f) == Approx(0.2f));
    CHECK(blendPhase(0.2f, 0.7f, 1.0f) == Approx(0.7f));
}

TEST_CASE("staticallySupported", "[locomotion][gait]") {
    const vec2 tri[3] = {vec2(-1, -1), vec2(1, -1), vec2(0, 1)};
    SECTION("inside and outside a triangle") {
        CHECK(staticallySupported(tri, vec2(0, 0), 0.0f));
        CHECK_FALSE(staticallySupported(tri, vec2(2, 0), 0.0f));
        CHECK_FALSE(staticallySupported(tri, vec2(0, 0), 0.5f));
    }
    SECTION("fewer than three or collinear feet never support") {
        CHECK_FALSE(staticallySupported(std::span<const vec2>(tri, 2), vec2(0, -1), 0.0f));
        const vec2 line[3] = {vec2(-1, 0), vec2(0, 0), vec2(1, 0)};
        CHECK_FALSE(staticallySupported(line, vec2(0, 0), 0.0f));
    }
    SECTION("order of feet does not matter") {
        Rng rng(3);
        for (int seed = 0; seed < 16; ++seed) {
            vec2 pts[6];
            for (vec2& p : pts) p = vec2(rng.uniform(-1, 1), rng.uniform(-1, 1));
            const vec2 com(rng.uniform(-1, 1), rng.uniform(-1, 1));
            const bool a = staticallySupported(pts, com, 0.0f);
            std::reverse(std::begin(pts), std::end(pts));
            CHECK(staticallySupported(pts, com, 0.0f) == a);
        }
    }
}
