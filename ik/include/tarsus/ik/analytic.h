#pragma once
// Closed-form planar solvers: one bone and two bones in 2D, both elbow solutions.
// (The 3D two-bone solver with a pole vector is solveTwoBone in fabrik.h.)

#include <array>

#include "tarsus/ik/chain.h"

namespace tarsus::ik {

/// A planar one-bone pose. Angles are counter-clockwise from +X. unit: radian
struct OneBone2d {
    SolveResult result;  ///< kReached when |target| == length within tolerance, else kUnreachable
    float angle_rad = 0.0f;  ///< bone angle, in (-pi, pi]
};

/// A planar two-bone pose: root angle from +X, elbow angle relative to the first bone,
/// both counter-clockwise. unit: radian
struct TwoBonePose2d {
    float root_rad = 0.0f;   ///< in (-pi, pi]
    float elbow_rad = 0.0f;  ///< in [-pi, pi]
};

struct TwoBone2d {
    /// kReached, or kUnreachable (stretched, or fully folded when the target is closer
    /// than |l1 - l2|); kInvalidInput for non-finite or negative input.
    SolveResult result;
    /// [0]: elbow bent counter-clockwise (elbow_rad >= 0); [1]: the mirror solution.
    std::array<TwoBonePose2d, 2> solutions{};
};

/// Points one bone of `length_m` (>= 0) from the origin at `target` (meter).
/// `tolerance_m` (> 0, default 1e-4 m) decides kReached.
OneBone2d solveOneBone2d(float length_m, const vec2& target, float tolerance_m = 1e-4f);

/// Law of cosines for bones `l1_m`, `l2_m` (>= 0) rooted at the origin.
TwoBone2d solveTwoBone2d(float l1_m, float l2_m, const vec2& target, float tolerance_m = 1e-4f);

/// End effector of a planar two-bone pose (forward kinematics), for checks.
vec2 twoBoneEnd2d(float l1_m, float l2_m, const TwoBonePose2d& pose);

}  // namespace tarsus::ik
