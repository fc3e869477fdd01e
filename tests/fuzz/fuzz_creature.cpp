// Fuzz target: scene::parseCreature on any bytes, checked by fuzz::checkCreatureText (oracles.h).
#include "fuzz_main.h"
#include "oracles.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    tarsus::fuzz::quietLogs();
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    tarsus::fuzz::trapOn(tarsus::fuzz::checkCreatureText(text, "fuzz/creature.json"));
    return 0;
}
