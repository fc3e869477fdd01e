// FABRIK with several end effectors on a tree.
//
// Design note. Aristidou & Lasenby (Graphical Models 73(5), 2011, section 4.2) extend
// FABRIK to trees: the backward stage runs from every end effector inward until it
// meets a sub-base (a joint shared by several branches); the sub-base is put at the
// centroid of the positions the branches ask for, and the pass continues from it to
// the root. The forward stage then runs from the root outward along every branch. With
// parents stored before their children, both stages are single loops over the joint
// array: decreasing indices visit every child before its parent (so all proposals for a
// sub-base are in when it is placed), increasing indices every parent before its
// children. An effector that is also a sub-base stays on its own target.

#include "tarsus/ik/tree.h"

#include <algorithm>

#include "chain_internal.h"

namespace tarsus::ik {

bool isValid(const TreeView& tree) {
    const size_t m = tree.joints_ws.size();
    if (m < 2 || tree.parents.size() != m || tree.lengths_m.size() != m) return false;
    if (tree.parents[0] != -1 || tree.effectors.empty()) return false;
    for (size_t k = 1; k < m; ++k) {
        if (tree.parents[k] < 0 || size_t(tree.parents[k]) >= k) return false;
        if (!(tree.lengths_m[k] >= 0.0f) || !isFinite(tree.lengths_m[k])) return false;
    }
    for (const vec3& p : tree.joints_ws)
        if (!isFinite(p)) return false;
    for (size_t a = 0; a < tree.effectors.size(); ++a) {
        const int32_t e = tree.effectors[a];
        if (e < 1 || size_t(e) >= m) return false;
        for (size_t b = 0; b < a; ++b)
            if (tree.effectors[b] == e) return false;
    }
    return true;
}

void TreeWorkspace::reserve(size_t joints) {
    sum_.assign(joints, vec3(0));
    count_.assign(joints, 0);
    active_.assign(joints, 0);
    children_.assign(joints, 0);
    path_.assign(joints, 0);
}

namespace {

float maxError(const TreeView& tree, std::span<const vec3> targets) {
    float e = 0.0f;
    for (size_t l = 0; l < tree.effectors.size(); ++l)
        e = std::max(e, glm::distance(tree.joints_ws[size_t(tree.effectors[l])], targets[l]));
    return e;
}

bool anyUnreachable(const TreeView& tree, std::span<const vec3> targets, float tol) {
    for (size_t l = 0; l < tree.effectors.size(); ++l) {
        float reach = 0.0f;
        for (int32_t k = tree.effectors[l]; k > 0; k = tree.parents[size_t(k)])
            reach += tree.lengths_m[size_t(k)];
        if (glm::distance(tree.joints_ws[0], targets[l]) > reach - tol) return true;
    }
    return false;
}

}  // namespace

SolveResult solveFabrikTree(const FabrikTreeSettings& settings, const TreeView& tree,
                            std::span<const vec3> targets_ws, TreeWorkspace& ws) {
    if (settings.max_iterations < 1 || !(settings.tolerance_m > 0.0f) ||
        !isFinite(settings.tolerance_m) || !(settings.min_progress_fraction >= 0.0f) ||
        !isValid(tree) || targets_ws.size() != tree.effectors.size() ||
        ws.capacity() < tree.joints_ws.size())
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    for (const vec3& t : targets_ws)
        if (!isFinite(t)) return {SolveStatus::kInvalidInput, 0, 0.0f};

    const size_t m = tree.joints_ws.size();
    vec3* p = tree.joints_ws.data();
    const int32_t* parent = tree.parents.data();
    const float* len = tree.lengths_m.data();
    const float tol = settings.tolerance_m;

    detail::ensureTreeLengths(p, parent, len, m);
    float error = maxError(tree, targets_ws);
    const bool unreachable = anyUnreachable(tree, targets_ws, tol);
    if (error <= tol) return {SolveStatus::kReached, 0, error};

    // Active joints: 2 = effector, 1 = an effector somewhere below, 0 = none.
    std::fill(ws.active_.begin(), ws.active_.begin() + std::ptrdiff_t(m), uint8_t(0));
    for (int32_t e : tree.effectors) ws.active_[size_t(e)] = 2;  // 2: effector
    for (size_t k = m - 1; k >= 1; --k)
        if (ws.active_[k] && !ws.active_[size_t(parent[k])]) ws.active_[size_t(parent[k])] = 1;

    std::fill(ws.children_.begin(), ws.children_.begin() + std::ptrdiff_t(m), 0);
    for (size_t k = 1; k < m; ++k)
        if (ws.active_[k]) ++ws.children_[size_t(parent[k])];

    constexpr float kSlowRatio = 0.5f;                    // an iteration keeping more error: linear
    const float kStill_m = 0.01f * settings.tolerance_m;  // a proposal this close: no pull
    const float min_progress = settings.min_progress_fraction * tol;
    const vec3 root = p[0];
    // The closed-form finish of the segment ending at k (from k up to the nearest sub-base,
    // effector or the root) toward `goal`.
    const auto finishSegment = [&](int32_t k, const vec3& goal) {
        size_t cnt = 0;
        ws.path_[cnt++] = k;
        do {
            k = parent[size_t(k)];
            ws.path_[cnt++] = k;
        } while (k > 0 && ws.children_[size_t(k)] == 1 && ws.active_[size_t(k)] != 2);
        std::reverse(ws.path_.begin(), ws.path_.begin() + std::ptrdiff_t(cnt));
        detail::finishTwoPart(p, ws.path_.data(), cnt, goal);
    };
    bool finish = false;
    float prev_error = error;
    int it = 0;
    while (it < settings.max_iterations) {
        ++it;
        std::fill(ws.sum_.begin(), ws.sum_.begin() + std::ptrdiff_t(m), vec3(0));
        std::fill(ws.count_.begin(), ws.count_.begin() + std::ptrdiff_t(m), 0);
        for (size_t l = 0; l < tree.effectors.size(); ++l) {
            const size_t e = size_t(tree.effectors[l]);
            ws.sum_[e] = targets_ws[l];
            ws.count_[e] = -1;  // pinned
        }
        // Backward: children before parents; the root is not moved.
        // A joint moves by the mean of the displacements its branches ask for, counting only
        // the branches that ask (a branch that reaches its targets from where the joint is
        // proposes it unchanged and does not drag the others' pull toward zero).
        for (size_t k = m - 1; k >= 1; --k) {
            if (!ws.active_[k]) continue;
            const vec3 q = ws.count_[k] < 0    ? ws.sum_[k]
                           : ws.count_[k] == 0 ? p[k]
                                               : p[k] + ws.sum_[k] / float(ws.count_[k]);
            p[k] = q;
            ws.sum_[k] = q;  // kept for the closed-form finish of the forward pass
            const size_t pk = size_t(parent[k]);
            if (pk == 0 || ws.count_[pk] < 0) continue;
            const vec3 d = safeNormalize(p[pk] - q, safeNormalize(root - q, vec3(0, -1, 0)));
            const vec3 move = q + d * len[k] - p[pk];
            if (glm::dot(move, move) <= kStill_m * kStill_m) continue;
            ws.sum_[pk] += move;
            ws.count_[pk] += 1;
        }
        // Forward: parents before children, every branch (inactive ones are dragged).
        for (size_t k = 1; k < m; ++k) {
            const size_t pk = size_t(parent[k]);
            const vec3 d = safeNormalize(p[k] - p[pk], safeNormalize(p[pk] - root, vec3(0, 1, 0)));
            p[k] = p[pk] + d * len[k];
            if (!finish || !ws.active_[k]) continue;
            if (ws.active_[k] == 2) {
                for (size_t l = 0; l < tree.effectors.size(); ++l)
                    if (size_t(tree.effectors[l]) == k) finishSegment(int32_t(k), targets_ws[l]);
            } else if (ws.children_[k] > 1) {
                finishSegment(int32_t(k), ws.sum_[k]);
            }
        }
        const float e = maxError(tree, targets_ws);
        // Linear convergence (branches near full extension): the next forward pass lands
        // every segment on its backward-pass position (sub-bases) or target (effectors)
        // in closed form.
        finish = it >= 2 && e > kSlowRatio * prev_error;
        prev_error = e;
        const float gain = error - e;
        error = e;
        if (error <= tol || (gain >= 0.0f && gain < min_progress)) break;
    }
    SolveStatus status = SolveStatus::kIterationLimit;
    if (error <= tol)
        status = SolveStatus::kReached;
    else if (unreachable)
        status = SolveStatus::kUnreachable;
    return {status, it, error};
}

}  // namespace tarsus::ik
