// tarsus-demo: spawn spiders and insects on a terrain, drive them and tune their
// gaits live. With --frames N it runs N frames and exits (for tests and `make demo`
// without a display), writing the last one with --screenshot.
#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <thread>

#include "demo_app.h"

int main(int argc, char** argv) {
    using tarsus::demo::DemoOptions;
    DemoOptions o;
    CLI::App cli{"tarsus-demo: procedural locomotion of many-legged creatures, live"};
    cli.add_option("--scene", o.scene_path, "scene file (default: assets/scenes/playground.json)");
    cli.add_option("--terrain", o.terrain_path, "walk on this mesh (.obj .off .ply .stl) instead");
    cli.add_option("--up", o.up, "the mesh's up axis")->check(CLI::IsMember({"y", "z"}));
    cli.add_option("--scale", o.scale, "the mesh's scale")->check(CLI::PositiveNumber);
    cli.add_option("--assets", o.assets_dir, "assets folder (creatures/, gaits/, scenes/)");
    cli.add_option("--frames", o.frames, "run N frames headless, then exit")
        ->check(CLI::Range(1, 1000000));
    cli.add_option("--screenshot", o.screenshot, "write the last frame to this PNG");
    std::vector<std::string> spawns;
    cli.add_option("--spawn", spawns, "spawn NAME:COUNT (creature name or file) near the camera");
    cli.add_option("--select", o.select, "select the I-th creature (and follow it)")
        ->check(CLI::NonNegativeNumber);
    cli.add_option("--panel", o.panel, "open a panel at start")
        ->check(CLI::IsMember({"gait", "spawn", "obstacles"}));
    cli.add_option("--width", o.width, "window width")->check(CLI::Range(64, 8192));
    cli.add_option("--height", o.height, "window height")->check(CLI::Range(64, 8192));
    cli.add_option("--threads", o.threads, "worker threads (0 = all cores)")
        ->check(CLI::Range(0, 256));
    cli.add_option("--seed", o.seed, "random seed");
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return cli.exit(e);  // --help
        std::fprintf(stderr, "%s: %s\n", "tarsus-demo", e.what());  // one line
        return 2;
    }
    for (const std::string& s : spawns) {
        const size_t colon = s.rfind(':');
        int count = 1;
        std::string name = s;
        if (colon != std::string::npos) {
            name = s.substr(0, colon);
            try {
                size_t used = 0;
                count = std::stoi(s.substr(colon + 1), &used);
                if (used != s.size() - colon - 1) throw std::invalid_argument("trailing");
            } catch (const std::exception&) {
                std::fprintf(stderr,
                             "tarsus-demo: --spawn %s: expected NAME:COUNT with a whole count\n",
                             s.c_str());
                return 2;
            }
        }
        if (name.empty() || count < 1 || count > 100000) {
            std::fprintf(stderr,
                         "tarsus-demo: --spawn %s: expected NAME:COUNT with COUNT in 1..100000\n",
                         s.c_str());
            return 2;
        }
        o.spawns.emplace_back(name, count);
    }
    if (!o.screenshot.empty() && o.frames <= 0) o.frames = 120;

    std::unique_ptr<tbb::global_control> threads;
    if (o.threads > 0)
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(o.threads));
    int exit_code = 1;
    auto app = tarsus::demo::DemoApp::create(o, &exit_code);
    if (!app) {
        std::fprintf(stderr, "tarsus-demo: %s\n", app.error().c_str());
        return exit_code;
    }
    tarsus::Status st = (*app)->run();
    if (!st) {
        std::fprintf(stderr, "tarsus-demo: %s\n", st.error().c_str());
        return 1;
    }
    if (!o.screenshot.empty())
        std::printf("tarsus-demo: screenshot written to %s\n", o.screenshot.c_str());
    return 0;
}
