#pragma once
// FABRIK (Forward And Backward Reaching Inverse Kinematics, Aristidou & Lasenby 2011)
// on a single chain, with optional joint constraints, bend hint and rotation recovery.
// The solve works in place on the ChainView and allocates nothing.

#include "tarsus/core/result.h"
#include "tarsus/ik/chain.h"

namespace tarsus::ik {

struct FabrikSettings {
    /// Upper bound on backward+forward passes, >= 1. default 10
    int max_iterations = 10;
    /// Distance end effector ↔ target at which the solve stops, > 0. unit: meter. default 1e-4
    float tolerance_m = 1e-4f;
    /// Stop early when an iteration improves the error by less than this fraction of
    /// the tolerance (the chain is stuck against its limits), >= 0; 0 disables it.
    /// default 1e-3
    float min_progress_fraction = 1e-3f;
};

/// Solves `chain` so that its end effector reaches `target_ws` (world, meter).
/// - Warm start: starts from the current joints_ws (and frames_ws); returns with 0
///   iterations when the end effector is already within tolerance.
/// - Unreachable targets (farther from the root than the chain's length) stretch the
///   chain toward the target; status kUnreachable.
/// - With constraints, every bone direction is projected into its limits in each forward
///   pass and frames_ws is updated by rotation recovery; without constraints, frames_ws
///   (if given) is recovered once at the end.
/// - With use_pole, interior joints are first rotated about the line through their
///   neighbours toward pole_ws (this does not move the end effector).
SolveResult solveFabrik(const FabrikSettings& settings, const ChainView& chain,
                        const vec3& target_ws);

/// Analytic 3D two-bone solve (N must be 2), for level of detail: law of cosines, the
/// knee in the plane through root, target and pole_ws (or the current knee when
/// use_pole is false). With constraints, each bone direction is then projected into its
/// limits (the target may then be missed; status kIterationLimit). Frames are recovered
/// when frames_ws is given. iterations is 1.
SolveResult solveTwoBone(const ChainView& chain, const vec3& target_ws);

/// An unconstrained two-bone limb validated and precomputed once (immutable; share it
/// between limbs of the same lengths), for the per-frame form of solveTwoBone below. Build
/// it with buildTwoBoneModel.
class TwoBoneModel {
public:
    float length0() const { return terms_[0]; }            ///< unit: meter
    float length1() const { return terms_[1]; }            ///< unit: meter
    float reach() const { return terms_[0] + terms_[1]; }  ///< unit: meter

private:
    friend Result<TwoBoneModel> buildTwoBoneModel(float length0_m, float length1_m);
    friend struct TwoBoneAccess;
    /// The two lengths, then the terms the closed form derives from them (internal layout).
    float terms_[7] = {};
};

/// A two-bone model from its bone lengths (each > 0, finite and at most 10 km); the error
/// names the length.
Result<TwoBoneModel> buildTwoBoneModel(float length0_m, float length1_m);

/// One two-bone limb's per-frame goal. 56 bytes.
struct TwoBoneGoal {
    vec3 root_ws{0.0f};  ///< joint 0, world. unit: meter
    /// Orientation of the root's parent, world: only the degenerate cases use it (a target
    /// on the root, a hint on the reach line). Unit. default identity
    quat root_frame_ws{1.0f, 0.0f, 0.0f, 0.0f};
    vec3 target_ws{0.0f};            ///< where joint 2 should be. unit: meter
    vec3 pole_ws{0.0f, 1.0f, 0.0f};  ///< bend hint, world. unit: meter
    /// Whether pole_ws is the bend hint; if not, the current knee (joints_ws[1]) is.
    bool use_pole = true;
};

/// The same closed form as solveTwoBone on a ChainView (same pose, same frames, bit for
/// bit), with the limb validated once in `model` instead of on every call. Per call the
/// root frame and the frames' norms are checked; the root, target and hint are checked by
/// the closed form's own range tests (a non-finite one fails them) and then, on the way to
/// the general form, explicitly. `joints_ws` (3 joints) is written, joint 0 set to the
/// goal's root; joints 1 and 2 are read only as the hint (without use_pole) and as old
/// directions. `frames_ws` is empty (positions only) or the 2 bone frames, kept across
/// frames as the warm start's state (each turns by the shortest arc to its new
/// direction). Invalid goals, frames or an unbuilt model give kInvalidInput with nothing
/// written.
SolveResult solveTwoBone(const TwoBoneModel& model, const TwoBoneGoal& goal,
                         std::span<vec3, 3> joints_ws, std::span<quat> frames_ws);

}  // namespace tarsus::ik
