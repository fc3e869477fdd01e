#pragma once
// tarsus-ik-bench's command line, parsed without I/O (see tarsus/apps/cli_support.h):
//   tarsus-ik-bench [--quick] [--json FILE] [--seed N] [--filter TEXT]

#include <cstdint>
#include <string>

#include "tarsus/apps/cli_support.h"

namespace tarsus::ik_bench {

struct Options {
    bool quick = false;     ///< a small subset that runs in a few seconds
    std::string json_path;  ///< empty: no JSON (no control characters)
    uint64_t seed = 1;
    std::string filter;  ///< run only the cases whose name contains it (no control characters)
};

inline constexpr const char* kProgram = "tarsus-ik-bench";

apps::CliOutcome<Options> parseCommandLine(int argc, const char* const* argv);

}  // namespace tarsus::ik_bench
