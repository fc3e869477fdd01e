#pragma once
// FABRIK (Forward And Backward Reaching Inverse Kinematics, Aristidou & Lasenby 2011)
// on a single chain, with optional joint constraints, bend hint and rotation recovery.
// The solve works in place on the ChainView and allocates nothing.

#include "tarsus/ik/chain.h"

namespace tarsus::ik {

struct FabrikSettings {
    /// Upper bound on backward+forward passes, >= 1. default 10
    int max_iterations = 10;
    /// Distance end effector ↔ target at which the solve stops, > 0. unit: meter. default 1e-4
    float tolerance_m = 1e-4f;
    /// Stop early when an iteration improves the error by less than this fraction of
    /// the tolerance (the chain is stuck against its limits), >= 0; 0 disables it.
    /// default 1e-3
    float min_progress_fraction = 1e-3f;
};

/// Solves `chain` so that its end effector reaches `target_ws` (world, meter).
/// - Warm start: starts from the current joints_ws (and frames_ws); returns with 0
///   iterations when the end effector is already within tolerance.
/// - Unreachable targets (farther from the root than the chain's length) stretch the
///   chain toward the target; status kUnreachable.
/// - With constraints, every bone direction is projected into its limits in each forward
///   pass and frames_ws is updated by rotation recovery; without constraints, frames_ws
///   (if given) is recovered once at the end.
/// - With use_pole, interior joints are first rotated about the line through their
///   neighbours toward pole_ws (this does not move the end effector).
SolveResult solveFabrik(const FabrikSettings& settings, const ChainView& chain,
                        const vec3& target_ws);

/// Analytic 3D two-bone solve (N must be 2), for level of detail: law of cosines, the
/// knee in the plane through root, target and pole_ws (or the current knee when
/// use_pole is false). With constraints, each bone direction is then projected into its
/// limits (the target may then be missed; status kIterationLimit). Frames are recovered
/// when frames_ws is given. iterations is 1.
SolveResult solveTwoBone(const ChainView& chain, const vec3& target_ws);

}  // namespace tarsus::ik
