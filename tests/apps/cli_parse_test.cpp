// The programs' command-line parsers (apps/<app>/<app>_cli.cpp), called directly: no
// process, no I/O. Properties over many random argument lists, checked by the same
// oracle as the fuzz target fuzz-cli (tests/fuzz/cli_oracle.h): no crash; either help,
// or accepted options in their documented ranges, or one line naming the flag. Then the
// fuzz-cli seed corpus and every saved reproducer, replayed without a fuzzer.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_oracle.h"
#include "tarsus/core/rng.h"

namespace {

using tarsus::Rng;
using tarsus::apps::CliAction;
using Args = std::vector<std::string>;

enum class Kind { kSwitch, kValue, kList };

struct Flag {
    std::string name;
    Kind kind;
    std::vector<std::string> good;  ///< values the program must accept
    std::vector<std::string> bad;   ///< values it must refuse, naming the flag
    bool required = false;          ///< the command line is invalid without it
};

struct Program {
    size_t index;                    ///< in kCliPrograms
    Args base;                       ///< a valid command line before the flags (subcommand...)
    std::vector<Flag> flags;         ///< flags of that command line
    std::vector<std::string> words;  ///< positionals and subcommands, for random lists
};

const std::vector<std::string> kNonFinite = {"nan", "NaN", "inf", "-inf", "1e999", "1e39"};

std::vector<std::string> join(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::vector<Program> programs() {
    std::vector<Program> p;
    // tarsus-terrain generate KIND ... --out FILE
    p.push_back(
        {0,
         {"generate", "hills"},
         {{"--seed", Kind::kValue, {"0", "7", "18446744073709551615"}, {"abc", "", "1.5"}},
          {"--size",
           Kind::kValue,
           {"1", "64", "0.5", "100000"},
           join(kNonFinite, {"0", "-1", "-0", "1e6", "100001", "abc", "", "1e-50"})},
          {"--cells",
           Kind::kValue,
           {"1", "256", "4096"},
           {"0", "-1", "4097", "99999999999", "abc", "", "nan", "2.5"}},
          {"--out", Kind::kValue, {"a.obj", "b.ply"}, {"t.txt", "obj", "", "a\nb.obj"}, true}},
         {"info", "generate", "flat", "playground", "unicorn", "m.obj"}});
    // tarsus-terrain info FILE ...
    p.push_back({0,
                 {"info", "mesh.obj"},
                 {{"--up", Kind::kValue, {"y", "z"}, {"x", "", "Y", "yz"}},
                  {"--scale",
                   Kind::kValue,
                   {"1", "0.01", "2", "1e30"},
                   join(kNonFinite, {"0", "-1", "abc", "", "1e-50"})}},
                 {"info", "generate", "m.obj", "FILE"}});
    p.push_back({1,
                 {},
                 {{"--quick", Kind::kSwitch, {}, {}},
                  {"--json", Kind::kValue, {"ik.json", ""}, {"a\nb", "\t"}},
                  {"--seed", Kind::kValue, {"0", "42", "18446744073709551615"}, {"abc", "", "2.5"}},
                  {"--filter", Kind::kValue, {"chain3", ""}, {"x\ry", "\x1b[31m"}}},
                 {"extra"}});
    const std::vector<std::string> bad_counts = {"0", "-1", "1000001", "abc", "", "1.5", "nan"};
    p.push_back({2,
                 {},
                 {{"--creatures", Kind::kList, {"1", "100", "10000", "1000000"}, bad_counts},
                  {"--threads", Kind::kList, {"1", "2"}, bad_counts},
                  {"--lod", Kind::kList, {"on", "off"}, {"maybe", "", "ON", "1"}},
                  {"--trajectories", Kind::kList, {"on", "off"}, {"yes", "", "Off"}},
                  {"--ik",
                   Kind::kList,
                   {"fabrik", "fabrik-unconstrained", "two-bone"},
                   {"ccd", "", "FABRIK"}},
                  {"--species", Kind::kValue, {"spider", "mixed", "ant"}, {"", "a\nb"}},
                  {"--spawn",
                   Kind::kValue,
                   {"spider", "ant", "my/c.json"},
                   {":3", "a:0", "a:lots", "a:1.5", "a:", "", "a:-2", "a\n"}},
                  {"--seconds",
                   Kind::kValue,
                   {"0.05", "2", "600"},
                   join(kNonFinite, {"0", "0.01", "-1", "601", "abc", ""})},
                  {"--budget",
                   Kind::kValue,
                   {"0", "20", "3600"},
                   join(kNonFinite, {"-1", "3601", "abc", ""})},
                  {"--seed", Kind::kValue, {"1", "99"}, {"abc", ""}},
                  {"--assets", Kind::kValue, {"assets"}, {"a\nb"}},
                  {"--quick", Kind::kSwitch, {}, {}},
                  {"--json", Kind::kValue, {"r.json"}, {"r\n.json"}},
                  {"--csv", Kind::kValue, {"r.csv"}, {"\tr.csv"}},
                  {"--plot", Kind::kValue, {"plots/"}, {"p\x7f"}}},
                 {"extra"}});
    p.push_back(
        {3,
         {},
         {{"--scene", Kind::kValue, {"assets/scenes/stairs.json"}, {"a\nb.json"}},
          {"--terrain", Kind::kValue, {"my-mesh.ply"}, {"m\r.ply"}},
          {"--keep-obstacles", Kind::kSwitch, {}, {}},
          {"--layout", Kind::kValue, {"layout.ini"}, {"l\n.ini"}},
          {"--reset-layout", Kind::kSwitch, {}, {}},
          {"--dump-ui", Kind::kValue, {"ui.json"}, {"u\t.json"}},
          {"--up", Kind::kValue, {"y", "z"}, {"x", ""}},
          {"--scale",
           Kind::kValue,
           {"0.01", "1", "100"},
           join(kNonFinite, {"0", "-1", "abc", "", "1e-50"})},
          {"--assets", Kind::kValue, {"assets"}, {"\n"}},
          {"--frames",
           Kind::kValue,
           {"1", "240", "1000000"},
           {"0", "-1", "1000001", "nan", "abc", ""}},
          {"--screenshot", Kind::kValue, {"shot.png"}, {"s\n.png"}},
          {"--spawn",
           Kind::kValue,
           {"spider:10", "centipede:2", "ant", "a:b:3", "x:100000"},
           {":3", "a:0", "a:100001", "a:lots", "a:1.5", "a:", "", "a:-2", "a\n:2"}},
          {"--select", Kind::kValue, {"0", "5"}, {"-2", "abc", ""}},
          {"--panel",
           Kind::kValue,
           {"gait", "spawn", "obstacles", "inspector", "log"},
           {"foo", "", "Gait"}},
          {"--width", Kind::kValue, {"64", "960", "8192"}, {"10", "63", "8193", "abc", "", "nan"}},
          {"--height", Kind::kValue, {"64", "540", "8192"}, {"0", "8193", "abc", ""}},
          {"--threads", Kind::kValue, {"0", "2", "256"}, {"-1", "257", "abc", ""}},
          {"--seed", Kind::kValue, {"1", "5"}, {"abc", ""}}},
         {"extra"}});
    p.push_back({4,
                 {},
                 {{"--scene", Kind::kValue, {"assets/scenes/playground.json"}, {"a\nb.json"}},
                  {"--spawn",
                   Kind::kValue,
                   {"spider", "ant:20", "my/c.json:2", "a:b:1000000"},
                   {"", "a\tb", ":2", "ant:0", "ant:1000001", "ant:x", "ant:"}},
                  {"--creature", Kind::kValue, {"spider", "my/c.json"}, {"", "a\tb"}},
                  {"--count",
                   Kind::kValue,
                   {"1", "20", "1000000"},
                   {"0", "-1", "1000001", "99999999999", "nan", "abc", ""}},
                  {"--gait", Kind::kValue, {"tripod"}, {"t\n"}},
                  {"--seconds",
                   Kind::kValue,
                   {"0", "30", "1000000"},
                   join(kNonFinite, {"-1", "1e7", "abc", ""})},
                  {"--dt",
                   Kind::kValue,
                   {"0.00001", "0.0166", "0.1"},
                   join(kNonFinite, {"0", "-1", "0.2", "1e-6", "abc", ""})},
                  {"--threads", Kind::kValue, {"1", "2", "4096"}, {"0", "-1", "4097", "abc", ""}},
                  {"--seed", Kind::kValue, {"0", "3", "18446744073709551615"}, {"abc", ""}},
                  {"--json", Kind::kValue, {"report.json"}, {"r\n.json"}},
                  {"--record", Kind::kValue, {"t.csv"}, {"\x01"}},
                  {"--assets", Kind::kValue, {"assets"}, {"a\rb"}},
                  {"--sample-every",
                   Kind::kValue,
                   {"0", "1", "1000000"},
                   join(kNonFinite, {"-1", "1e7", "abc", ""})},
                  {"--gltf", Kind::kValue, {"walk.glb", "w.gltf"}, {"", "w\t.glb"}},
                  {"--rig", Kind::kValue, {"spider.glb"}, {"", "r\x01.glb"}}},
                 {"extra"}});
    // tarsus-sim with --gltf (and --rig): the export's and the rig map's flags apply.
    p.push_back({4,
                 {"--gltf", "walk.glb", "--rig", "spider.glb"},
                 {{"--gltf-terrain", Kind::kSwitch, {}, {}},
                  {"--gltf-tolerance-mm",
                   Kind::kValue,
                   {"0", "0.5", "1000"},
                   join(kNonFinite, {"-1", "1001", "abc", ""})},
                  {"--gltf-fps",
                   Kind::kValue,
                   {"0", "30", "1000"},
                   join(kNonFinite, {"-1", "1001", "abc", ""})},
                  {"--rig-map", Kind::kValue, {"map.json"}, {"", "m\n.json"}},
                  {"--count", Kind::kValue, {"1", "100"}, {"0", "abc"}}},
                 {"extra"}});
    // tarsus-sim with --terrain: --up and --scale apply.
    p.push_back({4,
                 {"--terrain", "assets/terrains/stairs-8m.obj"},
                 {{"--up", Kind::kValue, {"y", "z"}, {"x", ""}},
                  {"--scale",
                   Kind::kValue,
                   {"0.01", "1", "100"},
                   join(kNonFinite, {"0", "-1", "abc", "", "1e-50"})},
                  {"--spawn", Kind::kValue, {"ant", "ant:5"}, {"", "ant:0"}},
                  {"--keep-obstacles", Kind::kSwitch, {}, {}}},
                 {"extra"}});
    return p;
}

/// Values of every sort, for the random lists.
const std::vector<std::string> kAnyValue = {"nan",
                                            "NaN",
                                            "-nan",
                                            "inf",
                                            "-inf",
                                            "infinity",
                                            "1e999",
                                            "-1e999",
                                            "1e39",
                                            "1e-50",
                                            "-1",
                                            "0",
                                            "-0",
                                            "1",
                                            "2",
                                            "64",
                                            "4096",
                                            "4097",
                                            "99999999999",
                                            "18446744073709551616",
                                            "-9223372036854775809",
                                            "0x10",
                                            "1.5",
                                            " 5",
                                            "5 ",
                                            "",
                                            "abc",
                                            "1,2",
                                            "1,,2",
                                            ",",
                                            "on",
                                            "off",
                                            "y",
                                            "z",
                                            "x",
                                            "spider:3",
                                            ":3",
                                            "a:",
                                            "--",
                                            "-",
                                            "-h",
                                            "\n",
                                            "a\tb",
                                            "\x1b",
                                            "t.obj",
                                            "t.ply",
                                            "t.txt",
                                            "fabrik",
                                            "two-bone",
                                            "gait",
                                            "=",
                                            "--seed=3",
                                            "--size=nan"};

std::string pick(Rng& rng, const std::vector<std::string>& v) {
    return v[rng.below(uint32_t(v.size()))];
}

std::string shown(const Args& args) {
    std::string s;
    for (const auto& a : args) s += "[" + tarsus::apps::escapeControl(a) + "] ";
    return s;
}

/// A random argument list: the program's flags, words and values of every sort, values
/// sometimes missing, sometimes glued with '='.
Args randomArgs(Rng& rng, const Program& p) {
    Args args = {tarsus::fuzz::kCliPrograms[p.index]};
    if (rng.below(3) == 0) {
        // Good values only (each flag at most once, the required ones always): these
        // must mostly be accepted.
        for (const auto& b : p.base) args.push_back(b);
        for (const Flag& f : p.flags) {
            if (!f.required && rng.below(2) == 0) continue;
            args.push_back(f.name);
            if (f.kind != Kind::kSwitch) args.push_back(pick(rng, f.good));
        }
        return args;
    }
    if (rng.below(3) != 0)
        for (const auto& b : p.base) args.push_back(b);
    const uint32_t n = rng.below(9);
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t what = rng.below(10);
        if (what == 0) {
            args.push_back(pick(rng, p.words));
        } else if (what == 1) {
            args.push_back(pick(rng, kAnyValue));
        } else {
            const Flag& f = p.flags[rng.below(uint32_t(p.flags.size()))];
            if (f.kind == Kind::kSwitch) {
                args.push_back(f.name);
                continue;
            }
            std::string value;
            const uint32_t v = rng.below(4);
            if (v == 0 && !f.good.empty())
                value = pick(rng, f.good);
            else if (v == 1 && !f.bad.empty())
                value = pick(rng, f.bad);
            else
                value = pick(rng, kAnyValue);
            if (f.kind == Kind::kList && rng.below(3) == 0)
                value += "," + (f.good.empty() ? std::string("1") : pick(rng, f.good));
            const uint32_t form = rng.below(8);
            if (form == 0) {
                args.push_back(f.name);  // value missing
            } else if (form == 1) {
                args.push_back(f.name + "=" + value);
            } else {
                args.push_back(f.name);
                args.push_back(value);
            }
        }
    }
    return args;
}

tarsus::apps::CliAction actionOf(size_t index, const Args& args, std::string* text) {
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    argv.push_back(nullptr);
    const int argc = int(args.size());
    switch (index) {
        case 0: {
            auto o = tarsus::terrain_app::parseCommandLine(argc, argv.data());
            *text = o.text;
            return o.action;
        }
        case 1: {
            auto o = tarsus::ik_bench::parseCommandLine(argc, argv.data());
            *text = o.text;
            return o.action;
        }
        case 2: {
            auto o = tarsus::bench::parseCommandLine(argc, argv.data());
            *text = o.text;
            return o.action;
        }
        case 3: {
            auto o = tarsus::demo::parseCommandLine(argc, argv.data());
            *text = o.text;
            return o.action;
        }
        default: {
            auto o = tarsus::sim::parseCommandLine(argc, argv.data());
            *text = o.text;
            return o.action;
        }
    }
}

uint64_t baseSeed() {
    // TARSUS_TEST_SEED=N explores other lists; unset, the same every run.
    const char* s = std::getenv("TARSUS_TEST_SEED");
    return s ? std::strtoull(s, nullptr, 10) : 1;
}

}  // namespace

TEST_CASE("random argument lists: help, valid options or one line naming the flag", "[apps][cli]") {
    for (const Program& p : programs()) {
        int accepted = 0, refused = 0;
        for (uint64_t seed = 0; seed < 1500; ++seed) {
            Rng rng(baseSeed() * 1000003 + p.index * 7919 + seed + p.base.size() * 104729);
            const Args args = randomArgs(rng, p);
            INFO(shown(args));
            CHECK(tarsus::fuzz::checkCommandLine(p.index, args) == "");
            std::string text;
            const CliAction a = actionOf(p.index, args, &text);
            accepted += a == CliAction::kRun;
            refused += a == CliAction::kError;
        }
        // Both outcomes must be common, or the lists test only one path.
        INFO(tarsus::fuzz::kCliPrograms[p.index] << ": " << accepted << " accepted, " << refused
                                                 << " refused");
        CHECK(accepted >= 50);
        CHECK(refused >= 50);
    }
}

TEST_CASE("one bad value among good ones is refused in one line naming its flag", "[apps][cli]") {
    for (const Program& p : programs()) {
        for (uint64_t seed = 0; seed < 400; ++seed) {
            Rng rng(baseSeed() * 31 + seed * 131 + p.index + p.base.size() * 17);
            Args args = {tarsus::fuzz::kCliPrograms[p.index]};
            for (const auto& b : p.base) args.push_back(b);
            std::vector<const Flag*> bad_candidates;
            for (const Flag& f : p.flags)
                if (!f.bad.empty()) bad_candidates.push_back(&f);
            const Flag& bad = *bad_candidates[rng.below(uint32_t(bad_candidates.size()))];
            // Good values for some other flags (each flag once: a repeat is its own error;
            // the required ones always), in random order, then the bad one.
            std::vector<const Flag*> good;
            for (const Flag& f : p.flags)
                if (&f != &bad && (f.required || rng.below(2) == 0)) good.push_back(&f);
            for (size_t i = good.size(); i > 1; --i)
                std::swap(good[i - 1], good[rng.below(uint32_t(i))]);
            for (const Flag* f : good) {
                args.push_back(f->name);
                if (f->kind != Kind::kSwitch) args.push_back(pick(rng, f->good));
            }
            const bool missing = rng.below(6) == 0;  // the flag last, without its value
            args.push_back(bad.name);
            if (!missing) args.push_back(pick(rng, bad.bad));
            INFO(shown(args));
            std::string text;
            const CliAction a = actionOf(p.index, args, &text);
            INFO(text);
            REQUIRE(a == CliAction::kError);
            CHECK(tarsus::fuzz::checkMessageLine(text, tarsus::fuzz::kCliPrograms[p.index]) == "");
            CHECK(text.find(bad.name) != std::string::npos);
        }
    }
}

TEST_CASE("good values are accepted and kept exactly", "[apps][cli]") {
    Rng rng(baseSeed() + 77);
    for (int i = 0; i < 300; ++i) {
        const int cells = 1 + int(rng.below(4096));
        const float size = rng.uniform(1e-3f, 1e5f);
        const uint64_t seed = rng.nextU64();
        const std::string size_s = std::to_string(size);
        Args args = {"tarsus-terrain",      "generate", "ramp", "--cells",
                     std::to_string(cells), "--size",   size_s, "--seed",
                     std::to_string(seed),  "--out",    "x.ply"};
        std::vector<const char*> argv;
        for (const auto& a : args) argv.push_back(a.c_str());
        const auto o = tarsus::terrain_app::parseCommandLine(int(argv.size()), argv.data());
        INFO(shown(args) << o.text);
        REQUIRE(o.run());
        CHECK(o.options.command == tarsus::terrain_app::Command::kGenerate);
        CHECK(o.options.cells == cells);
        CHECK(o.options.size_m == std::strtof(size_s.c_str(), nullptr));
        CHECK(o.options.seed == seed);
        CHECK(o.options.kind == tarsus::world::TerrainKind::kRamp);
    }
    for (int i = 0; i < 300; ++i) {
        std::vector<int> counts;
        std::string list;
        for (uint32_t k = 0, n = 1 + rng.below(5); k < n; ++k) {
            counts.push_back(1 + int(rng.below(1000000)));
            if (k > 0) list.push_back(',');
            list += std::to_string(counts.back());
        }
        const float seconds = rng.uniform(0.05f, 600.0f);
        const std::string seconds_s = std::to_string(seconds);
        Args args = {"tarsus-bench", "--creatures", list,    "--seconds",
                     seconds_s,      "--lod",       "on,off"};
        std::vector<const char*> argv;
        for (const auto& a : args) argv.push_back(a.c_str());
        const auto o = tarsus::bench::parseCommandLine(int(argv.size()), argv.data());
        INFO(shown(args) << o.text);
        REQUIRE(o.run());
        CHECK(o.options.counts == counts);
        CHECK(o.options.seconds == std::strtof(seconds_s.c_str(), nullptr));
        CHECK(o.options.lods == std::vector<bool>{true, false});
    }
    for (int i = 0; i < 300; ++i) {
        const int width = 64 + int(rng.below(8192 - 64 + 1));
        const int count = 1 + int(rng.below(100000));
        const int threads = int(rng.below(257));
        Args args = {"tarsus-demo",
                     "--width",
                     std::to_string(width),
                     "--spawn",
                     "beetle:" + std::to_string(count),
                     "--threads",
                     std::to_string(threads),
                     "--screenshot",
                     "s.png"};
        std::vector<const char*> argv;
        for (const auto& a : args) argv.push_back(a.c_str());
        const auto o = tarsus::demo::parseCommandLine(int(argv.size()), argv.data());
        INFO(shown(args) << o.text);
        REQUIRE(o.run());
        CHECK(o.options.width == width);
        CHECK(o.options.threads == threads);
        REQUIRE(o.options.spawns.size() == 1);
        CHECK(o.options.spawns[0].name == "beetle");
        CHECK(o.options.spawns[0].count == count);
        CHECK(o.options.frames == 120);  // a screenshot implies a headless run
    }
}

TEST_CASE("parseCommandLine: --help is help text listing every flag, for every program",
          "[apps][cli]") {
    for (const Program& p : programs()) {
        Args args = {tarsus::fuzz::kCliPrograms[p.index]};
        if (!p.base.empty() && p.base[0][0] != '-')
            args.push_back(p.base[0]);  // terrain: the subcommand's help
        args.push_back("--help");
        std::string text;
        REQUIRE(actionOf(p.index, args, &text) == CliAction::kHelp);
        for (const Flag& f : p.flags) {
            INFO(text);
            CHECK(text.find(f.name) != std::string::npos);
        }
    }
}

TEST_CASE("parseCommandLine: --version prints the program's name and the project's version",
          "[apps][cli]") {
    for (size_t index = 0; index < tarsus::fuzz::kCliProgramCount; ++index) {
        const std::string name = tarsus::fuzz::kCliPrograms[index];
        const std::string expected = name + " " + TARSUS_VERSION_STRING + "\n";
        for (const Args& args : {Args{name, "--version"}, Args{name, "--help", "--version"}}) {
            std::string text;
            const CliAction action = actionOf(index, args, &text);
            INFO(name << " " << args.back() << ": " << text);
            CHECK(action == CliAction::kHelp);
            if (args.size() == 2) CHECK(text == expected);
            CHECK(tarsus::fuzz::checkCommandLine(index, args).empty());
        }
        std::string help;
        REQUIRE(actionOf(index, {name, "--help"}, &help) == CliAction::kHelp);
        CHECK(help.find("--version") != std::string::npos);
    }
}

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> fuzzInputs(const std::string& kind) {
    std::vector<fs::path> files;
    const fs::path dir = fs::path(TARSUS_SOURCE_DIR) / "tests" / "fuzz" / kind / "fuzz-cli";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename().string().front() != '.')
            files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

std::string readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

TEST_CASE("fuzz-cli corpus and reproducers replayed through the parsers", "[apps][cli][fuzz]") {
    const auto seeds = fuzzInputs("corpus");
    std::vector<int> per_program(tarsus::fuzz::kCliProgramCount, 0), accepted = per_program;
    std::vector<fs::path> all = seeds;
    const auto repro = fuzzInputs("regressions");
    all.insert(all.end(), repro.begin(), repro.end());
    for (const fs::path& p : all) {
        const std::string bytes = readBytes(p);
        INFO(p.filename().string());
        const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
        CHECK(tarsus::fuzz::checkCliInput(data, bytes.size()) == "");
        if (bytes.empty()) continue;
        const size_t index = data[0] % tarsus::fuzz::kCliProgramCount;
        std::string text;
        per_program[index]++;
        accepted[index] +=
            actionOf(index, tarsus::fuzz::cliArgsOf(data, bytes.size()), &text) == CliAction::kRun;
    }
    // The seed corpus is part of the tree: each program needs seeds, some of them valid
    // (or the fuzzer would explore error paths only).
    for (size_t i = 0; i < tarsus::fuzz::kCliProgramCount; ++i) {
        INFO(tarsus::fuzz::kCliPrograms[i]);
        CHECK(per_program[i] >= 3);
        CHECK(accepted[i] >= 1);
    }
}
