#include "tarsus/ik/tree.h"

#include "ik_test_util.h"
#include "tarsus/ik/jacobian.h"
#include "tarsus/ik/scenes.h"

using namespace tarsus;
using namespace tarsus::ik;
using namespace tarsus::ik::test;

namespace {

/// A random pose of the tree (random bone directions) and its effector positions.
std::vector<vec3> randomTargets(Rng& rng, const TreeModel& rest) {
    TreeModel t = rest;
    for (size_t k = 1; k < t.joints_ws.size(); ++k) {
        vec3 d = rng.unitVector();
        if (d.y < 0.0f) d.y = -d.y;  // keep the pose upright, as in Buss & Kim's demos
        t.joints_ws[k] = t.joints_ws[size_t(t.parents[k])] + d * t.lengths_m[k];
    }
    std::vector<vec3> targets;
    for (int32_t e : t.effectors) targets.push_back(t.joints_ws[size_t(e)]);
    return targets;
}

bool treeLengthsPreserved(const TreeModel& t) {
    for (size_t k = 1; k < t.joints_ws.size(); ++k) {
        const float d = glm::distance(t.joints_ws[k], t.joints_ws[size_t(t.parents[k])]);
        if (std::abs(d - t.lengths_m[k]) > 1e-5f * std::max(t.lengths_m[k], 0.1f)) return false;
    }
    return true;
}

using TreeSolver = std::function<SolveResult(const TreeView&, std::span<const vec3>)>;

void treeProperties(const TreeSolver& solve, double min_rate_y, double min_rate_double_y) {
    for (int shape = 0; shape < 2; ++shape) {
        const TreeModel rest = shape == 0 ? buildYTree() : buildDoubleYTree();
        const double min_rate = shape == 0 ? min_rate_y : min_rate_double_y;
        SECTION(std::string("reachable targets are reached, lengths kept, root fixed: ") +
                (shape == 0 ? "Y" : "double Y")) {
            int reached = 0;
            const int seeds = 200;
            for (int s = 0; s < seeds; ++s) {
                Rng rng(uint64_t(s) * 977u + uint64_t(shape));
                TreeModel t = rest;
                const std::vector<vec3> targets = randomTargets(rng, rest);
                const SolveResult r = solve(t.view(), targets);
                REQUIRE(r.status != SolveStatus::kInvalidInput);
                REQUIRE(std::memcmp(&t.joints_ws[0], &rest.joints_ws[0], sizeof(vec3)) == 0);
                REQUIRE(treeLengthsPreserved(t));
                for (const vec3& p : t.joints_ws) REQUIRE(isFinite(p));
                reached += r.status == SolveStatus::kReached;
            }
            const double rate = double(reached) / seeds;
            INFO("success rate " << rate);
            CHECK(rate >= min_rate);
        }
    }
    SECTION("unreachable, degenerate and invalid input") {
        TreeModel t = buildYTree();
        std::vector<vec3> far = {vec3(-5, 5, 0), vec3(5, 5, 0)};
        REQUIRE(solve(t.view(), far).status == SolveStatus::kUnreachable);
        REQUIRE(treeLengthsPreserved(t));
        t = buildYTree();
        for (vec3& p : t.joints_ws) p = vec3(0);
        std::vector<vec3> at_root = {vec3(0), vec3(0)};
        REQUIRE(solve(t.view(), at_root).status != SolveStatus::kInvalidInput);
        for (const vec3& p : t.joints_ws) REQUIRE(isFinite(p));
        REQUIRE(treeLengthsPreserved(t));
        t = buildYTree();
        std::vector<vec3> bad = {vec3(NAN, 0, 0), vec3(0)};
        REQUIRE(solve(t.view(), bad).status == SolveStatus::kInvalidInput);
        bad = {vec3(INFINITY, 0, 0), vec3(0)};
        REQUIRE(solve(t.view(), bad).status == SolveStatus::kInvalidInput);
        std::vector<vec3> one = {vec3(0)};
        REQUIRE(solve(t.view(), one).status == SolveStatus::kInvalidInput);
        t.parents[3] = 5;  // a parent after its child
        REQUIRE(solve(t.view(), at_root).status == SolveStatus::kInvalidInput);
    }
    SECTION("the same input gives bitwise the same output") {
        for (int s = 0; s < 30; ++s) {
            Rng rng(uint64_t(s) + 4000);
            TreeModel a = buildDoubleYTree(), b = a;
            const std::vector<vec3> targets = randomTargets(rng, a);
            solve(a.view(), targets);
            solve(b.view(), targets);
            REQUIRE(std::memcmp(a.joints_ws.data(), b.joints_ws.data(),
                                a.joints_ws.size() * sizeof(vec3)) == 0);
        }
    }
}

}  // namespace

TEST_CASE("solveFabrikTree properties", "[ik][tree][fabrik]") {
    TreeWorkspace ws;
    ws.reserve(64);
    FabrikTreeSettings s;
    s.max_iterations = 100;
    // Random poses far from the start, 100 iterations (the bench's budget): the sub-bases
    // move by the branches that pull and segments near full extension are finished in
    // closed form (measured: 100 % on both; with plain centroids the bench measured 96 % and
    // 55 % on its moving targets).
    treeProperties(
        [&](const TreeView& t, std::span<const vec3> g) { return solveFabrikTree(s, t, g, ws); },
        0.995, 0.995);
    SECTION("a workspace that is too small is invalid input") {
        TreeWorkspace small;
        small.reserve(3);
        TreeModel t = buildYTree();
        std::vector<vec3> targets = {vec3(0), vec3(0)};
        REQUIRE(solveFabrikTree(s, t.view(), targets, small).status == SolveStatus::kInvalidInput);
    }
}

TEST_CASE("solveJacobian tree properties", "[ik][tree][jacobian]") {
    JacobianWorkspace ws;
    JacobianSettings s;
    s.method = JacobianMethod::kSelectivelyDamped;
    s.max_iterations = 300;
    treeProperties(
        [&](const TreeView& t, std::span<const vec3> g) { return solveJacobian(s, t, g, ws); },
        0.95, 0.9);
}
