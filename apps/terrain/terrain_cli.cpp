#include "terrain_cli.h"

namespace tarsus::terrain_app {

apps::CliOutcome<Options> parseCommandLine(int argc, const char* const* argv) {
    Options o;
    CLI::App app{"tarsus-terrain: inspect terrain meshes and write procedural terrains"};
    apps::addVersionFlag(app, "tarsus-terrain");
    app.require_subcommand(1);

    CLI::App* info_cmd =
        app.add_subcommand("info", "print counts, bounds and repairs of a mesh file");
    info_cmd->add_option("FILE", o.file, "mesh file (.obj .off .ply .stl)")->required();
    info_cmd->add_option("--up", o.up, "the file's up axis")->check(CLI::IsMember({"y", "z"}));
    info_cmd->add_option("--scale", o.scale, "scale applied to every coordinate (> 0)")
        ->check(CLI::PositiveNumber)
        ->check(apps::notEmpty());

    CLI::App* gen_cmd = app.add_subcommand("generate", "write a procedural terrain");
    gen_cmd->add_option("KIND", o.kind_name, "flat, hills, ramp, stairs, boulders, gaps or playground")
        ->required();
    gen_cmd->add_option("--seed", o.seed, "random seed")
        ->check(apps::notEmpty());
    gen_cmd->add_option("--size", o.size_m, "side of the square terrain, meters")
        ->check(CLI::PositiveNumber)
        ->check(apps::notEmpty());
    gen_cmd->add_option("--cells", o.cells, "grid cells per side (1-4096)")
        ->check(CLI::Range(1, 4096))
        ->check(apps::notEmpty());
    gen_cmd->add_option("--out", o.out, "output file (.obj or .ply)")->required();

    return apps::parseWithCli(app, o, kProgram, argc, argv, [&](Options& opt) {
        if (*info_cmd) {
            opt.command = Command::kInfo;
            apps::requireNoControl("FILE", opt.file);
            if (opt.file.empty()) throw apps::refuse("FILE", "must not be empty");
            apps::requireFinite("--scale", opt.scale);
            if (!(opt.scale > 0.0f)) throw apps::refuse("--scale", "must be > 0");
            return;
        }
        opt.command = Command::kGenerate;
        apps::requireNoControl("KIND", opt.kind_name);
        const auto kind = world::parseTerrainKind(opt.kind_name);
        if (!kind)
            throw apps::refuse("KIND", "unknown terrain kind '" + opt.kind_name +
                                           "' (expected flat, hills, ramp, stairs, boulders, "
                                           "gaps or playground)");
        opt.kind = *kind;
        apps::requireFinite("--size", opt.size_m);
        if (!(opt.size_m > 0.0f && opt.size_m <= 100000.0f)) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "must be in (0, 100000] meters, got %g",
                          double(opt.size_m));
            throw apps::refuse("--size", buf);
        }
        apps::requireNoControl("--out", opt.out);
        const std::string ext = opt.out.size() >= 4 ? opt.out.substr(opt.out.size() - 4) : "";
        if (ext != ".obj" && ext != ".ply")
            throw apps::refuse("--out", opt.out + ": output must end in .obj or .ply");
    });
}

}  // namespace tarsus::terrain_app
