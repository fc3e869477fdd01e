#pragma once
// FABRIK entry points for callers that validated their input once (the leg handle).

#include "tarsus/ik/fabrik.h"

namespace tarsus::ik::detail {

/// The settings checks of solveFabrik (iterations >= 1, tolerance > 0, progress >= 0).
bool isValidSettings(const FabrikSettings& settings);

/// solveFabrik without validation: `chain` must satisfy isValid and `target_ws` be finite.
SolveResult solveFabrikUnchecked(const FabrikSettings& settings, const ChainView& chain,
                                 const vec3& target_ws);

}  // namespace tarsus::ik::detail
