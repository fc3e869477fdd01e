#pragma once
// FABRIK entry points for callers that validated their input once (the leg handle).

#include "tarsus/ik/fabrik.h"

namespace tarsus::ik::detail {

/// The settings checks of solveFabrik (iterations >= 1, tolerance > 0, progress >= 0).
/// Inline: the leg handle runs it on every solve.
inline bool isValidSettings(const FabrikSettings& settings) {
    return settings.max_iterations >= 1 && settings.tolerance_m > 0.0f &&
           isFinite(settings.tolerance_m) && settings.min_progress_fraction >= 0.0f;
}

/// solveFabrik without validation: `chain` must satisfy isValid and `target_ws` be finite.
SolveResult solveFabrikUnchecked(const FabrikSettings& settings, const ChainView& chain,
                                 const vec3& target_ws);

}  // namespace tarsus::ik::detail
