// The demo's panel layout arithmetic (apps/demo/demo_layout.cpp), without a window:
// the default layout keeps every panel inside the viewport and apart from the others
// for every size from 1280 x 720 up, and stays so when re-anchored after a resize; a
// rectangle fitted inside a viewport is inside it.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

#include "demo_layout.h"
#include "tarsus/core/rng.h"

using namespace tarsus::demo;

namespace {

void requireApartAndInside(const std::array<PanelRect, kPanelCount>& r, float w, float h) {
    for (size_t i = 0; i < kPanelCount; ++i) {
        INFO(panelTitle(Panel(i)) << " at " << r[i].x << "," << r[i].y << " " << r[i].w << "x"
                                  << r[i].h << " in " << w << "x" << h);
        CHECK(inside(r[i], w, h));
        CHECK(r[i].w >= 200.0f);
        CHECK(r[i].h >= 50.0f);
        for (size_t j = i + 1; j < kPanelCount; ++j) {
            INFO("and " << panelTitle(Panel(j)));
            CHECK_FALSE(overlaps(r[i], r[j]));
        }
    }
}

}  // namespace

TEST_CASE("defaultLayout keeps every panel inside and apart", "[apps][demo][layout]") {
    SECTION("the sizes the issue names") {
        requireApartAndInside(defaultLayout(1280, 720), 1280, 720);
        requireApartAndInside(defaultLayout(1920, 1080), 1920, 1080);
    }
    SECTION("random sizes from 1280 x 720 to 4K") {
        tarsus::Rng rng(11);
        for (int k = 0; k < 500; ++k) {
            const float w = float(int(rng.uniform(1280.0f, 3840.0f)));
            const float h = float(int(rng.uniform(720.0f, 2160.0f)));
            requireApartAndInside(defaultLayout(w, h), w, h);
        }
    }
    SECTION("smaller windows: still inside") {
        tarsus::Rng rng(12);
        for (int k = 0; k < 200; ++k) {
            const float w = float(int(rng.uniform(300.0f, 1280.0f)));
            const float h = float(int(rng.uniform(200.0f, 720.0f)));
            for (const PanelRect& r : defaultLayout(w, h)) CHECK(inside(r, w, h));
        }
    }
}

TEST_CASE("reanchor follows a resize", "[apps][demo][layout]") {
    SECTION("growing from the default layout: inside, apart, same sizes, edges kept") {
        tarsus::Rng rng(21);
        for (int k = 0; k < 300; ++k) {
            const float w0 = float(int(rng.uniform(1280.0f, 2000.0f)));
            const float h0 = float(int(rng.uniform(720.0f, 1200.0f)));
            const float w1 = w0 + float(int(rng.uniform(0.0f, 1800.0f)));
            const float h1 = h0 + float(int(rng.uniform(0.0f, 1000.0f)));
            const auto before = defaultLayout(w0, h0);
            std::array<PanelRect, kPanelCount> after{};
            for (size_t i = 0; i < kPanelCount; ++i) {
                after[i] = reanchor(before[i], w0, h0, w1, h1);
                CHECK(after[i].w == before[i].w);
                CHECK(after[i].h == before[i].h);
                // A panel at the right edge stays at the right edge.
                if (w0 - before[i].right() < before[i].x)
                    CHECK(w1 - after[i].right() == Approx(w0 - before[i].right()).margin(0.01));
                else
                    CHECK(after[i].x == before[i].x);
            }
            requireApartAndInside(after, w1, h1);
        }
    }
    SECTION("shrinking: every panel inside the smaller window") {
        tarsus::Rng rng(22);
        for (int k = 0; k < 300; ++k) {
            const float w0 = float(int(rng.uniform(1280.0f, 3840.0f)));
            const float h0 = float(int(rng.uniform(720.0f, 2160.0f)));
            const float w1 = float(int(rng.uniform(320.0f, w0)));
            const float h1 = float(int(rng.uniform(240.0f, h0)));
            for (const PanelRect& r : defaultLayout(w0, h0))
                CHECK(inside(reanchor(r, w0, h0, w1, h1), w1, h1));
        }
    }
}

TEST_CASE("fitInside and the layout file's place", "[apps][demo][layout]") {
    SECTION("any rectangle, fitted, is inside and no larger") {
        tarsus::Rng rng(31);
        for (int k = 0; k < 1000; ++k) {
            const PanelRect r{rng.uniform(-3000.0f, 3000.0f), rng.uniform(-3000.0f, 3000.0f),
                              rng.uniform(0.0f, 3000.0f), rng.uniform(0.0f, 3000.0f)};
            const float w = rng.uniform(64.0f, 2000.0f), h = rng.uniform(64.0f, 2000.0f);
            const PanelRect f = fitInside(r, w, h);
            INFO(r.x << "," << r.y << " " << r.w << "x" << r.h << " in " << w << "x" << h);
            CHECK(inside(f, w, h));
            CHECK(f.w <= r.w);
            CHECK(f.h <= r.h);
            if (inside(r, w, h) && r.x >= kLayoutMargin && r.y >= kLayoutMargin &&
                r.right() <= w - kLayoutMargin && r.bottom() <= h - kLayoutMargin) {
                CHECK(f.x == r.x);
                CHECK(f.y == r.y);
            }
        }
    }
    SECTION("an explicit --layout wins; else the config folder") {
        CHECK(layoutFilePath("my.ini") == "my.ini");
        const char* xdg = std::getenv("XDG_CONFIG_HOME");
        const char* home = std::getenv("HOME");
        const std::string got = layoutFilePath("");
        if (xdg && *xdg)
            CHECK(got == std::string(xdg) + "/tarsus/demo-layout.ini");
        else if (home && *home)
            CHECK(got == std::string(home) + "/.config/tarsus/demo-layout.ini");
        else
            CHECK(got.empty());
    }
}
