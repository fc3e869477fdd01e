// Closed-form planar one- and two-bone IK.
//
// Design note. One bone: atan2. Two bones (law of cosines): with d = |t| clamped to
// [|l1 - l2|, l1 + l2], the elbow angle is ±acos((d² - l1² - l2²) / (2 l1 l2)) and the
// root angle atan2(t) - atan2(l2 sin e, l1 + l2 cos e); the two signs are the two elbow
// solutions ("elbow up" and "elbow down"), mirror images about the root-target line.
// Degenerate cases (zero-length bones, target at the root) take the +X direction.

#include "tarsus/ik/analytic.h"

#include <algorithm>

namespace tarsus::ik {

OneBone2d solveOneBone2d(float length_m, const vec2& target, float tolerance_m) {
    OneBone2d out;
    if (!isFinite(target) || !(length_m >= 0.0f) || !isFinite(length_m) || !(tolerance_m > 0.0f)) {
        out.result = {SolveStatus::kInvalidInput, 0, 0.0f};
        return out;
    }
    const float d = glm::length(target);
    out.angle_rad = d > 1e-12f ? std::atan2(target.y, target.x) : 0.0f;
    const vec2 end = vec2(std::cos(out.angle_rad), std::sin(out.angle_rad)) * length_m;
    const float error = glm::distance(end, target);
    out.result = {error <= tolerance_m ? SolveStatus::kReached : SolveStatus::kUnreachable, 1,
                  error};
    return out;
}

vec2 twoBoneEnd2d(float l1_m, float l2_m, const TwoBonePose2d& pose) {
    const float a = pose.root_rad, b = pose.root_rad + pose.elbow_rad;
    return vec2(std::cos(a), std::sin(a)) * l1_m + vec2(std::cos(b), std::sin(b)) * l2_m;
}

TwoBone2d solveTwoBone2d(float l1_m, float l2_m, const vec2& target, float tolerance_m) {
    TwoBone2d out;
    if (!isFinite(target) || !(l1_m >= 0.0f) || !(l2_m >= 0.0f) || !isFinite(l1_m) ||
        !isFinite(l2_m) || !(tolerance_m > 0.0f)) {
        out.result = {SolveStatus::kInvalidInput, 0, 0.0f};
        return out;
    }
    const float dist = glm::length(target);
    const float d = std::clamp(dist, std::abs(l1_m - l2_m), l1_m + l2_m);
    const float heading = dist > 1e-12f ? std::atan2(target.y, target.x) : 0.0f;
    float cos_e = 1.0f;
    if (l1_m > 1e-12f && l2_m > 1e-12f)
        cos_e = std::clamp((d * d - l1_m * l1_m - l2_m * l2_m) / (2.0f * l1_m * l2_m), -1.0f, 1.0f);
    // Exactly straight / folded at the clamps (acos is ill-conditioned there).
    float elbow = std::acos(cos_e);
    if (dist >= l1_m + l2_m)
        elbow = 0.0f;
    else if (dist <= std::abs(l1_m - l2_m) && l1_m > 1e-12f && l2_m > 1e-12f)
        elbow = kPi;
    for (int k = 0; k < 2; ++k) {
        const float e = k == 0 ? elbow : -elbow;
        const float root =
            wrapAngle(heading - std::atan2(l2_m * std::sin(e), l1_m + l2_m * std::cos(e)));
        out.solutions[size_t(k)] = {root, e};
    }
    const float error = glm::distance(twoBoneEnd2d(l1_m, l2_m, out.solutions[0]), target);
    out.result = {error <= tolerance_m ? SolveStatus::kReached : SolveStatus::kUnreachable, 1,
                  error};
    return out;
}

}  // namespace tarsus::ik
