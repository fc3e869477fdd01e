// The C API (capi/include/tarsus/c/tarsus.h) as a C program uses it: the calls are made
// from capi_calls.c, compiled as C; this driver checks what they report. A spider walks
// to a goal on terrains built from triangles over many seeds, against the quality bars
// of the C++ shipped-creature test (stance slide <= 0.1 mm, penetration <= 5 mm, IK error
// p99 <= 1 mm, no NaN, every leg steps, half the way in the time given); every kind of
// bad call returns its error code and a one-line message naming the field, and breaks
// nothing.

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "capi_calls.h"

namespace {

constexpr int kSeeds = 6;

void checkWalk(uint64_t seed, int hills) {
    capi_walk w;
    capi_walk_spider(seed, hills, &w);
    const tarsus_metrics& m = w.metrics;
    INFO((hills ? "hills" : "flat")
         << ", seed " << seed << ": " << w.error << " slide max " << m.stance_slide_mm_max
         << " mm, penetration " << m.penetration_mm_max << " mm, ik p99 " << m.ik_error_mm_p99
         << " mm, steps " << m.steps_taken << ", distance to goal " << w.start_distance_m << " -> "
         << w.end_distance_m << " m");
    REQUIRE(w.status == TARSUS_OK);
    CHECK(w.leg_count == 8);
    CHECK(m.stance_slide_mm_max <= 0.1);
    CHECK(m.penetration_mm_max <= 5.0);
    CHECK(m.ik_error_mm_p99 <= 1.0);
    CHECK(m.nan_count == 0);
    CHECK(w.finite == 1);
    CHECK(w.min_touchdowns >= 1);
    CHECK(w.end_distance_m <= 0.5f * w.start_distance_m);
}

}  // namespace

TEST_CASE("tarsus_crowd_step walks a spider to a goal", "[capi][walk]") {
    SECTION("flat ground from triangles, over seeds") {
        for (uint64_t seed = 1; seed <= kSeeds; ++seed) checkWalk(seed, 0);
    }
    SECTION("rolling hills from triangles, over seeds") {
        for (uint64_t seed = 1; seed <= kSeeds; ++seed) checkWalk(seed, 1);
    }
    SECTION("the same seed gives the same pose hash, different seeds different ones") {
        capi_walk a, b, c;
        capi_walk_spider(3, 1, &a);
        capi_walk_spider(3, 1, &b);
        capi_walk_spider(4, 1, &c);
        REQUIRE(a.status == TARSUS_OK);
        CHECK(a.pose_hash == b.pose_hash);
        CHECK(a.pose_hash != c.pose_hash);
    }
}

TEST_CASE("tarsus C API bad calls return an error and a message", "[capi][errors]") {
    std::vector<capi_bad_call> calls(128);
    int still_works = 0;
    const size_t n = capi_bad_calls(TARSUS_SOURCE_DIR "/tests/apps/data/bad_creature.json",
                                    calls.data(), calls.size(), &still_works);
    REQUIRE(n <= calls.size());
    REQUIRE(n >= 40);  // the setup worked and every call below it was made
    calls.resize(n);
    for (const char* group : {"null handle", "not finite", "bad file", "ids and sizes", "values"}) {
        DYNAMIC_SECTION(group) {
            int in_group = 0;
            for (const capi_bad_call& c : calls) {
                if (std::string(c.group) != group) continue;
                ++in_group;
                const std::string message = c.message;
                INFO(c.call << ": " << tarsus_status_name(c.got) << " \"" << message << "\"");
                CHECK(c.got == c.expected);
                // One line, "tarsus_FUNCTION: ...", naming what was wrong.
                CHECK(message.rfind("tarsus_", 0) == 0);
                CHECK(message.find('\n') == std::string::npos);
                if (c.must_mention) CHECK(message.find(c.must_mention) != std::string::npos);
            }
            CHECK(in_group >= 5);
        }
    }
    SECTION("the crowd still walks after all of them") { CHECK(still_works == 1); }
}

TEST_CASE("tarsus_world_add_obstacle, move_obstacle and update as raycasts see them",
          "[capi][obstacles]") {
    char failure[512] = "";
    SECTION("a box moved by hand and a sphere on a scripted path") {
        const int ok = capi_obstacles(failure, sizeof failure);
        INFO(failure);
        CHECK(ok == 1);
    }
}

TEST_CASE("tarsus C API struct_size and handle lifetimes", "[capi][abi]") {
    char failure[512] = "";
    SECTION("a longer struct (a newer header) gets its tail zeroed; a too short one an error") {
        const int ok = capi_struct_sizes(failure, sizeof failure);
        INFO(failure);
        CHECK(ok == 1);
    }
    SECTION("a crowd keeps its world after the world's handle is destroyed") {
        const int ok = capi_world_released_first(failure, sizeof failure);
        INFO(failure);
        CHECK(ok == 1);
    }
    SECTION("tarsus_version() is the header's version, the project's") {
        CHECK(capi_version_matches() == 1);
        CHECK(std::string(tarsus_version()) == TARSUS_VERSION_STRING);
    }
}
