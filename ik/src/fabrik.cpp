// FABRIK on a single chain.
//
// Design note. FABRIK (Aristidou & Lasenby, "FABRIK: a fast, iterative solver for the
// inverse kinematics problem", Graphical Models 73(5), 2011) works on positions only:
// a backward pass pins the end effector to the target and walks to the root, placing
// each joint on the line to its old position at the bone's length; a forward pass pins
// the root back and walks out again. Lengths are preserved exactly by construction.
//
// - Unreachable targets: when |target - root| >= chain length the unconstrained answer
//   is closed form, a straight chain toward the target (one "iteration").
// - Constraints (Aristidou, Chrysanthou & Lasenby, "Extending FABRIK with model
//   constraints", CAVW 27(1), 2016): in the forward pass each new bone direction is
//   expressed in its parent's freshly updated frame and projected into the joint's
//   limits (hinge plane and range; circular cone; elliptical cone by radial projection
//   of the swing vector). The backward pass applies hinge limits (and cones about the
//   straight continuation) in reverse, each bone relative to its child, as in the 2016
//   paper; the forward pass has the last word, so the returned pose always satisfies
//   the limits.
// - Rotation recovery: a bone's new local rotation is the shortest rotation from its
//   old direction to its new one, both in parent space (axis A×B, angle acos A·B),
//   applied to the old local rotation. Twist is thereby kept and frames never flip;
//   hinges rotate about their own axis, so they stay exact hinges. Twist limits clamp
//   the swing-twist decomposition.
// - Look-ahead twist: a hinge can only bend in its plane, which its parent's twist
//   orients. When bone i+1 is a hinge and bone i is not, the forward pass turns bone i
//   about its own axis (within its twist limits) so that the child's hinge plane holds
//   the child's wanted direction. Without it, twist-keeping recovery would never use
//   the twist freedom and many hinge targets would stay out of reach.
// - Bend hint: interior joints are rotated about the line through their neighbours
//   toward the pole (unconstrained: on the result; constrained: before each forward
//   pass). This keeps lengths and the end effector.
// - Two stages for constrained chains: first plain FABRIK (with a bend hint, from the
//   warm start flattened onto the root-target-pole plane, where hinge legs bend) plus
//   one constrained forward pass (enough whenever the limits are not active, the common case while
//   walking); only if that misses the target, the warm start is restored and the constrained
//   iterations run. iterations counts both stages.
// - Early exit: zero iterations when the warm start is within tolerance; stop when an
//   iteration no longer improves the error (stuck against limits).
//
// No allocation: everything happens in the caller's arrays.

#include "tarsus/ik/fabrik.h"

#include <algorithm>

#include "chain_internal.h"
#include "fabrik_internal.h"

namespace tarsus::ik {

SolveResult solveFabrik(const FabrikSettings& settings, const ChainView& chain,
                        const vec3& target_ws) {
    if (!isFinite(target_ws) || !detail::isValidSettings(settings) || !isValid(chain))
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    return detail::solveFabrikUnchecked(settings, chain, target_ws);
}

SolveResult detail::solveFabrikUnchecked(const FabrikSettings& settings, const ChainView& chain,
                                         const vec3& target_ws) {
    const size_t n = chain.lengths_m.size();
    vec3* j = chain.joints_ws.data();
    const float* len = chain.lengths_m.data();
    const float tol = settings.tolerance_m;
    const bool constrained = !chain.constraints.empty();

    const vec3 reach_dir = detail::reachDirection(chain, target_ws);
    detail::ensureLengths(chain, reach_dir);
    float error = glm::distance(j[n], target_ws);
    if (error <= tol) return {SolveStatus::kReached, 0, error};

    const vec3 root = j[0];
    const float total = chainLength(chain.lengths_m);
    const float dist = glm::distance(root, target_ws);

    // (Within tolerance of full extension, the straight chain is the answer too: FABRIK
    // converges slowly there.)
    if (!constrained && dist >= total - tol) {
        detail::stretchToward(chain, reach_dir);
        error = glm::distance(j[n], target_ws);
        return {detail::finalStatus(error, tol, dist, total), 1, error};
    }

    const vec3 back_dir = -reach_dir;
    // An unconstrained iteration that keeps more than this fraction of the error is
    // converging linearly: the closed-form finish takes over (chains up to kFinishJoints).
    constexpr float kSlowRatio = 0.5f;
    constexpr size_t kFinishJoints = 64;
    const float min_progress = settings.min_progress_fraction * tol;
    // One FABRIK iteration loop; `limits` selects the constrained passes.
    const auto iterate = [&](bool limits, int budget) {
        int it = 0;
        while (it < budget) {
            ++it;
            // Backward: end effector on the target, toward the root (joint 0 stays).
            if (limits) {
                detail::backwardPassConstrained(chain, target_ws, back_dir);
            } else {
                j[n] = target_ws;
                for (size_t i = n - 1; i >= 1; --i) {
                    const vec3 d = detail::normalizeOr(j[i] - j[i + 1], back_dir);
                    j[i] = j[i + 1] + d * len[i];
                }
            }
            // Forward: from the root out, with constraints and frames (the bend hint
            // first, so that the forward pass has the last word on the limits).
            if (limits) {
                if (chain.use_pole) detail::applyPole(chain);
                detail::forwardPass(chain, reach_dir);
            } else {
                vec3 fb = reach_dir;
                for (size_t i = 0; i < n; ++i) {
                    const vec3 d = detail::normalizeOr(j[i + 1] - j[i], fb);
                    j[i + 1] = j[i] + d * len[i];
                    fb = d;
                }
            }
            float e = glm::distance(j[n], target_ws);
            if (!limits && e > tol && it >= 2 && e > kSlowRatio * error && n + 1 <= kFinishJoints) {
                // Linear convergence (a target near full extension): finish in closed form.
                int32_t idx[kFinishJoints];
                for (size_t i = 0; i <= n; ++i) idx[i] = int32_t(i);
                if (detail::finishTwoPart(j, idx, n + 1, target_ws))
                    e = glm::distance(j[n], target_ws);
            }
            const float gain = error - e;
            error = e;
            // Stalled (against limits, or converged as far as floats allow): stop. An
            // error that grows (constraints) does not stop the solve.
            if (error <= tol || (gain >= 0.0f && gain < min_progress)) break;
        }
        return it;
    };

    if (!constrained) {
        const int it = iterate(false, settings.max_iterations);
        // The bend hint is applied to the result (it keeps the end effector), and
        // frames are recovered once, from the final positions.
        if (chain.use_pole) detail::applyPole(chain);
        if (!chain.frames_ws.empty()) detail::forwardPass(chain, reach_dir, false);
        return {detail::finalStatus(error, tol, dist, total), it, error};
    }

    // Constrained. Stage 1 (optimistic): unconstrained iterations, bend hint, then one
    // constrained forward pass. While walking, limits are mostly inactive and this is
    // the answer at a fraction of the cost. Otherwise the warm start is restored (for
    // chains up to kStageBones) and stage 2 iterates with the limits in both passes.
    constexpr size_t kStageBones = 16;
    vec3 saved_j[kStageBones + 1];
    quat saved_f[kStageBones];
    const bool can_restore = n <= kStageBones;
    if (can_restore) {
        std::copy(j, j + n + 1, saved_j);
        std::copy(chain.frames_ws.begin(), chain.frames_ws.end(), saved_f);
    }
    const float start_error = error;
    if (chain.use_pole) detail::planarize(chain, target_ws);
    int it = iterate(false, settings.max_iterations);
    if (chain.use_pole) detail::applyPole(chain);
    detail::forwardPass(chain, reach_dir);
    error = glm::distance(j[n], target_ws);
    if (error <= tol) return {SolveStatus::kReached, it, error};
    if (can_restore) {
        std::copy(saved_j, saved_j + n + 1, j);
        std::copy(saved_f, saved_f + n, chain.frames_ws.begin());
        error = start_error;
    }
    it += iterate(true, std::max(1, settings.max_iterations - it));
    return {detail::finalStatus(error, tol, dist, total), it, error};
}

}  // namespace tarsus::ik
