#pragma once
// The Jacobian family on chains and trees: transpose, SVD pseudo-inverse, damped least
// squares and selectively damped least squares (Buss & Kim 2005).
//
// Model: every bone is a ball joint at its start, with three rotational degrees of
// freedom about the world axes, so the Jacobian of E effectors over B bones is
// 3E × 3B with columns axis × (effector - pivot). Chains may carry constraints: after
// every step the chain is projected into its limits by the FABRIK forward pass (a
// projected-gradient scheme). Trees are unconstrained.

#include <memory>

#include "tarsus/ik/chain.h"
#include "tarsus/ik/tree.h"

namespace tarsus::ik {

enum class JacobianMethod : uint8_t {
    kTranspose,           ///< Δθ = α Jᵀe, α = ⟨e, JJᵀe⟩ / |JJᵀe|² (Buss 2004)
    kPseudoInverse,       ///< Δθ = J⁺e by SVD; singular values below the threshold are zero
    kDampedLeastSquares,  ///< Δθ = Jᵀ(JJᵀ + λ²I)⁻¹e
    kSelectivelyDamped,   ///< SDLS: damping per singular vector (Buss & Kim 2005)
};

/// "jacobian_transpose", "pseudo_inverse", "dls", "sdls".
const char* toString(JacobianMethod method);

struct JacobianSettings {
    JacobianMethod method = JacobianMethod::kDampedLeastSquares;  ///< default DLS
    /// Upper bound on Jacobian steps, >= 1. default 100
    int max_iterations = 100;
    /// Largest distance effector ↔ target at which the solve stops, > 0. unit: meter. default 1e-4
    float tolerance_m = 1e-4f;
    /// DLS damping λ, >= 0. unit: meter. default 0.05
    float damping_m = 0.05f;
    /// Pseudo-inverse: singular values below this fraction of the largest are treated
    /// as zero, in [0, 1). default 1e-3
    float singular_threshold = 1e-3f;
    /// Each effector's error is clamped to this length before a step (target clamping,
    /// Buss & Kim's D_max), > 0; 0 = auto (a fifth of the reach). unit: meter. default 0
    float max_target_step_m = 0.0f;
    /// Largest joint change per step (largest absolute component of Δθ; SDLS's γ_max), > 0.
    /// unit: radian. default pi/4
    float max_joint_step_rad = kPi / 4.0f;
    /// Stop when a step improves the error by less than this fraction of the tolerance,
    /// >= 0; 0 disables it. default 1e-3
    float min_progress_fraction = 1e-3f;
};

/// Matrices and scratch for the Jacobian solvers, owned by the caller. reserve() sizes
/// it for a model (joints, effectors); a solve on a model of another size resizes it
/// once (allocates), a solve on the same size never allocates. Not thread-safe: one
/// workspace per thread.
class JacobianWorkspace {
public:
    JacobianWorkspace();
    ~JacobianWorkspace();
    JacobianWorkspace(JacobianWorkspace&&) noexcept;
    JacobianWorkspace& operator=(JacobianWorkspace&&) noexcept;

    /// Sizes for a model of `joints` joints (a chain of N bones has N+1) and `effectors`
    /// end effectors.
    void reserve(size_t joints, size_t effectors);

    struct Impl;

private:
    friend Impl& implOf(JacobianWorkspace&);
    std::unique_ptr<Impl> impl_;
};

/// One chain, one target. Warm-starts from the current pose; frames_ws is recovered
/// (constrained: projected) when given.
SolveResult solveJacobian(const JacobianSettings& settings, const ChainView& chain,
                          const vec3& target_ws, JacobianWorkspace& workspace);

/// A tree, one target per effector (targets_ws.size() == tree.effectors.size()).
/// error_m is the largest effector error.
SolveResult solveJacobian(const JacobianSettings& settings, const TreeView& tree,
                          std::span<const vec3> targets_ws, JacobianWorkspace& workspace);

}  // namespace tarsus::ik
