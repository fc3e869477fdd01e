#pragma once
// Trees of bones with several end effectors (a body with legs, Buss & Kim's Y shapes),
// and multi-effector FABRIK on them.

#include <cstdint>
#include <span>
#include <vector>

#include "tarsus/ik/chain.h"

namespace tarsus::ik {

/// A tree over caller-owned arrays. Joints are sorted so that parents come first.
struct TreeView {
    /// M joint positions, [0] = root (never moved). In/out (warm start). unit: meter, world
    std::span<vec3> joints_ws;
    /// M parent indices: parents[0] = -1, and 0 <= parents[k] < k for k >= 1.
    std::span<const int32_t> parents;
    /// M lengths: lengths_m[k] is the bone parents[k] → k (lengths_m[0] is ignored).
    /// Each >= 0 and finite. unit: meter
    std::span<const float> lengths_m;
    /// E distinct joint indices (>= 1) that are end effectors; targets are given per effector.
    std::span<const int32_t> effectors;
};

/// Sizes, parent order, finiteness, distinct effectors.
bool isValid(const TreeView& tree);

struct FabrikTreeSettings {
    /// Upper bound on backward+forward passes, >= 1. default 20
    int max_iterations = 20;
    /// Largest distance effector ↔ target at which the solve stops, > 0. unit: meter. default 1e-4
    float tolerance_m = 1e-4f;
    /// Stop when an iteration improves the largest error by less than this fraction of
    /// the tolerance, >= 0; 0 disables it. default 1e-3
    float min_progress_fraction = 1e-3f;
};

/// Scratch for solveFabrikTree, owned by the caller and reused across frames.
class TreeWorkspace {
public:
    /// Sizes the workspace for trees of up to `joints` joints (allocates here only).
    void reserve(size_t joints);
    size_t capacity() const { return count_.size(); }

private:
    friend SolveResult solveFabrikTree(const FabrikTreeSettings&, const TreeView&,
                                       std::span<const vec3>, TreeWorkspace&);
    std::vector<vec3> sum_;          // per joint: sum of the positions its children propose
    std::vector<int32_t> count_;     // per joint: number of proposals
    std::vector<uint8_t> active_;    // per joint: an effector below (or at) it
    std::vector<int32_t> children_;  // per joint: children with an effector below
    std::vector<int32_t> path_;      // one branch, effector first (closed-form finish)
};

/// Multi-effector FABRIK (Aristidou & Lasenby 2011, section 4.2): a backward pass from
/// every end effector toward the root, each sub-base (a joint where branches meet)
/// placed at the centroid of the positions its branches propose; then a forward pass
/// from the root out to every effector. Joints with no effector below them follow
/// their parents. Branches that converge only linearly (targets near their full
/// extension) are finished in closed form from their sub-base. `targets_ws` has one target per
/// effector. error_m is the largest effector error. kUnreachable when some target is beyond its
/// branch's reach; the workspace must hold the tree (else kInvalidInput). No allocation.
SolveResult solveFabrikTree(const FabrikTreeSettings& settings, const TreeView& tree,
                            std::span<const vec3> targets_ws, TreeWorkspace& workspace);

}  // namespace tarsus::ik
