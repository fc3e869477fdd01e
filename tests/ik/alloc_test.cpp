// No allocation in a solve once the workspace is sized: operator new is counted.

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>

#include "ik_test_util.h"
#include "tarsus/ik/ccd.h"
#include "tarsus/ik/fabrik.h"
#include "tarsus/ik/gradient.h"
#include "tarsus/ik/jacobian.h"
#include "tarsus/ik/leg.h"
#include "tarsus/ik/scenes.h"
#include "tarsus/ik/tree.h"

// The replaced operators below pair malloc with free by design; once GCC inlines a
// container's allocate and deallocate into one function it sees free() on memory from
// operator new and warns.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
std::atomic<long> g_allocations{0};
}

// Every plain form is replaced, so that each allocation is freed by its own kind.
void* operator new(std::size_t size) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept {
    return operator new(size, t);
}
// Over-aligned forms (the leg group's eight-lane blocks are 32-byte aligned).
void* operator new(std::size_t size, std::align_val_t a) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    const std::size_t al = std::size_t(a);
    if (void* p = std::aligned_alloc(al, (std::max<std::size_t>(size, 1) + al - 1) / al * al))
        return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t a) { return operator new(size, a); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

using namespace tarsus;
using namespace tarsus::ik;
using namespace tarsus::ik::test;

TEST_CASE("solvers allocate nothing after the workspace is sized", "[ik][alloc]") {
    SECTION("every chain solver, constrained and not") {
        for (Limits mode : {Limits::kFree, Limits::kMixed}) {
            Rng rng(42 + uint64_t(mode));
            TestChain c = randomChain(rng, 6, mode);
            std::vector<vec3> targets;
            for (int k = 0; k < 20; ++k) targets.push_back(reachableTarget(rng, c));
            JacobianWorkspace ws;
            ws.reserve(7, 1);
            const ChainView v = c.view();
            const long before = g_allocations.load();
            for (const vec3& t : targets) {
                solveFabrik(FabrikSettings{}, v, t);
                solveCcd(CcdSettings{}, v, t);
                solveGradientDescent(GradientSettings{}, v, t);
                for (JacobianMethod m :
                     {JacobianMethod::kTranspose, JacobianMethod::kPseudoInverse,
                      JacobianMethod::kDampedLeastSquares, JacobianMethod::kSelectivelyDamped}) {
                    JacobianSettings s;
                    s.method = m;
                    solveJacobian(s, v, t, ws);
                }
            }
            REQUIRE(g_allocations.load() == before);
        }
    }
    SECTION("leg solves, one at a time and eight at a time") {
        ChainModel leg = buildSpiderLeg(true);
        std::vector<quat> rest(leg.lengths_m.size());
        localRotations(leg.frames_ws, leg.root_frame_ws, rest);
        const LegModel model = buildLegModel({leg.lengths_m, leg.constraints, rest}).value();
        const LegGroup group = LegGroup::build(std::vector<LegModel>(8, model)).value();
        std::vector<vec3> joints;
        for (int l = 0; l < 8; ++l)
            joints.insert(joints.end(), leg.joints_ws.begin(), leg.joints_ws.end());
        std::vector<LegState> states(8, model.restState());
        std::vector<LegGoal> goals(8);
        std::vector<SolveResult> results(8);
        std::vector<quat> frames(leg.lengths_m.size());
        Rng rng(5);
        const long before = g_allocations.load();
        for (int k = 0; k < 20; ++k) {
            for (LegGoal& g : goals) {
                g.hip_ws = leg.joints_ws[0];
                g.target_ws = leg.joints_ws.back() + rng.unitVector() * 0.05f;
                g.pole_ws = leg.pole_ws;
            }
            solveLegs(group, FabrikSettings{}, goals, joints, states, results);
            solveLeg(model, FabrikSettings{}, goals[0], leg.joints_ws, states[0], frames);
            legFrames(model, goals[0].root_frame_ws, states[0], leg.joints_ws, frames);
        }
        REQUIRE(g_allocations.load() == before);
    }
    SECTION("tree solvers") {
        TreeModel t = buildDoubleYTree();
        TreeWorkspace tws;
        tws.reserve(t.joints_ws.size());
        JacobianWorkspace jws;
        jws.reserve(t.joints_ws.size(), t.effectors.size());
        std::vector<vec3> targets;
        for (int32_t e : t.effectors)
            targets.push_back(t.joints_ws[size_t(e)] + vec3(0.05f, -0.1f, 0.02f));
        const TreeView v = t.view();
        const long before = g_allocations.load();
        solveFabrikTree(FabrikTreeSettings{}, v, targets, tws);
        for (JacobianMethod m : {JacobianMethod::kTranspose, JacobianMethod::kSelectivelyDamped}) {
            JacobianSettings s;
            s.method = m;
            solveJacobian(s, v, targets, jws);
        }
        REQUIRE(g_allocations.load() == before);
    }
}
