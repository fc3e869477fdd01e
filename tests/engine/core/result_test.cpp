#include "tarsus/core/result.h"

#include <catch2/catch.hpp>

#include <memory>

using namespace tarsus;

namespace {
Result<int> parsePositive(int x) {
    if (x <= 0) return Error{"x: must be > 0, got " + std::to_string(x)};
    return x;
}
}  // namespace

TEST_CASE("Result carries a value or a message", "[core][result]") {
    SECTION("value") {
        for (int x = 1; x < 50; ++x) {
            auto r = parsePositive(x);
            REQUIRE(r.ok());
            REQUIRE(*r == x);
        }
    }
    SECTION("error") {
        for (int x = -50; x <= 0; ++x) {
            auto r = parsePositive(x);
            REQUIRE_FALSE(r.ok());
            REQUIRE(r.error() == "x: must be > 0, got " + std::to_string(x));
        }
    }
    SECTION("move-only values") {
        Result<std::unique_ptr<int>> r(std::make_unique<int>(3));
        REQUIRE(r.ok());
        std::unique_ptr<int> p = std::move(r).value();
        REQUIRE(*p == 3);
    }
    SECTION("Status") {
        Status ok;
        REQUIRE(ok.ok());
        Status bad = Error{"f: bad"};
        REQUIRE_FALSE(bad.ok());
        REQUIRE(bad.error() == "f: bad");
    }
}
