#include "tarsus/locomotion/lod.h"

#include <algorithm>
#include <cmath>

namespace tarsus::loco {

const char* lodName(LodLevel level) {
    switch (level) {
        case LodLevel::kFull: return "full";
        case LodLevel::kReduced: return "reduced";
        case LodLevel::kCoarse: return "coarse";
        case LodLevel::kOffscreen: return "offscreen";
    }
    return "unknown";
}

LodLevel selectLod(const LodSettings& s, LodLevel current, float distance_m) {
    if (!s.enabled) return LodLevel::kFull;
    if (!std::isfinite(distance_m)) return LodLevel::kOffscreen;
    const float h = std::max(0.0f, s.hysteresis_m);
    // Upper threshold of each level (the distance beyond which it becomes coarser).
    const float upper[3] = {s.full_m, std::max(s.full_m, s.reduced_m),
                            std::max({s.full_m, s.reduced_m, s.coarse_m})};
    // The level without hysteresis.
    int raw = 3;
    for (int i = 0; i < 3; ++i)
        if (distance_m <= upper[i]) {
            raw = i;
            break;
        }
    const int cur = int(current);
    if (raw > cur) {
        // Coarser only once past the current level's threshold by the hysteresis.
        int lvl = cur;
        while (lvl < 3 && distance_m > upper[lvl] + h) ++lvl;
        return LodLevel(lvl);
    }
    if (raw < cur) {
        // Finer only once inside the finer level's threshold by the hysteresis.
        int lvl = cur;
        while (lvl > 0 && distance_m < upper[lvl - 1] - h) --lvl;
        return LodLevel(lvl);
    }
    return current;
}

}  // namespace tarsus::loco
