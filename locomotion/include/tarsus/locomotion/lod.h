#pragma once
// Level of detail by camera distance, with hysteresis; what each level does:
//   full      all candidates, trajectory tests        | constrained FABRIK every frame
//   reduced   fewer candidates, no detours            | as full
//   coarse    nominal footprint plus one ray          | fewer iterations (or two-bone),
//                                                     | every other frame, interpolated
//   off-screen  none                                  | none: body motion only

#include <cstdint>

namespace tarsus::loco {

enum class LodLevel : uint8_t { kFull = 0, kReduced = 1, kCoarse = 2, kOffscreen = 3 };

/// Name for reports and debug text: "full", "reduced", "coarse", "offscreen".
const char* lodName(LodLevel level);

struct LodSettings {
    bool enabled = false;     ///< false: every creature at full detail. default false
    float full_m = 15.0f;     ///< full detail up to this camera distance. unit: meter
    float reduced_m = 40.0f;  ///< reduced up to this distance. unit: meter; >= full_m
    float coarse_m = 100.0f;  ///< coarse up to this; beyond it, off-screen. unit: meter
    /// A level changes only once the distance is this far past a threshold. unit: m; >= 0
    float hysteresis_m = 2.0f;
};

/// The level for a creature at `distance_m` from the camera that had `current` last
/// frame: it moves to a coarser level only beyond threshold + hysteresis and to a
/// finer one only below threshold - hysteresis. Disabled settings give kFull.
LodLevel selectLod(const LodSettings& settings, LodLevel current, float distance_m);

}  // namespace tarsus::loco
