#include "tarsus/core/rng.h"

#include <catch2/catch.hpp>

#include "tarsus/core/hash.h"

using namespace tarsus;

TEST_CASE("Rng is deterministic and uniform", "[core][rng]") {
    SECTION("same seed, same sequence; other seed, other sequence") {
        for (uint64_t seed = 0; seed < 50; ++seed) {
            Rng a(seed), b(seed), c(seed + 1);
            int same_as_c = 0;
            for (int i = 0; i < 100; ++i) {
                const uint64_t x = a.nextU64();
                REQUIRE(x == b.nextU64());
                same_as_c += x == c.nextU64();
            }
            REQUIRE(same_as_c == 0);
        }
    }
    SECTION("uniform() in [0,1) with mean near 1/2 and below(n) in range") {
        for (uint64_t seed = 1; seed <= 20; ++seed) {
            Rng rng(seed);
            double sum = 0;
            const int n = 20000;
            int buckets[10] = {};
            for (int i = 0; i < n; ++i) {
                const float u = rng.uniform();
                REQUIRE(u >= 0.0f);
                REQUIRE(u < 1.0f);
                sum += u;
                const uint32_t k = rng.below(10);
                REQUIRE(k < 10);
                ++buckets[k];
            }
            REQUIRE(std::abs(sum / n - 0.5) < 0.02);
            for (int b : buckets) REQUIRE(std::abs(b - n / 10) < n / 50);
        }
    }
    SECTION("unitVector has unit length") {
        Rng rng(7);
        for (int i = 0; i < 1000; ++i) REQUIRE(std::abs(glm::length(rng.unitVector()) - 1) < 1e-5f);
    }
}

TEST_CASE("Hasher distinguishes inputs", "[core][hash]") {
    Hasher empty;
    REQUIRE(empty.hex().size() == 16);
    for (uint64_t seed = 1; seed <= 100; ++seed) {
        Rng rng(seed);
        const float x = rng.uniform();
        Hasher a, b, c;
        a.value(x);
        b.value(x);
        c.value(std::nextafter(x, 2.0f));  // one ulp apart
        REQUIRE(a.digest() == b.digest());
        REQUIRE(a.digest() != c.digest());
        REQUIRE(a.hex() != c.hex());
    }
}
