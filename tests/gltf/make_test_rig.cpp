// Writes the test rig of test_rig.h (and its map) for the tarsus-sim --rig smoke test:
//   tarsus-gltf-test-rig OUT.glb OUT.map.json
#include <cstdio>

#include "tarsus/core/atomic_file.h"
#include "test_rig.h"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: tarsus-gltf-test-rig OUT.glb OUT.map.json\n");
        return 2;
    }
    const std::string bytes = tarsus::gltf::test::testRigGlb();
    if (bytes.empty()) {
        std::fprintf(stderr, "tarsus-gltf-test-rig: tinygltf could not write the rig\n");
        return 1;
    }
    for (const auto& [path, text] : {std::pair<std::string, std::string>{argv[1], bytes},
                                     {argv[2], tarsus::gltf::test::testRigMapJson()}})
        if (auto st = tarsus::writeFileAtomic(path, text); !st) {
            std::fprintf(stderr, "tarsus-gltf-test-rig: %s\n", st.error().c_str());
            return 1;
        }
    return 0;
}
