// Fuzz target: world::loadMesh on any bytes, the first byte choosing the extension and
// up axis (fuzz::checkMeshInput in oracles.h).
#include "fuzz_main.h"
#include "oracles.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    tarsus::fuzz::quietLogs();
    tarsus::fuzz::trapOn(tarsus::fuzz::checkMeshInput(data, size));
    return 0;
}
