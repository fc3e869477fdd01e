#include "tarsus/locomotion/metrics.h"

#include <catch2/catch.hpp>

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
