#include "ik_bench_cli.h"

namespace tarsus::ik_bench {

apps::CliOutcome<Options> parseCommandLine(int argc, const char* const* argv) {
    Options o;
    CLI::App app{"tarsus-ik-bench: compares every IK solver on the same targets"};
    apps::addVersionFlag(app, "tarsus-ik-bench");
    app.add_flag("--quick", o.quick, "a small subset that runs in a few seconds");
    app.add_option("--json", o.json_path, "write the results as JSON to this file");
    app.add_option("--seed", o.seed, "random seed for targets and start poses")
        ->check(apps::notEmpty());
    app.add_option("--filter", o.filter, "run only the cases whose name contains this text");
    return apps::parseWithCli(app, o, kProgram, argc, argv, [](const Options& opt) {
        apps::requireNoControl("--json", opt.json_path);
        apps::requireNoControl("--filter", opt.filter);
    });
}

}  // namespace tarsus::ik_bench
