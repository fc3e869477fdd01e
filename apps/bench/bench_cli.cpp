#include "bench_cli.h"

#include <cmath>

namespace tarsus::bench {

namespace {

template <class T>
std::vector<T> parseList(const std::string& flag, const std::vector<std::string>& items,
                         T (*parse)(const std::string&, bool*)) {
    std::vector<T> out;
    for (const auto& it : items) {
        bool ok = false;
        T v = parse(it, &ok);
        if (!ok) throw apps::refuse(flag, "bad value '" + apps::escapeControl(it) + "'");
        out.push_back(v);
    }
    return out;
}

int parseInt(const std::string& s, bool* ok) {
    try {
        size_t used = 0;
        const long v = std::stol(s, &used);
        *ok = used == s.size() && v >= 1 && v <= kMaxListCount;
        return *ok ? int(v) : 0;
    } catch (...) {
        *ok = false;
        return 0;
    }
}
bool parseOnOff(const std::string& s, bool* ok) {
    *ok = s == "on" || s == "off";
    return s == "on";
}
loco::IkSolverKind parseIk(const std::string& s, bool* ok) {
    *ok = true;
    if (s == "fabrik") return loco::IkSolverKind::kConstrainedFabrik;
    if (s == "fabrik-unconstrained") return loco::IkSolverKind::kUnconstrainedFabrik;
    if (s == "two-bone") return loco::IkSolverKind::kTwoBone;
    *ok = false;
    return loco::IkSolverKind::kConstrainedFabrik;
}

}  // namespace

apps::CliOutcome<Options> parseCommandLine(int argc, const char* const* argv) {
    Options o;
    CLI::App cli{"tarsus-bench: crowd scalability benchmark"};
    apps::addVersionFlag(cli, "tarsus-bench");
    std::vector<std::string> creatures_s, threads_s, lod_s, traj_s, ik_s;
    cli.add_option("--creatures", creatures_s, "crowd sizes, e.g. 100,10000")->delimiter(',');
    cli.add_option("--threads", threads_s, "thread counts, e.g. 1,2")->delimiter(',');
    cli.add_option("--lod", lod_s, "level of detail: off,on")->delimiter(',');
    cli.add_option("--trajectories", traj_s, "swing trajectory tests: on,off")->delimiter(',');
    cli.add_option("--ik", ik_s, "leg solver: fabrik,fabrik-unconstrained,two-bone")
        ->delimiter(',');
    std::vector<std::string> spawns;
    CLI::Option* creatures_opt = cli.get_option("--creatures");
    cli.add_option("--spawn", spawns,
                   std::string(apps::kSpawnHelp) +
                       "; the crowd's species: with a COUNT on every one, the crowd is exactly "
                       "those (not with --creatures); without, each --creatures size is shared "
                       "equally among them");
    CLI::Option* species_opt =
        cli.add_option("--species", o.species, "a creature name, or 'mixed' (every shipped one)");
    cli.add_option("--seconds", o.seconds, "simulated seconds measured per configuration")
        ->check(CLI::Range(0.05, 600.0))
        ->check(apps::notEmpty());
    cli.add_option("--budget", o.budget_s,
                   "wall seconds of measured steps per configuration: big crowds stop after at "
                   "least 20 steps once it is spent (0: no cap)")
        ->check(CLI::Range(0.0, 3600.0))
        ->check(apps::notEmpty());
    cli.add_option("--seed", o.seed, "random seed")->check(apps::notEmpty());
    cli.add_option("--assets", o.assets_dir, "assets folder");
    cli.add_flag("--quick", o.quick, "a subset that runs in under a minute (CI smoke test)");
    cli.add_option("--json", o.json_path, "write results as JSON");
    cli.add_option("--csv", o.csv_path, "write results as CSV");
    cli.add_option("--plot", o.plot_dir, "write gnuplot PNGs into this folder");
    return apps::parseWithCli(cli, o, kProgram, argc, argv, [&](Options& opt) {
        opt.counts = parseList<int>("--creatures", creatures_s, parseInt);
        opt.threads = parseList<int>("--threads", threads_s, parseInt);
        opt.lods = parseList<bool>("--lod", lod_s, parseOnOff);
        opt.trajs = parseList<bool>("--trajectories", traj_s, parseOnOff);
        opt.iks = parseList<loco::IkSolverKind>("--ik", ik_s, parseIk);
        // CLI11's Range check lets NaN through (every comparison with NaN is false), and
        // a value converted to float may round out of the range checked in double.
        apps::requireFinite("--seconds", opt.seconds);
        if (!(opt.seconds >= 0.05f && opt.seconds <= 600.0f))
            throw apps::refuse("--seconds", "must be in [0.05, 600]");
        apps::requireFinite("--budget", opt.budget_s);
        if (!(opt.budget_s >= 0.0f && opt.budget_s <= 3600.0f))
            throw apps::refuse("--budget", "must be in [0, 3600]");
        apps::requireNoControl("--species", opt.species);
        apps::requireNoControl("--assets", opt.assets_dir);
        apps::requireNoControl("--json", opt.json_path);
        apps::requireNoControl("--csv", opt.csv_path);
        apps::requireNoControl("--plot", opt.plot_dir);
        for (const std::string& s : spawns) {
            apps::SpawnArg a = apps::parseSpawnArg(s, kMaxListCount);
            for (const apps::SpawnArg& b : opt.spawns)
                if (b.name == a.name)
                    throw apps::refuse("--spawn " + a.text,
                                       "names " + a.name + " again (give it once, with one count)");
            if (!opt.spawns.empty() && (a.count > 0) != (opt.spawns.front().count > 0))
                throw apps::refuse("--spawn " + a.text,
                                   "give a COUNT on every --spawn, or on none");
            opt.spawns.push_back(std::move(a));
        }
        if (!opt.spawns.empty() && species_opt->count() > 0)
            throw CLI::ValidationError(
                "--spawn and --species both name the crowd's species; give one");
        if (!opt.spawns.empty() && opt.spawns.front().count > 0) {
            if (creatures_opt->count() > 0)
                throw CLI::ValidationError(
                    "--spawn with a COUNT sets the crowd; drop --creatures or the counts");
            long total = 0;
            for (const apps::SpawnArg& a : opt.spawns) total += a.count;
            if (total > kMaxListCount)
                throw apps::refuse("--spawn", "the groups add up to " + std::to_string(total) +
                                                  " creatures (limit " +
                                                  std::to_string(kMaxListCount) + ")");
            opt.counts = {int(total)};
        }
        if (opt.species.empty()) throw apps::refuse("--species", "must not be empty");
    });
}

}  // namespace tarsus::bench
