#pragma once
// What every program's command-line parser promises on any argument list (the parsers
// are apps/<app>/<app>_cli.cpp; see apps/common/include/tarsus/apps/cli_support.h), as a
// check shared by the fuzz target fuzz-cli (which traps on a failure) and by
// tarsus-apps-cli-tests (which replays the fuzz-cli corpus and reproducers and runs
// random argument lists through it). The check returns "" when the promise holds:
//
//  - an error is one non-empty line "PROGRAM: ..." that names what it refuses (a flag,
//    a positional argument, a subcommand, or an argument it echoes);
//  - help is non-empty usage text, or "PROGRAM VERSION" for --version;
//  - accepted options are in their documented ranges: numbers finite and in range,
//    names known, lists parsed, strings free of control characters;
//  - parsing is pure: the same argv gives the same outcome again.
//
// Crashes, hangs and undefined behaviour are the sanitizers' and libFuzzer's part.
//
// The fuzz input: byte 0 picks the program (kCliPrograms, modulo their count), the rest
// is split on NUL bytes into argv[1..] (argv[0] is the program's name).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "bench_cli.h"
#include "demo_cli.h"
#include "ik_bench_cli.h"
#include "message_line.h"
#include "sim_cli.h"
#include "terrain_cli.h"

namespace tarsus::fuzz {

/// The programs fuzz-cli drives, in the order byte 0 selects them (never reorder:
/// the seed corpus depends on it; append new ones).
inline constexpr const char* kCliPrograms[] = {"tarsus-terrain", "tarsus-ik-bench", "tarsus-bench",
                                               "tarsus-demo", "tarsus-sim"};
inline constexpr size_t kCliProgramCount = sizeof(kCliPrograms) / sizeof(kCliPrograms[0]);

inline bool cliHasControl(std::string_view s) { return apps::hasControl(s); }

/// Every --spawn: a non-empty name without control characters, a count in [0, max]
/// (0: not given) unless `resolved`, then in [1, max].
inline std::string checkSpawns(const std::vector<apps::SpawnArg>& spawns, int max_count,
                               const char* what, bool resolved = false) {
    for (const apps::SpawnArg& a : spawns) {
        if (a.name.empty() || cliHasControl(a.name))
            return std::string(what) + ": bad name accepted";
        if (a.count < (resolved ? 1 : 0) || a.count > max_count)
            return std::string(what) + ": count out of range";
    }
    return {};
}

inline std::string checkTerrainOptions(const terrain_app::Options& o) {
    using terrain_app::Command;
    if (o.command == Command::kInfo) {
        if (o.file.empty() || cliHasControl(o.file)) return "info: bad FILE accepted";
        if (o.up != "y" && o.up != "z") return "info: --up not y or z: " + o.up;
        if (!std::isfinite(o.scale) || !(o.scale > 0.0f)) return "info: --scale not finite > 0";
        return {};
    }
    const auto kind = world::parseTerrainKind(o.kind_name);
    if (!kind || *kind != o.kind) return "generate: KIND not a known kind, or not the one named";
    if (!std::isfinite(o.size_m) || !(o.size_m > 0.0f && o.size_m <= 100000.0f))
        return "generate: --size not finite in (0, 1e5]";
    if (o.cells < 1 || o.cells > 4096) return "generate: --cells not in [1, 4096]";
    if (cliHasControl(o.out)) return "generate: --out with control characters";
    const std::string ext = o.out.size() >= 4 ? o.out.substr(o.out.size() - 4) : "";
    if (ext != ".obj" && ext != ".ply") return "generate: --out not .obj or .ply";
    return {};
}

inline std::string checkIkBenchOptions(const ik_bench::Options& o) {
    if (cliHasControl(o.json_path) || cliHasControl(o.filter))
        return "control characters accepted in --json or --filter";
    return {};
}

inline std::string checkBenchOptions(const bench::Options& o) {
    for (int n : o.counts)
        if (n < 1 || n > bench::kMaxListCount) return "--creatures value out of range";
    for (int n : o.threads)
        if (n < 1 || n > bench::kMaxListCount) return "--threads value out of range";
    for (loco::IkSolverKind k : o.iks)
        if (k != loco::IkSolverKind::kConstrainedFabrik &&
            k != loco::IkSolverKind::kUnconstrainedFabrik && k != loco::IkSolverKind::kTwoBone)
            return "--ik: unknown solver accepted";
    if (!std::isfinite(o.seconds) || o.seconds < 0.05f || o.seconds > 600.0f)
        return "--seconds not finite in [0.05, 600]";
    if (!std::isfinite(o.budget_s) || o.budget_s < 0.0f || o.budget_s > 3600.0f)
        return "--budget not finite in [0, 3600]";
    if (o.species.empty() || cliHasControl(o.species)) return "bad --species accepted";
    if (std::string bad = checkSpawns(o.spawns, bench::kMaxListCount, "--spawn"); !bad.empty())
        return bad;
    if (!o.spawns.empty()) {
        const bool counted = o.spawns.front().count > 0;
        long total = 0;
        for (const apps::SpawnArg& a : o.spawns) {
            if ((a.count > 0) != counted) return "--spawn: counts on some groups only accepted";
            total += a.count;
        }
        if (counted && (o.counts.size() != 1 || o.counts[0] != total))
            return "--spawn with counts: the crowd size is not their sum";
    }
    for (const std::string* s : {&o.json_path, &o.csv_path, &o.plot_dir, &o.assets_dir})
        if (cliHasControl(*s)) return "control characters accepted in a path";
    return {};
}

inline std::string checkDemoOptions(const demo::DemoOptions& o) {
    if (o.up != "y" && o.up != "z") return "--up not y or z";
    if (!std::isfinite(o.scale) || !(o.scale > 0.0f)) return "--scale not finite > 0";
    if (o.frames < 0 || o.frames > 1000000) return "--frames out of range";
    if (!o.screenshot.empty() && o.frames <= 0) return "--screenshot without frames";
    if (std::string bad = checkSpawns(o.spawns, demo::kMaxSpawnCount, "--spawn", true);
        !bad.empty())
        return bad;
    if (o.keep_obstacles && o.terrain_path.empty()) return "--keep-obstacles without --terrain";
    if (o.select < -1) return "--select below -1";
    for (const std::string& panel : o.panels) {
        bool known = false;
        for (const char* p : demo::kPanelNames) known |= panel == p;
        if (!known) return "--panel unknown";
    }
    if (o.width < 64 || o.width > 8192 || o.height < 64 || o.height > 8192)
        return "--width/--height out of range";
    if (o.threads < 0 || o.threads > 256) return "--threads out of range";
    for (const std::string* s : {&o.scene_path, &o.terrain_path, &o.assets_dir, &o.screenshot,
                                 &o.layout_path, &o.dump_ui_path})
        if (cliHasControl(*s)) return "control characters accepted in a path";
    return {};
}

inline std::string checkSimOptions(const sim::Options& o) {
    if (o.up != "y" && o.up != "z") return "--up not y or z";
    if (!std::isfinite(o.scale) || !(o.scale > 0.0f)) return "--scale not finite > 0";
    if (o.terrain.empty() && (o.up != "y" || o.scale != 1.0f))
        return "--up or --scale accepted without --terrain";
    if (o.count < 0 || o.count > 1000000) return "--count out of range";
    if (!std::isfinite(o.seconds) || o.seconds < 0.0 || o.seconds > 1e6)
        return "--seconds not finite in [0, 1e6]";
    if (!std::isfinite(o.dt) || o.dt < 1e-5 || o.dt > 0.1) return "--dt not finite in [1e-5, 0.1]";
    if (!std::isfinite(o.sample_every) || o.sample_every < 0.0 || o.sample_every > 1e6)
        return "--sample-every not finite in [0, 1e6]";
    if (o.threads < 0 || o.threads > 4096) return "--threads out of range";
    if (std::string bad = checkSpawns(o.spawns, sim::kMaxSpawnCount, "--spawn"); !bad.empty())
        return bad;
    if (o.keep_obstacles && o.terrain.empty()) return "--keep-obstacles without --terrain";
    for (const std::string* s : {&o.scene, &o.terrain, &o.gait, &o.json, &o.record, &o.assets,
                                 &o.gltf, &o.rig, &o.rig_map})
        if (cliHasControl(*s)) return "control characters accepted in a path or name";
    if (o.gltf.empty() && (o.gltf_terrain || o.gltf_tolerance_mm != 0.0f || o.gltf_fps != 0.0f))
        return "--gltf-terrain, --gltf-tolerance-mm or --gltf-fps accepted without --gltf";
    if (!std::isfinite(o.gltf_tolerance_mm) || o.gltf_tolerance_mm < 0.0f ||
        o.gltf_tolerance_mm > 1000.0f)
        return "--gltf-tolerance-mm not finite in [0, 1000]";
    if (!std::isfinite(o.gltf_fps) || o.gltf_fps < 0.0f || o.gltf_fps > 1000.0f)
        return "--gltf-fps not finite in [0, 1000]";
    if (o.rig.empty() && !o.rig_map.empty()) return "--rig-map accepted without --rig";
    return {};
}

/// An error must name what it refuses: a flag ("--x"), a positional or subcommand, or
/// one of the arguments (as echoed: control characters escaped, an empty one as "").
inline bool namesSomething(const std::string& message, const std::vector<std::string>& args) {
    if (message.find("--") != std::string::npos) return true;
    for (const char* word : {"FILE", "KIND", "subcommand", "info", "generate"})
        if (message.find(word) != std::string::npos) return true;
    for (size_t i = 1; i < args.size(); ++i) {
        const std::string shown = args[i].empty() ? "\"\"" : apps::escapeControl(args[i]);
        if (!shown.empty() && message.find(shown) != std::string::npos) return true;
    }
    return false;
}

template <class Options, class CheckOptions>
std::string checkOutcome(const apps::CliOutcome<Options>& outcome,
                         const apps::CliOutcome<Options>& again, const std::string& program,
                         const std::vector<std::string>& args, CheckOptions check_options) {
    if (outcome.action != again.action || outcome.text != again.text)
        return "parsing the same argv twice gave different outcomes";
    switch (outcome.action) {
        case apps::CliAction::kError: {
            if (std::string bad = checkMessageLine(outcome.text, program); !bad.empty())
                return "error: " + bad;
            if (!namesSomething(outcome.text, args))
                return "error names no flag or argument: " + outcome.text;
            return {};
        }
        case apps::CliAction::kHelp:
            if (outcome.text == apps::versionText(program) + "\n") return {};  // --version
            if (outcome.text.find("Usage") == std::string::npos)
                return "help text without a usage line: " + outcome.text.substr(0, 200);
            return {};
        case apps::CliAction::kRun:
            if (std::string bad = check_options(outcome.options); !bad.empty())
                return "accepted: " + bad;
            return {};
    }
    return "unknown outcome";
}

/// Parses `args` (args[0] is the program name) with program `index`'s parser and checks
/// the promise above.
inline std::string checkCommandLine(size_t index, const std::vector<std::string>& args) {
    std::vector<const char*> argv;
    argv.reserve(args.size() + 1);
    for (const std::string& a : args) argv.push_back(a.c_str());
    argv.push_back(nullptr);
    const int argc = int(args.size());
    const std::string program = kCliPrograms[index % kCliProgramCount];
    switch (index % kCliProgramCount) {
        case 0:
            return checkOutcome(terrain_app::parseCommandLine(argc, argv.data()),
                                terrain_app::parseCommandLine(argc, argv.data()), program, args,
                                checkTerrainOptions);
        case 1:
            return checkOutcome(ik_bench::parseCommandLine(argc, argv.data()),
                                ik_bench::parseCommandLine(argc, argv.data()), program, args,
                                checkIkBenchOptions);
        case 2:
            return checkOutcome(bench::parseCommandLine(argc, argv.data()),
                                bench::parseCommandLine(argc, argv.data()), program, args,
                                checkBenchOptions);
        case 3:
            return checkOutcome(demo::parseCommandLine(argc, argv.data()),
                                demo::parseCommandLine(argc, argv.data()), program, args,
                                checkDemoOptions);
        default:
            return checkOutcome(sim::parseCommandLine(argc, argv.data()),
                                sim::parseCommandLine(argc, argv.data()), program, args,
                                checkSimOptions);
    }
}

/// The fuzz input (see the file comment) as argv: program name first.
inline std::vector<std::string> cliArgsOf(const uint8_t* data, size_t size) {
    std::vector<std::string> args;
    args.emplace_back(kCliPrograms[size ? data[0] % kCliProgramCount : 0]);
    if (size <= 1) return args;
    const std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
    size_t start = 0;
    while (true) {
        const size_t nul = rest.find('\0', start);
        args.emplace_back(
            rest.substr(start, nul == std::string_view::npos ? rest.npos : nul - start));
        if (nul == std::string_view::npos) break;
        start = nul + 1;
    }
    return args;
}

inline std::string checkCliInput(const uint8_t* data, size_t size) {
    if (size == 0) return {};
    return checkCommandLine(data[0] % kCliProgramCount, cliArgsOf(data, size));
}

}  // namespace tarsus::fuzz
