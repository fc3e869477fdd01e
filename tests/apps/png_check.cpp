// tarsus-png-check: checks a screenshot for the app smoke tests. Exits 0 when every
// requested property holds, 1 otherwise, printing what was found.
//   tarsus-png-check FILE [--size WxH] [--nonuniform] [--color RRGGBB --tolerance T --min-pixels N]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <set>

#include "tarsus/render/screenshot.h"

int main(int argc, char** argv) {
    CLI::App cli{"check a PNG screenshot"};
    std::string path, size, color;
    bool nonuniform = false;
    int tolerance = 40, min_pixels = 1;
    cli.add_option("file", path)->required();
    cli.add_option("--size", size, "expected WxH");
    cli.add_flag("--nonuniform", nonuniform, "at least 50 distinct colours");
    cli.add_option("--color", color, "a colour (RRGGBB hex) that must be present");
    cli.add_option("--tolerance", tolerance, "per-channel tolerance for --color");
    cli.add_option("--min-pixels", min_pixels, "pixels of --color needed");
    CLI11_PARSE(cli, argc, argv);
    auto img = tarsus::render::loadPng(path);
    if (!img) {
        std::fprintf(stderr, "png-check: %s\n", img.error().c_str());
        return 1;
    }
    bool ok = true;
    std::printf("png-check: %s is %dx%d\n", path.c_str(), img->width, img->height);
    if (!size.empty()) {
        int w = 0, h = 0;
        if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2 || w != img->width ||
            h != img->height) {
            std::printf("png-check: FAIL size %dx%d, expected %s\n", img->width, img->height,
                        size.c_str());
            ok = false;
        }
    }
    if (nonuniform) {
        std::set<uint32_t> colours;
        for (size_t i = 0; i + 2 < img->rgb.size() && colours.size() < 1000; i += 3)
            colours.insert(uint32_t(img->rgb[i]) << 16 | uint32_t(img->rgb[i + 1]) << 8 |
                           img->rgb[i + 2]);
        std::printf("png-check: %zu distinct colours (capped at 1000)\n", colours.size());
        if (colours.size() < 50) ok = false;
    }
    if (!color.empty()) {
        unsigned rgb = 0;
        if (std::sscanf(color.c_str(), "%6x", &rgb) != 1) {
            std::fprintf(stderr, "png-check: --color %s: expected RRGGBB\n", color.c_str());
            return 2;
        }
        const int r = int(rgb >> 16) & 255, g = int(rgb >> 8) & 255, b = int(rgb) & 255;
        int n = 0;
        for (size_t i = 0; i + 2 < img->rgb.size(); i += 3)
            n += std::abs(img->rgb[i] - r) <= tolerance &&
                 std::abs(img->rgb[i + 1] - g) <= tolerance &&
                 std::abs(img->rgb[i + 2] - b) <= tolerance;
        std::printf("png-check: %d pixels near #%s (need %d)\n", n, color.c_str(), min_pixels);
        if (n < min_pixels) ok = false;
    }
    std::printf("png-check: %s\n", ok ? "ok" : "FAIL");
    return ok ? 0 : 1;
}
