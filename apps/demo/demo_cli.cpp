#include "demo_cli.h"

#include <stdexcept>

namespace tarsus::demo {

apps::CliOutcome<DemoOptions> parseCommandLine(int argc, const char* const* argv) {
    DemoOptions o;
    CLI::App cli{"tarsus-demo: procedural locomotion of many-legged creatures, live"};
    apps::addVersionFlag(cli, "tarsus-demo");
    cli.add_option("--scene", o.scene_path, "scene file (default: assets/scenes/playground.json)");
    cli.add_option("--terrain", o.terrain_path, "walk on this mesh (.obj .off .ply .stl) instead");
    cli.add_option("--up", o.up, "the mesh's up axis")->check(CLI::IsMember({"y", "z"}));
    cli.add_option("--scale", o.scale, "the mesh's scale")->check(CLI::PositiveNumber)
        ->check(apps::notEmpty());
    cli.add_option("--assets", o.assets_dir, "assets folder (creatures/, gaits/, scenes/)");
    cli.add_option("--frames", o.frames, "run N frames headless, then exit")
        ->check(CLI::Range(1, 1000000))
        ->check(apps::notEmpty());
    cli.add_option("--screenshot", o.screenshot, "write the last frame to this PNG");
    std::vector<std::string> spawns;
    cli.add_option("--spawn", spawns, "spawn NAME:COUNT (creature name or file) near the camera");
    cli.add_option("--select", o.select, "select the I-th creature (and follow it)")
        ->check(CLI::NonNegativeNumber)
        ->check(apps::notEmpty());
    cli.add_option("--panel", o.panel, "open a panel at start")
        ->check(CLI::IsMember({"gait", "spawn", "obstacles"}));
    cli.add_option("--width", o.width, "window width")->check(CLI::Range(64, 8192))
        ->check(apps::notEmpty());
    cli.add_option("--height", o.height, "window height")->check(CLI::Range(64, 8192))
        ->check(apps::notEmpty());
    cli.add_option("--threads", o.threads, "worker threads (0 = all cores)")
        ->check(CLI::Range(0, 256))
        ->check(apps::notEmpty());
    cli.add_option("--seed", o.seed, "random seed")
        ->check(apps::notEmpty());
    return apps::parseWithCli(cli, o, kProgram, argc, argv, [&](DemoOptions& opt) {
        // CLI11's PositiveNumber check lets NaN and inf through, and checks in double a
        // value that may round to 0 or inf as a float.
        apps::requireFinite("--scale", opt.scale);
        if (!(opt.scale > 0.0f)) throw apps::refuse("--scale", "must be > 0");
        apps::requireNoControl("--scene", opt.scene_path);
        apps::requireNoControl("--terrain", opt.terrain_path);
        apps::requireNoControl("--assets", opt.assets_dir);
        apps::requireNoControl("--screenshot", opt.screenshot);
        for (const std::string& s : spawns) {
            apps::requireNoControl("--spawn", s);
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
                    throw apps::refuse("--spawn " + s, "expected NAME:COUNT with a whole count");
                }
            }
            if (name.empty() || count < 1 || count > kMaxSpawnCount)
                throw apps::refuse("--spawn " + s,
                                   "expected NAME:COUNT with COUNT in 1..100000");
            opt.spawns.emplace_back(name, count);
        }
        if (!opt.screenshot.empty() && opt.frames <= 0) opt.frames = 120;
    });
}

}  // namespace tarsus::demo
