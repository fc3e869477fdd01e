#pragma once
// Helpers shared by the io tests: a scratch folder per test run and the source tree.

#include <unistd.h>

#include <filesystem>
#include <string>

#include "tarsus/core/rng.h"

namespace tarsus::scene::test {

inline std::filesystem::path scratchDir(const std::string& tag) {
    auto dir = std::filesystem::temp_directory_path() /
               ("tarsus-io-test-" + tag + "-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir;
}

inline std::string sourcePath(const std::string& relative) {
    return std::string(TARSUS_SOURCE_DIR) + "/" + relative;
}

/// True when `s` holds `part`; used with CAPTURE so that failures show the message.
inline bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

}  // namespace tarsus::scene::test
