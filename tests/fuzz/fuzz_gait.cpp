// Fuzz target: scene::parseGait on any bytes, checked by fuzz::checkGaitText (oracles.h).
#include "fuzz_main.h"
#include "oracles.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    tarsus::fuzz::quietLogs();
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    tarsus::fuzz::trapOn(tarsus::fuzz::checkGaitText(text, "fuzz/gait.json"));
    return 0;
}
