#pragma once
// The leg solver: legs built and validated once, solved every frame in their bend plane,
// one at a time or eight at a time.
//
// A creature's leg is a hip joint followed by knees that are hinges with parallel axes,
// so everything below the hip lies in one plane (the bend plane). The hip decides the
// plane; the knees are a planar chain whose hinge limits are angle clamps:
// - ball hip (no limit, circular or elliptical cone, optional twist limits): the plane
//   holds the hip, the target and the pole (the bend hint); the coxa bends in it. When
//   the hip's twist limit forbids that plane, the plane turns about the hip–target line
//   to the twist limit (the target stays in it).
// - yaw hip (a hinge whose axis is not the knees'): the hinge angle that puts the target
//   in the plane, in closed form, within the hinge's range.
// - pitch hip (a hinge parallel to the knees): a fixed plane; the hip is the first knee.
// Chains of any other shape (non-parallel knees, unconstrained legs, more than
// kMaxLegBones bones) are solved by the general constrained FABRIK (solveFabrik) and
// need their frames as state.
//
// Limits are honoured: the returned pose is always inside every joint's limits. When no
// pose within the limits reaches the target, the closest pose found is returned, with
// status kUnreachable (beyond the chain's length) or kIterationLimit (held by a limit)
// and error_m saying how far off the foot is.
//
// Joint positions are the per-frame output; bone frames are recovered on demand
// (legFrames) from the positions and the per-leg LegState.
//
// Usage: solving the 8 legs of a spider at once.
//
//     // Once per species: one LegModel per leg, then a group of the eight.
//     std::vector<ik::LegModel> models;
//     for (int leg = 0; leg < 8; ++leg) {
//         ik::LegModelDesc d;
//         d.lengths_m = lengths[leg];           // 4 bones
//         d.constraints = constraints[leg];     // cone hip + 3 hinge knees (parent space)
//         d.rest_local_ls = rest_locals[leg];   // localRotations() of the rest frames
//         models.push_back(ik::buildLegModel(d).value());  // check ok() first: the error names the
//         bone
//     }
//     const ik::LegGroup group = ik::LegGroup::build(models).value();
//     std::vector<ik::LegState> state(8, ik::LegState{});   // per creature, kept across frames
//     for (int leg = 0; leg < 8; ++leg) state[leg] = models[leg].restState();
//
//     // Every frame, per creature (or per block of creatures: 8 × count legs):
//     ik::LegGoal goals[8];                     // hip, root frame, target, pole per leg
//     ik::SolveResult results[8];
//     ik::solveLegs(group, ik::FabrikSettings{}, goals, joints_ws /* 8 × 5 vec3 */,
//                   state, results);
//     // Frames only when drawing or exporting:
//     ik::legFrames(models[leg], goals[leg].root_frame_ws, state[leg], leg_joints, leg_frames);
//     // or all eight at once: ik::legFrames(group, goals, state, joints_ws, frames /* 8 × 4 */);

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "tarsus/core/result.h"
#include "tarsus/ik/chain.h"
#include "tarsus/ik/fabrik.h"

namespace tarsus::ik {

/// Largest bone count of a leg with the planar solver (larger legs use the general path).
inline constexpr size_t kMaxLegBones = 8;
/// Legs per batch step (lanes of the vectorised solve).
inline constexpr size_t kLegLanes = 8;

/// How a leg model is solved.
enum class LegShape : uint8_t {
    kBallHip,   ///< ball / cone / elliptical-cone hip (twist limits allowed) + parallel hinge knees
    kYawHip,    ///< a hinge hip whose axis turns the bend plane + parallel hinge knees
    kPitchHip,  ///< every joint a hinge about one axis: a fixed plane
    kGeneral,   ///< anything else: general constrained FABRIK (solveFabrik), frames are state
};

/// "ball_hip", "yaw_hip", "pitch_hip", "general".
const char* toString(LegShape shape);

/// What a leg model is built from (views: nothing is kept).
struct LegModelDesc {
    /// N bone lengths, each > 0 and finite, 1 <= N. unit: meter
    std::span<const float> lengths_m;
    /// N constraints in parent space (bone 0 in the root frame), or empty (unconstrained:
    /// general path).
    std::span<const JointConstraint> constraints;
    /// N local rotations of the rest pose (bone i in bone i-1's frame, bone 0 in the
    /// root frame; see localRotations), or empty for all identity (a straight leg along
    /// the root frame's +Y). Unit quaternions.
    std::span<const quat> rest_local_ls;
};

/// The bend plane state of one leg, kept by the caller across frames (the warm start
/// that joint positions do not carry). 12 bytes.
struct LegState {
    /// Normal of the bend plane (the knees' hinge axis) in the root frame. Unit vector.
    /// Start from LegModel::restState(). default +Z
    vec3 normal_rs{0.0f, 0.0f, 1.0f};
};

/// One leg's per-frame goal. 56 bytes.
struct LegGoal {
    vec3 hip_ws{0.0f};  ///< joint 0 (the hip), world. unit: meter
    /// Orientation of the hip's parent (pelvis or leg frame), world. Unit. default identity
    quat root_frame_ws{1.0f, 0.0f, 0.0f, 0.0f};
    vec3 target_ws{0.0f};  ///< where the foot (last joint) should be. unit: meter
    /// Bend hint: the knees bend toward it; with a ball hip it picks the bend plane.
    /// unit: meter, world
    vec3 pole_ws{0.0f, 1.0f, 0.0f};
};

/// Parameters of the planar solve, precomputed from the desc (internal layout).
struct LegPlanarParams {
    uint8_t planar_bones = 0;  ///< bones in the plane (N for ball and pitch hips, N-1 for yaw)
    uint8_t cone = 0;          ///< ball hip: 0 none, 1 circular, 2 elliptical
    bool twist_limited = false;
    float len[kMaxLegBones] = {};  ///< planar bone lengths. unit: meter
    float reach_m = 0.0f;          ///< sum of planar lengths. unit: meter
    // Relative limit of planar bone k >= 1 (angle from bone k-1 to bone k about the plane
    // normal): arc centre (cos, sin), cosine of the half-width, ends (cos, sin).
    float rel_cx[kMaxLegBones] = {}, rel_cy[kMaxLegBones] = {}, rel_cos_hw[kMaxLegBones] = {};
    float rel_lox[kMaxLegBones] = {}, rel_loy[kMaxLegBones] = {};
    float rel_hix[kMaxLegBones] = {}, rel_hiy[kMaxLegBones] = {};
    // Absolute limit of planar bone 0 (pitch hip; yaw hip at rest angle): root-space
    // directions of the arc's centre and ends, cosine of the half-width.
    vec3 base_c_rs{0.0f}, base_lo_rs{0.0f}, base_hi_rs{0.0f};
    float base_cos_hw = -2.0f;
    vec3 normal_rest_rs{0.0f, 0.0f, 1.0f};  ///< bend plane normal at rest, root space
    vec3 plane_axis_ls{0.0f, 0.0f, 1.0f};   ///< bone 1's hinge axis in bone 0's frame
    /// plane_axis_ls made normal to bone 0's +Y (the hip frame's axis pair for legFrames)
    vec3 plane_axis_o_ls{0.0f, 0.0f, 1.0f};
    /// Bone i's rest direction in bone i-1's frame (bone 0: in the root frame). Unit.
    vec3 rest_dir_ps[kMaxLegBones] = {};
    /// Bone i's hinge axis in bone i-1's frame (i >= 1; unit) and its rest local rotation,
    /// for the frames (legFrames).
    vec3 hinge_axis_ps[kMaxLegBones] = {};
    quat rest_local[kMaxLegBones] = {quat(1, 0, 0, 0), quat(1, 0, 0, 0), quat(1, 0, 0, 0),
                                     quat(1, 0, 0, 0), quat(1, 0, 0, 0), quat(1, 0, 0, 0),
                                     quat(1, 0, 0, 0), quat(1, 0, 0, 0)};
    // Ball hip cone (root space): axis, ref, ref2 = axis × ref, half-angles, cos of the
    // circular half-angle; twist half-angle limits as (cos, sin).
    vec3 cone_axis_rs{0.0f, 1.0f, 0.0f}, cone_ref_rs{1.0f, 0.0f, 0.0f}, cone_ref2_rs{0.0f};
    float cone_ha = kPi, cone_hb = kPi, cone_cos_h = -1.0f;
    float twist_lo_c = 1.0f, twist_lo_s = -1.0f, twist_hi_c = 1.0f, twist_hi_s = 1.0f;
    // Yaw hip: axis u, rest plane normal split along u (m_par, m_perp, u × m_perp), the
    // offset k = l0 (Y · plane_axis), rest coxa direction, and the yaw range relative to
    // rest as an arc (centre, cos half-width, ends).
    vec3 yaw_u_rs{0.0f}, yaw_m_par_rs{0.0f}, yaw_m_perp_rs{0.0f}, yaw_w_rs{0.0f};
    vec3 yaw_coxa_rs{0.0f};
    float yaw_k = 0.0f, yaw_len = 0.0f;
    float yaw_cx = 1.0f, yaw_cy = 0.0f, yaw_cos_hw = -2.0f;
    float yaw_lox = 1.0f, yaw_loy = 0.0f, yaw_hix = 1.0f, yaw_hiy = 0.0f;
};

/// A leg, validated and precomputed once (immutable; share it between every leg of the
/// same description). Build it with buildLegModel.
class LegModel {
public:
    size_t boneCount() const { return bone_count_; }
    LegShape shape() const { return shape_; }
    /// Whether solves take the planar path (not kGeneral).
    bool isPlanar() const { return shape_ != LegShape::kGeneral; }
    std::span<const float> lengths() const { return {lengths_.data(), bone_count_}; }
    std::span<const JointConstraint> constraints() const {
        return {constraints_.data(), has_constraints_ ? bone_count_ : 0};
    }
    std::span<const quat> restLocals() const { return {rest_local_.data(), bone_count_}; }
    /// Sum of the bone lengths. unit: meter
    float reach() const { return reach_m_; }
    /// The state of the rest pose (bend plane normal at rest).
    LegState restState() const { return LegState{planar_.normal_rest_rs}; }
    /// The rest pose for a hip at `goal.hip_ws` with root frame `goal.root_frame_ws`
    /// (N+1 joints): forward kinematics of the rest locals.
    void restPose(const LegGoal& goal, std::span<vec3> joints_ws) const;
    const LegPlanarParams& planar() const { return planar_; }

private:
    friend Result<LegModel> buildLegModel(const LegModelDesc& desc);
    size_t bone_count_ = 0;
    bool has_constraints_ = false;
    LegShape shape_ = LegShape::kGeneral;
    float reach_m_ = 0.0f;
    std::array<float, kMaxLegBones> lengths_{};
    std::array<JointConstraint, kMaxLegBones> constraints_{};
    std::array<quat, kMaxLegBones> rest_local_{};
    LegPlanarParams planar_;
};

/// Validates `desc` and classifies the leg. Errors name the bone and the field, e.g.
/// "bones[2].constraint: hinge axis not unit". Legs with more than kMaxLegBones bones
/// are refused (split them, or solve them with solveFabrik).
Result<LegModel> buildLegModel(const LegModelDesc& desc);

/// Solves one leg (no validation: the model was validated when built; the goal must be
/// finite, which is checked cheaply). `joints_ws` (N+1) is the warm start and the result;
/// `state` is updated. `frames_ws` (N): planar models write the bone frames there when it
/// is not empty (frames on demand); general models need it (it is their warm start too).
/// Never allocates. When the planar solve leaves a hip limit violated (a twist limit that
/// forbids every bend plane reaching the target), the general constrained FABRIK takes
/// over from the warm start; with `general_fallback` false it does not, and the planar pose
/// is returned with status kIterationLimit (a caller with its own recovery saves the cost:
/// the general solve rarely does better there).
SolveResult solveLeg(const LegModel& model, const FabrikSettings& settings, const LegGoal& goal,
                     std::span<vec3> joints_ws, LegState& state, std::span<quat> frames_ws = {},
                     bool general_fallback = true);

/// Bone frames (N, world) of a planar leg from its joints and state: the hip's frame from
/// the coxa direction and the bend plane normal, each knee's by rotation recovery about
/// its hinge from the rest pose (axis A × B, angle acos A · B). General models: not
/// available (their frames are the state solveLeg keeps); returns false.
bool legFrames(const LegModel& model, const quat& root_frame_ws, const LegState& state,
               std::span<const vec3> joints_ws, std::span<quat> frames_ws);

/// Planar leg models of one shape (same bone count, hip kind and cone kind), laid out as
/// structure of arrays for the batch solve: leg j of a batch uses model j % size().
class LegGroup {
public:
    LegGroup();
    ~LegGroup();
    LegGroup(const LegGroup&);
    LegGroup(LegGroup&&) noexcept;
    LegGroup& operator=(const LegGroup&);
    LegGroup& operator=(LegGroup&&) noexcept;

    /// Fails (one-line error) when `models` is empty, holds a general model, or mixes shapes.
    static Result<LegGroup> build(std::span<const LegModel> models);
    size_t size() const { return models_.size(); }
    size_t boneCount() const { return models_.empty() ? 0 : models_[0].boneCount(); }
    const LegModel& model(size_t j) const { return models_[j % models_.size()]; }

    struct Block;  ///< eight lanes of parameters (internal)

private:
    friend void solveLegs(const LegGroup&, const FabrikSettings&, std::span<const LegGoal>,
                          std::span<vec3>, std::span<LegState>, std::span<SolveResult>, bool);
    friend bool legFrames(const LegGroup&, std::span<const LegGoal>, std::span<const LegState>,
                          std::span<const vec3>, std::span<quat>);
    std::vector<LegModel> models_;
    std::vector<Block> blocks_;  // lcm(size, 8) / 8 blocks: block b serves legs 8b .. 8b+7
};

/// Solves goals.size() legs eight at a time, vectorised across legs: leg j uses
/// group.model(j), its joints are joints_ws[j·(N+1) .. j·(N+1)+N], its state states[j],
/// its result results[j]. Same answers as solveLeg (to float rounding). Never allocates.
/// Sizes that do not match leave everything untouched and set every result to
/// kInvalidInput. `general_fallback` is solveLeg's: false returns a lane the planar solve
/// left outside a hip limit as its planar pose with kIterationLimit.
void solveLegs(const LegGroup& group, const FabrikSettings& settings,
               std::span<const LegGoal> goals, std::span<vec3> joints_ws,
               std::span<LegState> states, std::span<SolveResult> results,
               bool general_fallback = true);

/// legFrames for goals.size() legs of a group, eight at a time, vectorised across legs (the
/// same frames to float rounding): leg j's root frame is goals[j].root_frame_ws, its state
/// states[j], its joints joints_ws[j·(N+1) .. j·(N+1)+N] and its frames
/// frames_ws[j·N .. j·N+N-1]. Sizes that do not match return false and write nothing.
/// Never allocates.
bool legFrames(const LegGroup& group, std::span<const LegGoal> goals,
               std::span<const LegState> states, std::span<const vec3> joints_ws,
               std::span<quat> frames_ws);

}  // namespace tarsus::ik
