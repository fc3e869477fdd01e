#include "tarsus/locomotion/metrics.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "tarsus/core/rng.h"

using namespace tarsus;
using namespace tarsus::loco;

TEST_CASE("MetricsAccumulator", "[locomotion][metrics]") {
    SECTION("p99 of the IK error, within a bin") {
        MetricsAccumulator acc;
        MetricsBlock b;
        for (int i = 0; i < 990; ++i) b.ikError(0.01);
        for (int i = 0; i < 10; ++i) b.ikError(5.0);
        acc.merge(b);
        const Metrics m = acc.snapshot();
        CHECK(m.ik_error_mm_p99 >= 0.01);
        CHECK(m.ik_error_mm_p99 < 0.0115);
        CHECK(m.ik_error_mm_max == Approx(5.0));
    }
    SECTION("merging blocks in any order gives the same metrics") {
        Rng rng(1);
        std::vector<MetricsBlock> blocks(6);
        for (MetricsBlock& b : blocks)
            for (int i = 0; i < 50; ++i) {
                b.stanceSlide(rng.uniform(0.0f, 0.1f));
                b.ikError(rng.uniform(0.0f, 2.0f));
                const float vertical = rng.uniform(0.0f, 3.0f);
                b.penetration(vertical * rng.uniform(0.0f, 1.0f), vertical);
                ++b.steps;
            }
        MetricsAccumulator a, c;
        for (const MetricsBlock& b : blocks) a.merge(b);
        for (size_t i = blocks.size(); i-- > 0;) c.merge(blocks[i]);
        const Metrics ma = a.snapshot(), mc = c.snapshot();
        CHECK(ma.stance_slide_mm_mean == mc.stance_slide_mm_mean);
        CHECK(ma.stance_slide_mm_max == mc.stance_slide_mm_max);
        CHECK(ma.ik_error_mm_p99 == mc.ik_error_mm_p99);
        CHECK(ma.penetration_mm_max == mc.penetration_mm_max);
        CHECK(ma.penetration_vertical_mm_max == mc.penetration_vertical_mm_max);
        CHECK(ma.penetration_mm_max <= ma.penetration_vertical_mm_max);
        CHECK(ma.penetration_vertical_mm_max > 2.5);
        CHECK(ma.steps_taken == 300);
        CHECK(ma.stance_slide_mm_mean > 0.0);
        CHECK(ma.stance_slide_mm_mean < ma.stance_slide_mm_max);
        a.reset();
        CHECK(a.snapshot().steps_taken == 0);
    }
}

TEST_CASE("MetricsBlock::binOf", "[locomotion][metrics]") {
    // The definition binOf's edge table must reproduce: 1 + floor(8 log2(nm)), clamped.
    auto reference = [](uint64_t nm) {
        if (nm < 1) return 0;
        const int b = 1 + int(std::floor(std::log2(double(nm)) * 8.0));
        return std::clamp(b, 0, MetricsBlock::kBins - 1);
    };
    SECTION("every value up to 2^17 nm") {
        for (uint64_t nm = 0; nm <= (1u << 17); ++nm)
            REQUIRE(MetricsBlock::binOf(nm) == reference(nm));
    }
    SECTION("around every bin's nominal edge and every power of two") {
        for (int b = 0; b < MetricsBlock::kBins + 8; ++b) {
            const uint64_t edge = uint64_t(std::exp2(double(b) / 8.0));
            for (uint64_t nm = edge > 4 ? edge - 4 : 0; nm <= edge + 4; ++nm)
                REQUIRE(MetricsBlock::binOf(nm) == reference(nm));
        }
        for (int e = 0; e < 64; ++e) {
            const uint64_t p = uint64_t(1) << e;
            for (uint64_t nm : {p - 1, p, p + 1}) REQUIRE(MetricsBlock::binOf(nm) == reference(nm));
        }
    }
    SECTION("random values of every magnitude, over many seeds") {
        for (uint64_t seed = 1; seed <= 20; ++seed) {
            Rng rng(seed);
            for (int i = 0; i < 20000; ++i) {
                const uint64_t nm = rng.nextU64() >> (i % 64);
                REQUIRE(MetricsBlock::binOf(nm) == reference(nm));
            }
        }
    }
}
