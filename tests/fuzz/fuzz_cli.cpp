// Fuzz target: every program's command-line parser (apps/<app>/<app>_cli.cpp). Byte 0
// picks the program, the rest split on NUL bytes is argv[1..]; checked by
// fuzz::checkCliInput (cli_oracle.h).
#include "cli_oracle.h"
#include "fuzz_main.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    tarsus::fuzz::quietLogs();
    tarsus::fuzz::trapOn(tarsus::fuzz::checkCliInput(data, size));
    return 0;
}
