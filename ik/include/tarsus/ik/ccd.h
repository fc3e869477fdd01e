#pragma once
// Cyclic Coordinate Descent on a single chain, with the same joint constraints as FABRIK.

#include "tarsus/ik/chain.h"

namespace tarsus::ik {

struct CcdSettings {
    /// Upper bound on sweeps (tip to root, one rotation per joint), >= 1. default 50
    int max_iterations = 50;
    /// Distance end effector ↔ target at which the solve stops, > 0. unit: meter. default 1e-4
    float tolerance_m = 1e-4f;
    /// Largest rotation of one joint in one step, in (0, pi]; smaller values damp
    /// CCD's tendency to curl the tip first. unit: radian. default pi (no limit)
    float max_angle_rad = kPi;
    /// Stop when a sweep improves the error by less than this fraction of the
    /// tolerance, >= 0; 0 disables it. default 1e-3
    float min_progress_fraction = 1e-3f;
};

/// Solves `chain` toward `target_ws` by CCD (Wang & Chen 1991): from the tip to the
/// root, each joint turns its sub-chain so that the end effector points at the target.
/// Hinges turn about their axis within range; other joints turn by the shortest arc,
/// then their direction is projected into the limits and twist clamped. Warm-starts
/// from the current pose; frames_ws is kept up to date when given. No allocation.
SolveResult solveCcd(const CcdSettings& settings, const ChainView& chain, const vec3& target_ws);

}  // namespace tarsus::ik
