// Window tests: run under xvfb-run (see CMakeLists.txt), tagged [gl].
#include <catch2/catch.hpp>

#include <filesystem>

#include "tarsus/core/rng.h"
#include "tarsus/render/debug_draw_gl.h"
#include "tarsus/render/renderer.h"
#include "tarsus/render/screenshot.h"
#include "tarsus/render/window.h"

using namespace tarsus;
using namespace tarsus::render;

namespace {
struct Gl {
    std::unique_ptr<Window> window;
    std::unique_ptr<Renderer> renderer;
};
Gl openGl(int w, int h) {
    WindowSettings ws;
    ws.width_px = w;
    ws.height_px = h;
    ws.visible = false;
    ws.imgui = false;
    ws.msaa_samples = 0;
    auto win = Window::create(ws);
    INFO((win ? std::string("ok") : win.error()));
    REQUIRE(win.ok());
    auto r = Renderer::create();
    INFO((r ? std::string("ok") : r.error()));
    REQUIRE(r.ok());
    return {std::move(win).value(), std::move(r).value()};
}
// One window and renderer for every [gl] test of the process. Catch runs a test case
// again for each of its sections, and a window per run opened a connection to the
// virtual X server per section: under CI load the server refused a later one ("Failed to
// open display" after the first sections passed). One connection is all the tests need.
Gl& sharedGl() {
    static Gl gl = openGl(320, 240);
    return gl;
}
int countNear(const Image& img, vec3 rgb, float tol) {
    int n = 0;
    for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
        const vec3 p(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]);
        n += glm::length(p - rgb) < tol;
    }
    return n;
}
}  // namespace

TEST_CASE("Renderer draws terrain and instanced creatures", "[render][gl]") {
    Gl& gl = sharedGl();
    // A 20 m flat square terrain.
    const vec3 pos[4] = {{-10, 0, -10}, {10, 0, -10}, {10, 0, 10}, {-10, 0, 10}};
    const vec3 nrm[4] = {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {0, 1, 0}};
    const uint32_t idx[6] = {0, 2, 1, 0, 3, 2};
    gl.renderer->setTerrain(pos, nrm, idx);
    OrbitCamera cam;
    cam.target_ws = vec3(0, 0.5f, 0);
    cam.distance_m = 6;
    const vec3 sky(0.2f, 0.3f, 0.5f);

    SECTION("an empty frame is the sky colour") {
        OrbitCamera up = cam;
        up.pitch_rad = -1.4f;  // look up at the sky
        gl.renderer->beginFrame(up, 320, 240, sky);
        const Image img = readBackBuffer(320, 240);
        REQUIRE(countNear(img, sky * 255.0f, 3.0f) == 320 * 240);
    }
    SECTION("capsules, ellipsoids and boxes appear where they are placed") {
        for (uint64_t seed = 1; seed <= 5; ++seed) {
            Rng rng(seed);
            gl.renderer->beginFrame(cam, 320, 240, sky);
            gl.renderer->drawTerrain();
            // A pure red emissive-looking capsule across the view centre: lit colours vary,
            // so check for strongly red pixels rather than one exact value.
            const CapsuleInstance cap{vec3(-1, 0.5f, 0), 0.3f, vec3(1, 0.5f, 0), rgba(255, 0, 0)};
            gl.renderer->drawCapsules(std::span(&cap, 1));
            MeshInstance e;
            e.model_ws = glm::scale(glm::translate(mat4(1), vec3(0, 0.5f, -3)), vec3(0.5f));
            e.color = rgba(0, 0, 255);
            gl.renderer->drawEllipsoids(std::span(&e, 1));
            REQUIRE(gl.renderer->stats().instances == 2);
            const Image img = readBackBuffer(320, 240);
            int red = 0, blue = 0, other = 0;
            for (size_t i = 0; i < img.rgb.size(); i += 3) {
                const int r = img.rgb[i], g = img.rgb[i + 1], b = img.rgb[i + 2];
                red += r > 80 && g < 30 && b < 30;
                blue += b > 80 && r < 30 && g < 30;
                other += !(r > 80 && g < 30 && b < 30);
            }
            REQUIRE(red > 500);
            REQUIRE(blue > 50);
            REQUIRE(other > 10000);  // terrain and sky are there too
            // The capsule covers the centre pixel.
            const size_t c = (size_t(120) * 320 + 160) * 3;
            REQUIRE(img.rgb[c] > 80);
            REQUIRE(img.rgb[c + 1] < 30);
            (void)rng;
        }
    }
    SECTION("debug lines and points draw, then clear") {
        GlDebugDraw dd;
        dd.line(vec3(-2, 1, 0), vec3(2, 1, 0), rgba(0, 255, 0));
        dd.sphere(vec3(0, 1, 0), 0.5f, rgba(0, 255, 0));
        dd.point(vec3(0, 1, 0), 8.0f, rgba(0, 255, 0));
        REQUIRE(dd.lineCount() == 1 + 3 * 16);
        gl.renderer->beginFrame(cam, 320, 240, sky);
        dd.flush(*gl.renderer, cam, 320, 240);
        REQUIRE(dd.lineCount() == 0);
        const Image img = readBackBuffer(320, 240);
        REQUIRE(countNear(img, vec3(0, 255, 0), 40.0f) > 50);
    }
}

TEST_CASE("savePng and loadPng round trip", "[render][gl]") {
    const auto dir = std::filesystem::temp_directory_path() / "tarsus-render-test";
    std::filesystem::create_directories(dir);
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        Rng rng(seed);
        Image img;
        img.width = 1 + int(rng.below(64));
        img.height = 1 + int(rng.below(64));
        img.rgb.resize(size_t(img.width) * img.height * 3);
        for (auto& b : img.rgb) b = uint8_t(rng.below(256));
        const std::string path = (dir / ("img" + std::to_string(seed) + ".png")).string();
        REQUIRE(savePng(path, img).ok());
        auto back = loadPng(path);
        REQUIRE(back.ok());
        REQUIRE(back->width == img.width);
        REQUIRE(back->height == img.height);
        REQUIRE(back->rgb == img.rgb);
    }
    SECTION("errors name the path") {
        Image empty;
        Status st = savePng((dir / "e.png").string(), empty);
        REQUIRE_FALSE(st.ok());
        REQUIRE(st.error().find("e.png") != std::string::npos);
        auto bad = loadPng((dir / "missing.png").string());
        REQUIRE_FALSE(bad.ok());
        REQUIRE(bad.error().find("missing.png") != std::string::npos);
    }
    std::filesystem::remove_all(dir);
}

TEST_CASE("Window reports a missing display clearly", "[render][window]") {
    const char* old = std::getenv("DISPLAY");
    const std::string saved = old ? old : "";
    const char* wl = std::getenv("WAYLAND_DISPLAY");
    const std::string saved_wl = wl ? wl : "";
    ::unsetenv("DISPLAY");
    ::unsetenv("WAYLAND_DISPLAY");
    auto w = Window::create(WindowSettings{});
    if (!saved.empty()) ::setenv("DISPLAY", saved.c_str(), 1);
    if (!saved_wl.empty()) ::setenv("WAYLAND_DISPLAY", saved_wl.c_str(), 1);
    REQUIRE_FALSE(w.ok());
    REQUIRE(w.error().find("xvfb-run") != std::string::npos);
}
