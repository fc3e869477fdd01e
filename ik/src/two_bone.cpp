// Analytic 3D two-bone IK with a pole vector.
//
// Design note. The law of cosines gives the angle at the root between the reach line
// and the first bone: cos a = (l1² + d² - l2²) / (2 l1 d), with d clamped to
// [|l1 - l2|, l1 + l2] so that unreachable targets give a straight (or fully folded)
// chain. The knee lies in the plane through root, target and the pole (the bend hint),
// on the pole's side; without a pole, on the side of the current knee (warm start),
// else along the root frame's +X. This is the closed form used for level of detail in
// animation runtimes (e.g. ozz-animation's IKTwoBoneJob, which solves the same
// triangle with a pole vector). With constraints, the resulting directions are then
// projected into the joint limits by the same forward pass as FABRIK.

#include "tarsus/ik/fabrik.h"

#include "chain_internal.h"

namespace tarsus::ik {

namespace {
constexpr float kTwoBoneTolerance_m = 1e-4f;
}

SolveResult solveTwoBone(const ChainView& chain, const vec3& target_ws) {
    if (!isFinite(target_ws) || chain.lengths_m.size() != 2 || !isValid(chain))
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    vec3* j = chain.joints_ws.data();
    const float l1 = chain.lengths_m[0], l2 = chain.lengths_m[1];
    const vec3 root = j[0];
    const vec3 to_target = target_ws - root;
    const float dist = glm::length(to_target);
    const vec3 dir = detail::reachDirection(chain, target_ws);
    const float d = std::clamp(dist, std::abs(l1 - l2), l1 + l2);

    // Bend direction: perpendicular to the reach line, toward the hint.
    const vec3 hint = chain.use_pole ? chain.pole_ws - root : j[1] - root;
    vec3 bend = projectOnPlane(hint, dir);
    if (glm::length(bend) < 1e-6f) bend = projectOnPlane(chain.root_frame_ws * vec3(1, 0, 0), dir);
    bend = safeNormalize(bend, anyPerpendicular(dir));

    float cos_a = 1.0f;
    if (l1 > 1e-9f) cos_a = (l1 * l1 + d * d - l2 * l2) / (2.0f * l1 * std::max(d, 1e-9f));
    cos_a = std::clamp(cos_a, -1.0f, 1.0f);
    const float sin_a = std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a));
    j[1] = root + (dir * cos_a + bend * sin_a) * l1;
    j[2] = j[1] + safeNormalize(target_ws - j[1], dir) * l2;

    if (!chain.frames_ws.empty()) detail::forwardPass(chain, dir, !chain.constraints.empty());
    const float error = glm::distance(j[2], target_ws);
    return {detail::finalStatus(error, kTwoBoneTolerance_m, dist, l1 + l2), 1, error};
}

}  // namespace tarsus::ik
