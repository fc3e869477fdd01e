#pragma once
// The model every tarsus::ik solver works on: a chain of bones over caller-owned
// arrays (ChainView), per-joint constraints, and the result every solver returns.
//
// Conventions
// - Joint i+1 is at the tip of bone i; joints_ws[0] is the root and never moves.
// - Bone frames: frames_ws[i] is the world orientation of bone i. Its local +Y axis
//   (kBoneAxis_ls) points along the bone, from joints_ws[i] to joints_ws[i+1]. The
//   local X and Z axes carry the bone's twist; initFrames() builds them so that +X is
//   the bone's "up" (the reference up projected off the bone) and Z = X × Y.
// - "Parent space" (suffix _ps): the frame of bone i-1 for bone i, and root_frame_ws
//   for bone 0. A bone's local rotation is conj(parent_ws) * frame_ws.
// - Constraints of bone i are expressed in its parent space. A positive hinge angle is
//   a right-handed rotation about the hinge axis: with the default hinge (axis +Z,
//   zero direction +Y) a positive angle turns the bone from +Y toward -X.
// - Angles are in radians, lengths in meters.

#include <cstdint>
#include <span>

#include "tarsus/core/math.h"

namespace tarsus::ik {

/// The local axis every bone points along (in its own frame).
inline constexpr vec3 kBoneAxis_ls{0.0f, 1.0f, 0.0f};

/// Outcome of a solve.
enum class SolveStatus : uint8_t {
    kReached,         ///< every end effector is within tolerance of its target
    kUnreachable,     ///< a target is beyond reach: the chain is stretched toward it
    kIterationLimit,  ///< reachable as far as the model knows, but not within max_iterations
    kInvalidInput,    ///< NaN/infinite target or joints, negative length, bad sizes or constraints
};

/// Returned by every solver.
struct SolveResult {
    SolveStatus status = SolveStatus::kInvalidInput;  ///< see SolveStatus
    int iterations =
        0;  ///< solver iterations used (0 when the warm start was already within tolerance)
    float error_m =
        0.0f;  ///< final distance end effector ↔ target (max over effectors). unit: meter
};

/// Short, stable name of a status ("reached", "unreachable", "iteration_limit", "invalid_input").
const char* toString(SolveStatus status);

enum class ConstraintType : uint8_t {
    kNone,            ///< free ball joint (a twist limit may still apply)
    kHinge,           ///< one angle about axis_ps, in [min_rad, max_rad]
    kCone,            ///< bone direction within half_angle_rad of axis_ps
    kEllipticalCone,  ///< half_angle_rad toward ref_ps, half_angle_b_rad toward axis_ps × ref_ps
};

/// The limits of bone i relative to its parent space (bone i-1's frame, or the root
/// frame for bone 0). Use the factory functions below; the fields are public so that
/// they can be loaded from files. 56 bytes.
struct JointConstraint {
    ConstraintType type = ConstraintType::kNone;  ///< which limit applies. default: none
    /// Hinge: the rotation axis. Cones: the cone's central direction. Unit vector in
    /// parent space. default: +Z
    vec3 axis_ps{0.0f, 0.0f, 1.0f};
    /// Hinge: the bone direction at angle 0. Elliptical cone: the direction of the
    /// first principal half-angle. Unit vector in parent space, perpendicular to
    /// axis_ps. default: +Y (straight continuation of the parent bone)
    vec3 ref_ps{0.0f, 1.0f, 0.0f};
    float min_rad = -kPi;  ///< hinge: smallest angle, in [-pi, max_rad]. unit: radian. default -pi
    float max_rad = kPi;   ///< hinge: largest angle, in [min_rad, pi]. unit: radian. default pi
    /// Cone: half-angle about axis_ps; elliptical cone: half-angle toward ref_ps.
    /// Range [0, pi]. unit: radian. default pi (no limit)
    float half_angle_rad = kPi;
    /// Elliptical cone: half-angle toward axis_ps × ref_ps. Range [0, pi]. unit: radian. default pi
    float half_angle_b_rad = kPi;
    /// Twist of the bone about its own axis, relative to the shortest swing from the
    /// parent's +Y to the bone (swing-twist decomposition of the local rotation).
    /// Ignored for hinges (a hinge has no twist freedom). Range [-pi, twist_max_rad].
    /// unit: radian. default -pi (no limit)
    float twist_min_rad = -kPi;
    float twist_max_rad =
        kPi;  ///< upper twist limit, in [twist_min_rad, pi]. unit: radian. default pi

    /// A hinge about `axis_ps` (unit), angle 0 along `zero_ps` (unit, ⟂ axis), angle range [lo,
    /// hi].
    static JointConstraint hinge(const vec3& axis_ps, const vec3& zero_ps, float lo_rad,
                                 float hi_rad);
    /// A circular cone of half-angle `half_rad` about `axis_ps` (unit).
    static JointConstraint cone(const vec3& axis_ps, float half_rad);
    /// An elliptical cone about `axis_ps` (unit): half-angle `half_a_rad` toward `ref_ps`
    /// (unit, ⟂ axis) and `half_b_rad` toward axis_ps × ref_ps.
    static JointConstraint ellipticalCone(const vec3& axis_ps, const vec3& ref_ps, float half_a_rad,
                                          float half_b_rad);
    /// Returns a copy with twist limits [lo, hi].
    JointConstraint withTwist(float lo_rad, float hi_rad) const;
};

/// A chain over caller-owned contiguous arrays: no ownership, no allocation.
struct ChainView {
    /// N+1 joint positions, [0] = root (never moved). In/out: the current contents are
    /// the warm start. unit: meter, world space
    std::span<vec3> joints_ws;
    /// N bone lengths, each >= 0 and finite. unit: meter
    std::span<const float> lengths_m;
    /// N constraints (bone i in bone i-1's frame; bone 0 in root_frame_ws), or empty
    /// for an unconstrained chain.
    std::span<const JointConstraint> constraints;
    /// N bone frames in world space (see the conventions above). In/out. Required with
    /// constraints; when unconstrained it may be empty, otherwise it is updated by
    /// rotation recovery.
    std::span<quat> frames_ws;
    /// Orientation of bone 0's parent (the pelvis), world space. default identity
    quat root_frame_ws{1.0f, 0.0f, 0.0f, 0.0f};
    /// Bend hint: interior joints (knees) bend toward this point. unit: meter, world space
    vec3 pole_ws{0.0f, 0.0f, 0.0f};
    bool use_pole = false;  ///< whether pole_ws is used. default false

    size_t boneCount() const { return lengths_m.size(); }
};

/// Checks sizes, finiteness, lengths and constraint parameters. Every solver calls it
/// and returns kInvalidInput when it fails; callers may call it once at setup.
bool isValid(const ChainView& chain);

/// Sum of the bone lengths. unit: meter
float chainLength(std::span<const float> lengths_m);

/// Fills frames_ws (N) from joints_ws (N+1): +Y along each bone, +X toward `up_ws`
/// projected off the bone (falling back to the previous bone's X, then to the root
/// frame's, when a bone is parallel to up or has zero length).
void initFrames(std::span<const vec3> joints_ws, const quat& root_frame_ws, const vec3& up_ws,
                std::span<quat> frames_ws);

/// Local rotations from frames: local_ls[i] = conj(parent_ws) * frames_ws[i].
void localRotations(std::span<const quat> frames_ws, const quat& root_frame_ws,
                    std::span<quat> local_ls);

/// Forward kinematics: world frames and joints from local rotations and lengths.
/// joints_ws[0] is the root position and is only read.
void forwardKinematics(std::span<const quat> local_ls, std::span<const float> lengths_m,
                       const quat& root_frame_ws, std::span<vec3> joints_ws,
                       std::span<quat> frames_ws);

/// Whether bone `i`'s local rotation `local_ls` satisfies constraint `c` within
/// `tolerance_rad` (direction limits, and twist for non-hinges).
bool satisfies(const JointConstraint& c, const quat& local_ls, float tolerance_rad);

/// Projects the unit direction `dir_ps` (parent space) onto the allowed set of `c`.
/// `previous_dir_ps` (unit) is used when the projection is undefined (a direction
/// along the hinge axis).
vec3 constrainDirection(const JointConstraint& c, const vec3& dir_ps, const vec3& previous_dir_ps);

/// The new local rotation of a bone whose direction moved from `old_local_ls * +Y` to
/// the unit `new_dir_ps`: the shortest rotation between the two directions applied to
/// the old local rotation (so twist is kept), then the twist limits of `c`.
quat recoverLocalRotation(const JointConstraint* c, const quat& old_local_ls,
                          const vec3& new_dir_ps);

}  // namespace tarsus::ik
