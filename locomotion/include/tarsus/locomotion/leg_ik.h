#pragma once
// Legs as ik chains: the rest pose of a leg, its JointDesc limits converted into
// ik::JointConstraint (in each bone's parent space), and the per-frame solve.

#include <span>

#include "tarsus/ik/chain.h"
#include "tarsus/ik/fabrik.h"
#include "tarsus/locomotion/morphology.h"

namespace tarsus::loco {

/// The leg frame in body space: x = outward (hip → rest foot, horizontal), y = body up,
/// z = x × y (the pitch axis). As a rotation leg → body.
quat legFrame(const LegDesc& leg);

/// Rest pose of a leg in body space: joints_bs (N+1, hip first) reaching rest_foot_bs in
/// the leg's vertical plane, knees toward the bend hint; frames_bs (N, ik conventions,
/// root frame = legFrame). Needs a valid leg (validateCreature()).
void legRestPose(const LegDesc& leg, std::span<vec3> joints_bs, std::span<quat> frames_bs);

/// The leg's joint limits as ik constraints, relative to its rest pose (frames_bs from
/// legRestPose()). Free joints give ConstraintType::kNone.
void legConstraints(const LegDesc& leg, std::span<const quat> rest_frames_bs,
                    std::span<ik::JointConstraint> out);

enum class LegSolve : uint8_t { kConstrained, kUnconstrained, kTwoBone };

/// One leg solve: FABRIK (constrained or not) or analytic two-bone. The chain's
/// joints_ws[0] must already be at the hip. Two-bone falls back to FABRIK for legs that
/// are not two-bone. Constrained: when the constrained solve does not reach the target,
/// the leg is solved again without limits from the same warm start (and kept that way
/// only if it gets closer), so that a planted foot never slides because the solver
/// stalled against its limits. `fell_back` (optional) tells whether that happened.
ik::SolveResult solveLeg(LegSolve kind, const ik::FabrikSettings& settings,
                         const ik::ChainView& chain, const vec3& target_ws,
                         bool* fell_back = nullptr);

/// One solve of the given kind and nothing else: two-bone for two-bone legs (FABRIK
/// without limits for others), FABRIK with or without the chain's limits.
ik::SolveResult solveLegOnce(LegSolve kind, const ik::FabrikSettings& settings,
                             const ik::ChainView& chain, const vec3& target_ws);

/// Ground-aware correction of a solved leg: FABRIK passes (root and end effector pinned
/// to the hip and `target_ws`) in which every interior joint k (1..N-1) whose height
/// along `up_ws` is below `floor_m[k]` is pushed back up to it along up. `floor_m` has
/// N+1 entries (heights along up; -infinity for "no floor"; [0] and [N] are ignored).
/// Lengths stay exact; frames_ws (if given) follow by shortest-arc rotation. Returns the
/// distance end effector ↔ target afterwards. With `last_dir` (a unit vector; 3 bones or
/// more) the last bone is set along it from the target (e.g. straight up, for a foot
/// placed against a riser) and the rest of the chain reaches its top. unit: meter
float liftLegAboveFloors(const ik::ChainView& chain, const vec3& target_ws, const vec3& up_ws,
                         std::span<const float> floor_m, float tolerance_m, int iterations,
                         const vec3* last_dir = nullptr);
/// The same with one half-space per joint: joint k is kept where dot(n, p) >= w for
/// planes[k] = (n, w) (n unit; w = -infinity for none), pushed out along n.
float liftLegOutside(const ik::ChainView& chain, const vec3& target_ws, const vec3& up_ws,
                     std::span<const vec4> planes, float tolerance_m, int iterations,
                     const vec3* last_dir = nullptr);

}  // namespace tarsus::loco
