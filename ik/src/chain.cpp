#include "tarsus/ik/chain.h"

#include <algorithm>
#include <cmath>

#include "chain_internal.h"

namespace tarsus::ik {

const char* toString(SolveStatus status) {
    switch (status) {
        case SolveStatus::kReached: return "reached";
        case SolveStatus::kUnreachable: return "unreachable";
        case SolveStatus::kIterationLimit: return "iteration_limit";
        case SolveStatus::kInvalidInput: return "invalid_input";
    }
    return "invalid_input";
}

JointConstraint JointConstraint::hinge(const vec3& axis_ps, const vec3& zero_ps, float lo_rad,
                                       float hi_rad) {
    JointConstraint c;
    c.type = ConstraintType::kHinge;
    c.axis_ps = axis_ps;
    c.ref_ps = zero_ps;
    c.min_rad = lo_rad;
    c.max_rad = hi_rad;
    return c;
}

JointConstraint JointConstraint::cone(const vec3& axis_ps, float half_rad) {
    JointConstraint c;
    c.type = ConstraintType::kCone;
    c.axis_ps = axis_ps;
    c.ref_ps = anyPerpendicular(safeNormalize(axis_ps, vec3(0, 0, 1)));
    c.half_angle_rad = half_rad;
    c.half_angle_b_rad = half_rad;
    return c;
}

JointConstraint JointConstraint::ellipticalCone(const vec3& axis_ps, const vec3& ref_ps,
                                                float half_a_rad, float half_b_rad) {
    JointConstraint c;
    c.type = ConstraintType::kEllipticalCone;
    c.axis_ps = axis_ps;
    c.ref_ps = ref_ps;
    c.half_angle_rad = half_a_rad;
    c.half_angle_b_rad = half_b_rad;
    return c;
}

JointConstraint JointConstraint::withTwist(float lo_rad, float hi_rad) const {
    JointConstraint c = *this;
    c.twist_min_rad = lo_rad;
    c.twist_max_rad = hi_rad;
    return c;
}

namespace {

constexpr float kUnitTolerance = 1e-3f;
constexpr float kAngleSlack = 1e-6f;

bool isUnit(const vec3& v) {
    return isFinite(v) && std::abs(glm::dot(v, v) - 1.0f) < 2.0f * kUnitTolerance;
}

bool inAngleRange(float lo, float hi) {
    return isFinite(lo) && isFinite(hi) && lo <= hi && lo >= -kPi - kAngleSlack &&
           hi <= kPi + kAngleSlack;
}

bool isValidConstraint(const JointConstraint& c) {
    if (!inAngleRange(c.twist_min_rad, c.twist_max_rad)) return false;
    switch (c.type) {
        case ConstraintType::kNone: return true;
        case ConstraintType::kHinge:
            return isUnit(c.axis_ps) && isUnit(c.ref_ps) &&
                   std::abs(glm::dot(c.axis_ps, c.ref_ps)) < kUnitTolerance &&
                   inAngleRange(c.min_rad, c.max_rad);
        case ConstraintType::kCone:
            return isUnit(c.axis_ps) && isFinite(c.half_angle_rad) && c.half_angle_rad >= 0.0f &&
                   c.half_angle_rad <= kPi + kAngleSlack;
        case ConstraintType::kEllipticalCone:
            return isUnit(c.axis_ps) && isUnit(c.ref_ps) &&
                   std::abs(glm::dot(c.axis_ps, c.ref_ps)) < kUnitTolerance &&
                   isFinite(c.half_angle_rad) && isFinite(c.half_angle_b_rad) &&
                   c.half_angle_rad >= 0.0f && c.half_angle_b_rad >= 0.0f &&
                   c.half_angle_rad <= kPi + kAngleSlack && c.half_angle_b_rad <= kPi + kAngleSlack;
    }
    return false;
}

bool isUnitQuat(const quat& q) {
    return isFinite(q) && std::abs(glm::dot(q, q) - 1.0f) < 2.0f * kUnitTolerance;
}

}  // namespace

bool isValid(const ChainView& chain) {
    const size_t n = chain.lengths_m.size();
    if (n == 0 || chain.joints_ws.size() != n + 1) return false;
    if (!chain.constraints.empty() && chain.constraints.size() != n) return false;
    if (!chain.frames_ws.empty() && chain.frames_ws.size() != n) return false;
    if (!chain.constraints.empty() && chain.frames_ws.empty()) return false;
    if (!isUnitQuat(chain.root_frame_ws)) return false;
    if (chain.use_pole && !isFinite(chain.pole_ws)) return false;
    for (float l : chain.lengths_m)
        if (!(l >= 0.0f) || !isFinite(l)) return false;
    for (const vec3& p : chain.joints_ws)
        if (!isFinite(p)) return false;
    for (const quat& q : chain.frames_ws)
        if (!isUnitQuat(q)) return false;
    for (const JointConstraint& c : chain.constraints)
        if (!isValidConstraint(c)) return false;
    return true;
}

float chainLength(std::span<const float> lengths_m) {
    float total = 0.0f;
    for (float l : lengths_m) total += l;
    return total;
}

void initFrames(std::span<const vec3> joints_ws, const quat& root_frame_ws, const vec3& up_ws,
                std::span<quat> frames_ws) {
    vec3 prev_y = root_frame_ws * kBoneAxis_ls;
    vec3 prev_x = root_frame_ws * vec3(1, 0, 0);
    const vec3 up = safeNormalize(up_ws, prev_x);
    const size_t n = std::min(frames_ws.size(), joints_ws.empty() ? 0 : joints_ws.size() - 1);
    for (size_t i = 0; i < n; ++i) {
        const vec3 y = safeNormalize(joints_ws[i + 1] - joints_ws[i], prev_y);
        vec3 x = projectOnPlane(up, y);
        if (glm::length(x) < 1e-4f) x = projectOnPlane(prev_x, y);
        x = safeNormalize(x, anyPerpendicular(y));
        const vec3 z = glm::cross(x, y);
        frames_ws[i] = glm::normalize(glm::quat_cast(mat3(x, y, z)));
        prev_x = x;
        prev_y = y;
    }
}

void localRotations(std::span<const quat> frames_ws, const quat& root_frame_ws,
                    std::span<quat> local_ls) {
    quat parent = root_frame_ws;
    const size_t n = std::min(frames_ws.size(), local_ls.size());
    for (size_t i = 0; i < n; ++i) {
        local_ls[i] = glm::normalize(glm::conjugate(parent) * frames_ws[i]);
        parent = frames_ws[i];
    }
}

void forwardKinematics(std::span<const quat> local_ls, std::span<const float> lengths_m,
                       const quat& root_frame_ws, std::span<vec3> joints_ws,
                       std::span<quat> frames_ws) {
    quat parent = root_frame_ws;
    const size_t n = std::min({local_ls.size(), lengths_m.size(), frames_ws.size(),
                               joints_ws.empty() ? size_t(0) : joints_ws.size() - 1});
    for (size_t i = 0; i < n; ++i) {
        frames_ws[i] = glm::normalize(parent * local_ls[i]);
        joints_ws[i + 1] = joints_ws[i] + (frames_ws[i] * kBoneAxis_ls) * lengths_m[i];
        parent = frames_ws[i];
    }
}

bool satisfies(const JointConstraint& c, const quat& local_ls, float tolerance_rad) {
    const vec3 dir = local_ls * kBoneAxis_ls;
    switch (c.type) {
        case ConstraintType::kNone: break;
        case ConstraintType::kHinge: {
            if (std::abs(glm::dot(dir, c.axis_ps)) > std::sin(tolerance_rad)) return false;
            const float a = signedAngle(c.ref_ps, dir, c.axis_ps);
            return a >= c.min_rad - tolerance_rad && a <= c.max_rad + tolerance_rad;
        }
        case ConstraintType::kCone:
            if (angleBetween(dir, c.axis_ps) > c.half_angle_rad + tolerance_rad) return false;
            break;
        case ConstraintType::kEllipticalCone: {
            const vec3 b = glm::cross(c.axis_ps, c.ref_ps);
            const float x = glm::dot(dir, c.ref_ps), y = glm::dot(dir, b);
            const float r = std::sqrt(x * x + y * y);
            const float phi = std::atan2(r, glm::dot(dir, c.axis_ps));
            if (r > 1e-7f) {
                const float ha = std::max(c.half_angle_rad, 1e-7f);
                const float hb = std::max(c.half_angle_b_rad, 1e-7f);
                const float ex = x / r / ha, ey = y / r / hb;
                const float boundary = 1.0f / std::sqrt(ex * ex + ey * ey);
                if (phi > boundary + tolerance_rad) return false;
            } else if (phi > 1.0f) {
                // antiparallel to the axis: only allowed when both half-angles are pi
                if (std::min(c.half_angle_rad, c.half_angle_b_rad) + tolerance_rad < kPi)
                    return false;
            }
            break;
        }
    }
    if (detail::hasTwistLimit(c)) {
        const float t = detail::twistAngle(local_ls);
        if (t < c.twist_min_rad - tolerance_rad || t > c.twist_max_rad + tolerance_rad)
            return false;
    }
    return true;
}

vec3 constrainDirection(const JointConstraint& c, const vec3& dir_ps, const vec3& previous_dir_ps) {
    return detail::constrainDir(c, dir_ps, previous_dir_ps);
}

quat recoverLocalRotation(const JointConstraint* c, const quat& old_local_ls,
                          const vec3& new_dir_ps) {
    return detail::recoverLocal(c, old_local_ls, new_dir_ps);
}

}  // namespace tarsus::ik
