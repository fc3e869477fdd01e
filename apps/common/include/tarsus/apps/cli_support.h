#pragma once
// Shared by the programs' command-line parsers (apps/<app>/<app>_cli.cpp): the outcome
// of parsing (run with these options, print this help, or refuse with one line), and
// a CLI11 driver that turns argv into that outcome WITHOUT any I/O: no printing, no file
// access, no exit. main() prints and exits; the fuzz target tests/fuzz/fuzz_cli.cpp and
// tests/apps/cli_parse_test.cpp call the parsers directly.
//
// The promise on every argument list: never a crash, a hang or undefined behaviour;
// either the options (every number finite and in its documented range, every name
// known, every list parsed) or help text (exit 0) or ONE line "PROGRAM: ..." naming the
// flag (exit 2). Arguments echoed in a message have their control characters escaped.

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tarsus/version.h"

namespace tarsus::apps {

enum class CliAction {
    kRun,    ///< run the program with `options`
    kHelp,   ///< print `text` (help or usage) on stdout, exit 0
    kError,  ///< print `text` (one line, no newline) on stderr, exit 2
};

template <class Options>
struct CliOutcome {
    CliAction action = CliAction::kError;
    Options options{};  ///< meaningful when action == kRun
    std::string text;   ///< the help text, or the one-line error "PROGRAM: ..."

    bool run() const { return action == CliAction::kRun; }
};

/// The exit status main() returns for a help or an error outcome.
constexpr int kCliHelpExit = 0;
constexpr int kCliErrorExit = 2;

/// main()'s side of a parse: prints the help (stdout) or the one-line error (stderr) and
/// returns the exit status to return, or -1 when the program should run.
///   const auto cli = parseCommandLine(argc, argv);
///   if (const int status = apps::finishCli(cli); status >= 0) return status;
template <class Options>
int finishCli(const CliOutcome<Options>& cli) {
    if (cli.action == CliAction::kHelp) {
        std::fputs(cli.text.c_str(), stdout);
        return kCliHelpExit;
    }
    if (cli.action == CliAction::kError) {
        std::fprintf(stderr, "%s\n", cli.text.c_str());  // one line
        return kCliErrorExit;
    }
    return -1;
}

/// What every program's --version prints: "PROGRAM VERSION" ("tarsus-sim 0.1.0"), the
/// version of project(VERSION) in the top-level CMakeLists.txt.
inline std::string versionText(const std::string& program) {
    return program + " " + TARSUS_VERSION_STRING;
}

/// Adds --version to a program's parser: parseWithCli turns it into a kHelp outcome whose
/// text is versionText(program) and a newline.
inline void addVersionFlag(CLI::App& app, const std::string& program) {
    app.set_version_flag("--version", versionText(program), "print the version and exit");
}

/// `text` with every control character (newline, tab, escape...) written as \n, \t,
/// \xNN, so that an argument echoed in a message cannot split it over lines.
inline std::string escapeControl(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (u >= 0x20 && u != 0x7f) {
            out.push_back(c);
        } else if (c == '\n') {
            out += "\\n";
        } else if (c == '\r') {
            out += "\\r";
        } else if (c == '\t') {
            out += "\\t";
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(u));
            out += buf;
        }
    }
    return out;
}

/// True when `text` has a control character (see escapeControl).
inline bool hasControl(std::string_view text) {
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f) return true;
    }
    return false;
}

/// A refusal of `flag`'s value, raised from a parser's validation step (caught by
/// parseWithCli and turned into "PROGRAM: FLAG: what").
inline CLI::ValidationError refuse(const std::string& flag, const std::string& what) {
    return CLI::ValidationError(flag, what);
}

/// Throws unless `value` is finite ("--flag: must be a finite number, got nan").
/// CLI11's Range and PositiveNumber checks let NaN through (every comparison with NaN is
/// false), and PositiveNumber lets inf through.
inline void requireFinite(const std::string& flag, double value) {
    if (!std::isfinite(value)) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "must be a finite number, got %g", value);
        throw refuse(flag, buf);
    }
}

/// Throws if `value` has a control character (names and paths are echoed in the
/// programs' later messages, which must stay one line; the file loaders refuse them too).
inline void requireNoControl(const std::string& flag, const std::string& value) {
    if (hasControl(value))
        throw refuse(flag, "must not contain control characters (tab, newline...), got \"" +
                               escapeControl(value) + "\"");
}

/// Add with ->check(apps::notEmpty()) to numeric options: CLI11 converts an empty
/// argument ("--seed ''") to 0 without a word. No description: the help is unchanged.
inline CLI::Validator notEmpty() {
    return CLI::Validator(
        [](std::string& value) -> std::string {
            return value.empty() ? "expected a value, got an empty argument" : std::string();
        },
        "", "NOT_EMPTY");
}

/// CLI11's "The following argument was not expected: ..." joins the arguments with
/// spaces, so an empty one disappears: the same message with empty arguments shown "".
inline std::string extrasMessage(const CLI::App& app, const std::string& fallback) {
    const std::vector<std::string> extras = app.remaining(true);  // subcommands' too
    if (extras.empty()) return fallback;
    std::string text = extras.size() > 1 ? "The following arguments were not expected:"
                                         : "The following argument was not expected:";
    for (const std::string& extra : extras) text += " " + (extra.empty() ? "\"\"" : extra);
    return text;
}

/// Parses argv with `app` (its options bound to fields of `options`), then runs
/// `validate(options)`, which may throw CLI::ParseError (see refuse()) to refuse a value.
/// argv[0], when present, names the program in the help text as CLI11 does.
template <class Options, class Validate>
CliOutcome<Options> parseWithCli(CLI::App& app, Options& options, const std::string& program,
                                 int argc, const char* const* argv, Validate validate) {
    CliOutcome<Options> outcome;
    std::vector<std::string> args;  // CLI11 wants them reversed
    if (argc > 1 && argv != nullptr) {
        args.reserve(static_cast<size_t>(argc - 1));
        for (int i = argc - 1; i > 0; --i) args.emplace_back(argv[i] ? argv[i] : "");
    }
    app.name(argc > 0 && argv != nullptr && argv[0] != nullptr ? std::string(argv[0]) : program);
    try {
        app.parse(std::move(args));
        validate(options);
    } catch (const CLI::CallForHelp&) {
        outcome.action = CliAction::kHelp;
        outcome.text = app.help();
        return outcome;
    } catch (const CLI::CallForAllHelp&) {
        outcome.action = CliAction::kHelp;
        outcome.text = app.help("", CLI::AppFormatMode::All);
        return outcome;
    } catch (const CLI::CallForVersion& e) {
        outcome.action = CliAction::kHelp;
        outcome.text = std::string(e.what()) + "\n";
        return outcome;
    } catch (const CLI::ExtrasError& e) {
        outcome.action = CliAction::kError;
        outcome.text = program + ": " + escapeControl(extrasMessage(app, e.what()));
        return outcome;
    } catch (const CLI::ParseError& e) {
        outcome.action = CliAction::kError;
        std::string what = e.what();
        if (what.empty()) what = e.get_name();
        outcome.text = program + ": " + escapeControl(what);
        return outcome;
    }
    outcome.action = CliAction::kRun;
    outcome.options = std::move(options);
    return outcome;
}

}  // namespace tarsus::apps
