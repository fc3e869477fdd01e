#include "sim_cli.h"

namespace tarsus::sim {

apps::CliOutcome<Options> parseCommandLine(int argc, const char* const* argv) {
    Options o;
    CLI::App app{
        "tarsus-sim: runs a scene of many-legged creatures headless and reports "
        "locomotion quality metrics"};
    apps::addVersionFlag(app, "tarsus-sim");
    app.add_option("--scene", o.scene, "scene file (default: assets/scenes/playground.json)");
    app.add_option("--terrain", o.terrain,
                   "terrain mesh (.obj .off .ply .stl) replacing the scene's");
    CLI::Option* up = app.add_option("--up", o.up, "up axis of the --terrain mesh")
                          ->check(CLI::IsMember({"y", "z"}));
    CLI::Option* scale = app.add_option("--scale", o.scale, "scale of the --terrain mesh")
                             ->check(CLI::PositiveNumber)
                             ->check(apps::notEmpty());
    app.add_flag("--keep-obstacles", o.keep_obstacles,
                 "with --terrain: keep the scene's obstacles (placed for its own terrain)");
    std::vector<std::string> spawns, creatures;
    app.add_option("--spawn", spawns,
                   std::string(apps::kSpawnHelp) +
                       "; replaces the scene's groups; COUNT defaults to --count, or 3");
    // The older spelling of --spawn NAME, kept working for scripts. In a group of its
    // own, not hidden: CLI11 names a hidden option nowhere, so its errors read
    // ": 1 required TEXT missing".
    app.add_option("--creature", creatures, "older spelling of --spawn NAME")->group("Deprecated");
    app.add_option("--count", o.count,
                   "creatures of every --spawn without a COUNT (default 3); without --spawn, "
                   "the size of every scene group")
        ->check(CLI::Range(1, 1000000))
        ->check(apps::notEmpty());
    app.add_option("--gait", o.gait,
                   "gait name (assets/gaits/NAME.json) or file for every creature");
    app.add_option("--seconds", o.seconds, "simulated time (default 10)")
        ->check(CLI::Range(0.0, 1e6))
        ->check(apps::notEmpty());
    app.add_option("--dt", o.dt, "time step in seconds (default 1/60)")
        ->check(CLI::Range(1e-5, 0.1))
        ->check(apps::notEmpty());
    app.add_option("--threads", o.threads, "worker threads (default: all cores)")
        ->check(CLI::Range(1, 4096))
        ->check(apps::notEmpty());
    app.add_option("--seed", o.seed, "crowd seed (default: the scene's)")->check(apps::notEmpty());
    app.add_option("--json", o.json, "write the report to this JSON file");
    app.add_option("--record", o.record,
                   "write every body segment and joint in every frame to this CSV");
    app.add_option("--assets", o.assets,
                   "assets folder (default: $TARSUS_ASSETS, or found from the executable)");
    app.add_option("--sample-every", o.sample_every,
                   "timeline sample period in simulated seconds (default: a tenth of the run)")
        ->check(CLI::Range(0.0, 1e6))
        ->check(apps::notEmpty());
    CLI::Option* gltf =
        app.add_option("--gltf", o.gltf,
                       "write the walk as glTF 2.0 (.glb binary, .gltf JSON): skinned creatures "
                       "and one animation");
    CLI::Option* gltf_terrain =
        app.add_flag("--gltf-terrain", o.gltf_terrain,
                     "with --gltf: the terrain and obstacles too (moving ones animated)");
    CLI::Option* gltf_tol =
        app.add_option("--gltf-tolerance-mm", o.gltf_tolerance_mm,
                       "with --gltf: drop keyframes while every joint stays within this many mm "
                       "(default 0: every frame kept)")
            ->check(CLI::Range(0.0, 1000.0))
            ->check(apps::notEmpty());
    CLI::Option* gltf_fps =
        app.add_option("--gltf-fps", o.gltf_fps,
                       "with --gltf: animation samples per second (default 0: every frame)")
            ->check(CLI::Range(0.0, 1000.0))
            ->check(apps::notEmpty());
    CLI::Option* rig =
        app.add_option("--rig", o.rig,
                       "a rigged glTF model (.glb, .gltf) walked as one more group of --count "
                       "creatures (replaces the scene's groups unless --spawn is given)");
    CLI::Option* rig_map = app.add_option(
        "--rig-map", o.rig_map,
        "with --rig: the JSON map naming its body and leg bones (default: the auto-map)");
    return apps::parseWithCli(app, o, kProgram, argc, argv, [&](Options& opt) {
        // CLI11's Range and PositiveNumber checks let NaN through (every comparison with
        // NaN is false): a NaN --dt or --seconds made the frame count undefined and the
        // run endless (found by the reliability catalogue).
        apps::requireFinite("--seconds", opt.seconds);
        apps::requireFinite("--dt", opt.dt);
        apps::requireFinite("--sample-every", opt.sample_every);
        // Checked in double by CLI11, stored as a float: may round to 0 or inf.
        apps::requireFinite("--scale", opt.scale);
        if (!(opt.scale > 0.0f)) throw apps::refuse("--scale", "must be > 0");
        if (opt.terrain.empty() && (up->count() > 0 || scale->count() > 0))
            throw CLI::ValidationError(
                "--up and --scale apply to a --terrain mesh; give --terrain too");
        apps::requireNoControl("--scene", opt.scene);
        apps::requireNoControl("--terrain", opt.terrain);
        apps::requireNoControl("--gait", opt.gait);
        apps::requireNoControl("--json", opt.json);
        apps::requireNoControl("--record", opt.record);
        apps::requireNoControl("--assets", opt.assets);
        apps::requireFinite("--gltf-tolerance-mm", opt.gltf_tolerance_mm);
        apps::requireFinite("--gltf-fps", opt.gltf_fps);
        if (opt.gltf.empty() &&
            (gltf_terrain->count() > 0 || gltf_tol->count() > 0 || gltf_fps->count() > 0))
            throw CLI::ValidationError(
                "--gltf-terrain, --gltf-tolerance-mm and --gltf-fps apply to a --gltf file; "
                "give --gltf too");
        if (opt.rig.empty() && rig_map->count() > 0)
            throw CLI::ValidationError("--rig-map applies to a --rig model; give --rig too");
        if (gltf->count() > 0 && opt.gltf.empty())
            throw apps::refuse("--gltf", "must not be empty");
        if (rig->count() > 0 && opt.rig.empty()) throw apps::refuse("--rig", "must not be empty");
        if (rig_map->count() > 0 && opt.rig_map.empty())
            throw apps::refuse("--rig-map", "must not be empty");
        apps::requireNoControl("--gltf", opt.gltf);
        apps::requireNoControl("--rig", opt.rig);
        apps::requireNoControl("--rig-map", opt.rig_map);
        if (opt.keep_obstacles && opt.terrain.empty())
            throw CLI::ValidationError(
                "--keep-obstacles applies to a --terrain mesh; give --terrain too");
        for (const std::string& c : creatures) {
            apps::requireNoControl("--creature", c);
            if (c.empty()) throw apps::refuse("--creature", "must not be empty");
            opt.spawns.push_back({c, 0, c});
        }
        for (const std::string& s : spawns)
            opt.spawns.push_back(apps::parseSpawnArg(s, kMaxSpawnCount));
    });
}

}  // namespace tarsus::sim
