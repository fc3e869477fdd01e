#pragma once
// The one spawn syntax of tarsus-sim, tarsus-demo and tarsus-bench: `--spawn NAME[:COUNT]`,
// repeatable. NAME is a shipped creature name (assets/creatures/NAME.json) or a creature
// file; COUNT, when given, is a whole number in [1, max_count]. The last ':' splits, so a
// file name may hold colons only when a COUNT follows ("a:b.json:3"). No I/O here: the
// programs check the names against the file system later.

#include <string>

#include "tarsus/apps/cli_support.h"

namespace tarsus::apps {

/// One --spawn argument.
struct SpawnArg {
    std::string name;  ///< creature name or file; non-empty, no control characters
    int count = 0;     ///< COUNT as given, in [1, max_count]; 0 when the argument had none
    std::string text;  ///< the argument as the user wrote it, for messages
};

/// Help text shared by the three programs (each appends what COUNT defaults to).
inline constexpr const char* kSpawnHelp =
    "NAME[:COUNT]: COUNT creatures NAME (a shipped creature name, or a creature .json file); "
    "repeatable";

/// Parses one --spawn argument; throws (see refuse()) "--spawn TEXT: ..." on a bad one.
inline SpawnArg parseSpawnArg(const std::string& text, int max_count) {
    const std::string flag = "--spawn " + escapeControl(text);
    if (hasControl(text))
        throw refuse("--spawn", "must not contain control characters (tab, newline...), got \"" +
                                    escapeControl(text) + "\"");
    SpawnArg out;
    out.text = text;
    out.name = text;
    const size_t colon = text.rfind(':');
    const std::string expected =
        "expected NAME[:COUNT] with a whole COUNT in 1.." + std::to_string(max_count);
    if (colon != std::string::npos) {
        out.name = text.substr(0, colon);
        const std::string digits = text.substr(colon + 1);
        if (digits.empty() || digits.size() > 9 ||
            digits.find_first_not_of("0123456789") != std::string::npos)
            throw refuse(flag, expected);
        out.count = std::stoi(digits);
        if (out.count < 1 || out.count > max_count) throw refuse(flag, expected);
    }
    if (out.name.empty()) throw refuse(flag, "expected NAME[:COUNT]: the NAME is missing");
    return out;
}

}  // namespace tarsus::apps
