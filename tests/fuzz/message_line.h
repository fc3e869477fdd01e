#pragma once
// The one-line message promise (docs/reliability.md), shared by oracles.h (loaders) and
// cli_oracle.h (command lines).

#include <string>

namespace tarsus::fuzz {

/// "" when `message` is one line "LABEL: something", else what is wrong with it.
inline std::string checkMessageLine(const std::string& message, const std::string& label) {
    if (message.rfind(label + ": ", 0) != 0)
        return "message does not start with \"" + label + ": \": " + message;
    if (message.size() <= label.size() + 2) return "message has no text after the label";
    if (message.find_first_of("\r\n") != std::string::npos)
        return "message is not one line: " + message;
    return {};
}

}  // namespace tarsus::fuzz
