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
// projected into the joint limits by the same forward pass as FABRIK. The closed form
// costs what it computes: O(1) checks instead of the chain validation (constraints, when
// given, are still fully checked), and unconstrained frames are recovered by two shortest
// arcs instead of the general forward pass.

#include "tarsus/ik/fabrik.h"

#include "chain_internal.h"

namespace tarsus::ik {

namespace {

constexpr float kTwoBoneTolerance_m = 1e-4f;

bool unitQuat(const quat& q) {
    const float n = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    return n > 0.998f && n < 1.002f;  // also false for NaN
}

/// What a two-bone solve can check in O(1) without isValid's loops; constrained chains
/// (rare at this level of detail) still get the full check of their constraints.
bool validTwoBone(const ChainView& c, const vec3& target) {
    if (c.lengths_m.size() != 2 || c.joints_ws.size() != 3) return false;
    const float l1 = c.lengths_m[0], l2 = c.lengths_m[1];
    if (!(l1 >= 0.0f) || !(l2 >= 0.0f) || !isFinite(l1) || !isFinite(l2)) return false;
    const vec3* j = c.joints_ws.data();
    if (!isFinite(target) || !isFinite(j[0]) || !isFinite(j[1]) || !isFinite(j[2])) return false;
    if (c.use_pole && !isFinite(c.pole_ws)) return false;
    if (!unitQuat(c.root_frame_ws)) return false;
    if (!c.constraints.empty()) return isValid(c);
    if (!c.frames_ws.empty())
        return c.frames_ws.size() == 2 && unitQuat(c.frames_ws[0]) && unitQuat(c.frames_ws[1]);
    return true;
}

}  // namespace

SolveResult solveTwoBone(const ChainView& chain, const vec3& target_ws) {
    if (!validTwoBone(chain, target_ws)) return {SolveStatus::kInvalidInput, 0, 0.0f};
    vec3* j = chain.joints_ws.data();
    const float l1 = chain.lengths_m[0], l2 = chain.lengths_m[1];
    const vec3 root = j[0];
    const vec3 to_target = target_ws - root;
    const float dist2 = glm::dot(to_target, to_target);
    const float dist = std::sqrt(dist2);
    const vec3 dir = dist > 1e-9f
                         ? to_target * (1.0f / dist)
                         : detail::normalizeOr(chain.root_frame_ws * kBoneAxis_ls, vec3(0, 1, 0));
    const float d = std::clamp(dist, std::abs(l1 - l2), l1 + l2);

    // Bend direction: perpendicular to the reach line, toward the hint.
    const vec3 hint = chain.use_pole ? chain.pole_ws - root : j[1] - root;
    vec3 bend = hint - dir * glm::dot(hint, dir);
    float b2 = glm::dot(bend, bend);
    if (b2 < 1e-12f) {
        const vec3 x = chain.root_frame_ws * vec3(1, 0, 0);
        bend = x - dir * glm::dot(x, dir);
        b2 = glm::dot(bend, bend);
        if (b2 < 1e-12f) {
            bend = anyPerpendicular(dir);
            b2 = 1.0f;
        }
    }
    bend *= 1.0f / std::sqrt(b2);

    float cos_a = 1.0f;
    if (l1 > 1e-9f) cos_a = (l1 * l1 + d * d - l2 * l2) / (2.0f * l1 * std::max(d, 1e-9f));
    cos_a = std::clamp(cos_a, -1.0f, 1.0f);
    const float sin_a = std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a));
    const vec3 old_d0 = j[1] - root, old_d1 = j[2] - j[1];
    j[1] = root + (dir * cos_a + bend * sin_a) * l1;
    j[2] = j[1] + detail::normalizeOr(target_ws - j[1], dir) * l2;

    if (!chain.constraints.empty()) {
        detail::forwardPass(chain, dir, true);
    } else if (!chain.frames_ws.empty()) {
        // Rotation recovery without the general pass: bone 0 turns by the shortest arc
        // between its directions; bone 1 is carried along, then turned by the arc from the
        // carried direction to its new one (the parent-space recovery, written in world).
        quat* f = chain.frames_ws.data();
        const vec3 d0 = detail::normalizeOr(j[1] - root, dir);
        const vec3 o0 = detail::normalizeOrElse(old_d0, [&] { return f[0] * kBoneAxis_ls; });
        const quat g = detail::shortestArc(o0, d0);
        const vec3 carried =
            g * detail::normalizeOrElse(old_d1, [&] { return f[1] * kBoneAxis_ls; });
        const vec3 d1 = detail::normalizeOr(j[2] - j[1], carried);
        f[0] = glm::normalize(g * f[0]);
        f[1] = glm::normalize(detail::shortestArc(carried, d1) * (g * f[1]));
    }
    const float error = glm::distance(j[2], target_ws);
    return {detail::finalStatus(error, kTwoBoneTolerance_m, dist, l1 + l2), 1, error};
}

}  // namespace tarsus::ik
