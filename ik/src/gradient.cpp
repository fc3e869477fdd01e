// Finite-difference gradient descent.
//
// Design note. The baseline of the IK lecture tarsus follows: treat the pose as a
// vector of joint angles θ and descend f(θ) = ½|s(θ) - t|² with a numerical gradient
// ∂f/∂θ_k ≈ (f(θ + δe_k) - f(θ - δe_k)) / 2δ. Here every bone is a ball joint with three
// rotations about the world axes at its start; perturbing one rotates the end effector
// about that joint, so f(θ ± δe_k) is a single rotation of s and the gradient is O(N).
// Adapt(δ): δ shrinks with the error (a large δ is a poor derivative near the
// target, a tiny one drowns in float noise far from it). Adapt(β): a bold-driver step,
// ×step_growth when the error falls, ×step_shrink and retry when it does not. A
// candidate step is evaluated by forward kinematics into locals before it is applied,
// so nothing is allocated. This method is slow by design; it is kept for comparison.

#include "tarsus/ik/gradient.h"

#include "chain_internal.h"

namespace tarsus::ik {

namespace {

constexpr int kMaxBones = 64;  // gradient scratch on the stack

bool validSettings(const GradientSettings& s) {
    return s.max_iterations >= 1 && s.tolerance_m > 0.0f && isFinite(s.tolerance_m) &&
           s.initial_step > 0.0f && isFinite(s.initial_step) && s.step_growth > 1.0f &&
           isFinite(s.step_growth) && s.step_shrink > 0.0f && s.step_shrink < 1.0f &&
           s.delta_scale > 0.0f && isFinite(s.delta_scale) && s.min_delta_rad > 0.0f &&
           s.max_delta_rad >= s.min_delta_rad && isFinite(s.max_delta_rad) &&
           s.max_joint_step_rad > 0.0f && isFinite(s.max_joint_step_rad);
}

quat rotationOf(const vec3& omega) {
    const float a = glm::length(omega);
    return a > 1e-12f ? glm::angleAxis(a, omega / a) : quat(1, 0, 0, 0);
}

/// End effector after applying the joint rotations `omega` (composed root-out).
vec3 effectorAfter(const ChainView& ch, const vec3* omega) {
    const size_t n = ch.lengths_m.size();
    const vec3* j = ch.joints_ws.data();
    quat cum(1, 0, 0, 0);
    vec3 p = j[0];
    for (size_t i = 0; i < n; ++i) {
        cum = cum * rotationOf(omega[i]);
        p += safeNormalize(cum * (j[i + 1] - j[i]), vec3(0, 1, 0)) * ch.lengths_m[i];
    }
    return p;
}

void applyRotations(const ChainView& ch, const vec3* omega) {
    const size_t n = ch.lengths_m.size();
    vec3* j = ch.joints_ws.data();
    quat cum(1, 0, 0, 0);
    vec3 old_prev = j[0];
    for (size_t i = 0; i < n; ++i) {
        cum = cum * rotationOf(omega[i]);
        const vec3 old_next = j[i + 1];
        j[i + 1] =
            j[i] + safeNormalize(cum * (old_next - old_prev), vec3(0, 1, 0)) * ch.lengths_m[i];
        old_prev = old_next;
    }
}

}  // namespace

SolveResult solveGradientDescent(const GradientSettings& settings, const ChainView& chain,
                                 const vec3& target_ws) {
    if (!isFinite(target_ws) || !validSettings(settings) || !isValid(chain) ||
        chain.lengths_m.size() > size_t(kMaxBones))
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    const size_t n = chain.lengths_m.size();
    vec3* j = chain.joints_ws.data();
    const float tol = settings.tolerance_m;
    const float total = chainLength(chain.lengths_m);
    const float dist = glm::distance(j[0], target_ws);
    const vec3 reach_dir = detail::reachDirection(chain, target_ws);
    const bool constrained = !chain.constraints.empty();
    const float reach = std::max(total, 1e-6f);

    detail::ensureLengths(chain, reach_dir);
    float error = glm::distance(j[n], target_ws);
    if (error <= tol) return {SolveStatus::kReached, 0, error};
    if (!constrained && dist >= total - tol) {
        detail::stretchToward(chain, reach_dir);
        error = glm::distance(j[n], target_ws);
        return {detail::finalStatus(error, tol, dist, total), 1, error};
    }

    vec3 grad[kMaxBones];
    vec3 step[kMaxBones];
    float beta = settings.initial_step;
    int it = 0;
    int rejected_in_a_row = 0;
    while (it < settings.max_iterations) {
        ++it;
        const vec3 s = j[n];
        const float delta = std::clamp(settings.delta_scale * error / reach, settings.min_delta_rad,
                                       settings.max_delta_rad);
        const float c = std::cos(delta), sn = std::sin(delta);
        float max_abs = 0.0f;
        for (size_t i = 0; i < n; ++i) {
            const vec3 r = s - j[i];
            for (int a = 0; a < 3; ++a) {
                vec3 axis(0);
                axis[a] = 1.0f;
                const vec3 plus = j[i] + detail::rotateAbout(r, axis, c, sn);
                const vec3 minus = j[i] + detail::rotateAbout(r, axis, c, -sn);
                const float fp = 0.5f * glm::dot(plus - target_ws, plus - target_ws);
                const float fm = 0.5f * glm::dot(minus - target_ws, minus - target_ws);
                grad[i][a] = (fp - fm) / (2.0f * delta);
                max_abs = std::max(max_abs, std::abs(grad[i][a]));
            }
        }
        if (!(max_abs > 0.0f)) break;
        // Try steps until one lowers the error (Adapt(β)).
        bool accepted = false;
        for (int tries = 0; tries < 30 && !accepted; ++tries) {
            const float scale = std::min(beta, settings.max_joint_step_rad / max_abs);
            for (size_t i = 0; i < n; ++i) step[i] = -grad[i] * scale;
            const float e = glm::distance(effectorAfter(chain, step), target_ws);
            if (e < error) {
                accepted = true;
                beta *= settings.step_growth;
            } else {
                beta *= settings.step_shrink;
            }
        }
        if (!accepted) {
            if (++rejected_in_a_row >= 2) break;  // no descent direction left at this δ
            continue;
        }
        rejected_in_a_row = 0;
        applyRotations(chain, step);
        if (constrained) detail::forwardPass(chain, reach_dir);
        error = glm::distance(j[n], target_ws);
        if (error <= tol) break;
    }
    if (!constrained && !chain.frames_ws.empty()) detail::forwardPass(chain, reach_dir, false);
    return {detail::finalStatus(error, tol, dist, total), it, error};
}

}  // namespace tarsus::ik
