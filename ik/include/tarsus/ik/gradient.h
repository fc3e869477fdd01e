#pragma once
// Finite-difference gradient descent on a chain, for comparison with the other solvers.

#include "tarsus/ik/chain.h"

namespace tarsus::ik {

struct GradientSettings {
    /// Upper bound on descent steps, >= 1. default 1000
    int max_iterations = 1000;
    /// Distance end effector ↔ target at which the solve stops, > 0. unit: meter. default 1e-4
    float tolerance_m = 1e-4f;
    /// Initial step β on the gradient of ½|e|², > 0. unit: radian per square meter. default 10
    float initial_step = 10.0f;
    /// Step growth after an accepted step (Adapt(β)), > 1. default 1.2
    float step_growth = 1.2f;
    /// Step shrink after a rejected step, in (0, 1). default 0.5
    float step_shrink = 0.5f;
    /// Finite-difference delta as a fraction of the current error over the reach
    /// (Adapt(δ)): δ = clamp(delta_scale · error / reach, min_delta_rad, max_delta_rad).
    /// > 0. default 0.1
    float delta_scale = 0.1f;
    float min_delta_rad = 1e-5f;  ///< smallest δ, > 0. unit: radian. default 1e-5
    float max_delta_rad = 1e-2f;  ///< largest δ, >= min_delta_rad. unit: radian. default 1e-2
    /// Largest joint change per step (largest component), > 0. unit: radian. default pi/8
    float max_joint_step_rad = kPi / 8.0f;
};

/// Minimises ½|end effector - target|² over the chain's ball-joint rotations (three
/// world-axis angles per bone) by gradient descent, the gradient taken by central
/// finite differences (each perturbation is one rotation of the end effector about a
/// joint, so a gradient costs O(N)). The step adapts like a "bold driver": it grows
/// after a step that lowers the error and halves (the step is not taken) after one that
/// does not; the difference delta follows the error. Constrained chains are projected
/// into their limits after each step. No allocation.
SolveResult solveGradientDescent(const GradientSettings& settings, const ChainView& chain,
                                 const vec3& target_ws);

}  // namespace tarsus::ik
