#include "demo_cli.h"

#include <iterator>

namespace tarsus::demo {

apps::CliOutcome<DemoOptions> parseCommandLine(int argc, const char* const* argv) {
    DemoOptions o;
    CLI::App cli{"tarsus-demo: procedural locomotion of many-legged creatures, live"};
    apps::addVersionFlag(cli, "tarsus-demo");
    cli.add_option("--scene", o.scene_path, "scene file (default: assets/scenes/playground.json)");
    cli.add_option("--terrain", o.terrain_path,
                   "walk on this mesh (.obj .off .ply .stl) instead, with a default crowd and "
                   "without the scene's obstacles");
    cli.add_flag("--keep-obstacles", o.keep_obstacles,
                 "with --terrain: keep the scene's obstacles");
    cli.add_option("--up", o.up, "the mesh's up axis")->check(CLI::IsMember({"y", "z"}));
    cli.add_option("--scale", o.scale, "the mesh's scale")
        ->check(CLI::PositiveNumber)
        ->check(apps::notEmpty());
    cli.add_option("--assets", o.assets_dir, "assets folder (creatures/, gaits/, scenes/)");
    cli.add_option("--frames", o.frames, "run N frames headless, then exit")
        ->check(CLI::Range(1, 1000000))
        ->check(apps::notEmpty());
    cli.add_option("--screenshot", o.screenshot, "write the last frame to this PNG");
    std::vector<std::string> spawns;
    cli.add_option("--spawn", spawns,
                   std::string(apps::kSpawnHelp) + "; near the camera; COUNT defaults to 1");
    cli.add_option("--select", o.select, "select the I-th creature (and follow it)")
        ->check(CLI::NonNegativeNumber)
        ->check(apps::notEmpty());
    cli.add_option("--panel", o.panels, "open a panel at start; repeatable")
        ->check(CLI::IsMember(
            std::vector<std::string>(std::begin(kPanelNames), std::end(kPanelNames))));
    cli.add_option("--layout", o.layout_path,
                   "the panel layout file (default: demo-layout.ini in ~/.config/tarsus)");
    cli.add_flag("--reset-layout", o.reset_layout, "start from the default panel layout");
    cli.add_option("--dump-ui", o.dump_ui_path,
                   "debug: write the panels' rectangles and state to this JSON file");
    cli.add_option("--width", o.width, "window width")
        ->check(CLI::Range(64, 8192))
        ->check(apps::notEmpty());
    cli.add_option("--height", o.height, "window height")
        ->check(CLI::Range(64, 8192))
        ->check(apps::notEmpty());
    cli.add_option("--threads", o.threads, "worker threads (0 = all cores)")
        ->check(CLI::Range(0, 256))
        ->check(apps::notEmpty());
    cli.add_option("--seed", o.seed, "random seed")->check(apps::notEmpty());
    return apps::parseWithCli(cli, o, kProgram, argc, argv, [&](DemoOptions& opt) {
        // CLI11's PositiveNumber check lets NaN and inf through, and checks in double a
        // value that may round to 0 or inf as a float.
        apps::requireFinite("--scale", opt.scale);
        if (!(opt.scale > 0.0f)) throw apps::refuse("--scale", "must be > 0");
        apps::requireNoControl("--scene", opt.scene_path);
        apps::requireNoControl("--terrain", opt.terrain_path);
        apps::requireNoControl("--assets", opt.assets_dir);
        apps::requireNoControl("--screenshot", opt.screenshot);
        apps::requireNoControl("--layout", opt.layout_path);
        apps::requireNoControl("--dump-ui", opt.dump_ui_path);
        for (const std::string& s : spawns) {
            apps::SpawnArg a = apps::parseSpawnArg(s, kMaxSpawnCount);
            if (a.count == 0) a.count = 1;
            opt.spawns.push_back(std::move(a));
        }
        if (opt.keep_obstacles && opt.terrain_path.empty())
            throw CLI::ValidationError(
                "--keep-obstacles applies to a --terrain mesh; give --terrain too");
        if (!opt.screenshot.empty() && opt.frames <= 0) opt.frames = 120;
    });
}

}  // namespace tarsus::demo
