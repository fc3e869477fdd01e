// No allocation in a solve once the workspace is sized: operator new is counted.

#include <atomic>
#include <cstdlib>
#include <new>

#include "ik_test_util.h"
#include "tarsus/ik/ccd.h"
#include "tarsus/ik/fabrik.h"
#include "tarsus/ik/gradient.h"
#include "tarsus/ik/jacobian.h"
#include "tarsus/ik/scenes.h"
#include "tarsus/ik/tree.h"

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
