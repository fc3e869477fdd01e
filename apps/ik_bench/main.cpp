// tarsus-ik-bench: every IK solver on the same targets, in one run.
//
// Cases (see docs/ik.md): chains of 3, 4, 10 and 20 joints (one ball joint per bone,
// 1 m long in total) with random reachable targets (forward kinematics of random
// poses, each solve cold from the same bent start pose), unreachable targets (1.5×
// the reach) and a moving target (1 cm steps, warm-started); Buss & Kim's Y and double
// Y trees with effector targets moving along sinusoids (warm-started); a spider leg (3
// bones, hinge knees, bend hint) following a walking foot path (warm-started), with and
// without its limits, against `spider_leg_walk_bare`: the plainest positions-only FABRIK,
// written below (no frames, no validation, no limits), the yardstick the leg solver's
// ratios are taken against in the same run. Prints a table and, with --json, writes the
// results.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ik_bench_cli.h"
#include "tarsus/core/rng.h"
#include "tarsus/ik/ccd.h"
#include "tarsus/ik/fabrik.h"
#include "tarsus/ik/gradient.h"
#include "tarsus/ik/jacobian.h"
#include "tarsus/ik/leg.h"
#include "tarsus/ik/scenes.h"
#include "tarsus/ik/tree.h"

using namespace tarsus;
using namespace tarsus::ik;

namespace {

constexpr float kTolerance_m = 1e-4f;
constexpr size_t kBatch = 16;  // solves per timed batch

struct Row {
    std::string name, solver;
    double success_rate = 0, iterations_mean = 0, iterations_p99 = 0, ns_median = 0, error_mean = 0;
    int solves = 0;
};

struct Sampler {
    std::vector<int> iterations;
    std::vector<float> errors;
    std::vector<double> batch_ns;
    int successes = 0;

    Row finish(const std::string& name, const std::string& solver) {
        Row r;
        r.name = name;
        r.solver = solver;
        r.solves = int(iterations.size());
        if (iterations.empty()) return r;
        r.success_rate = double(successes) / double(iterations.size());
        double it_sum = 0, e_sum = 0;
        for (int i : iterations) it_sum += i;
        for (float e : errors) e_sum += e;
        r.iterations_mean = it_sum / double(iterations.size());
        r.error_mean = e_sum / double(errors.size());
        std::vector<int> sorted = iterations;
        std::sort(sorted.begin(), sorted.end());
        r.iterations_p99 =
            sorted[std::min(sorted.size() - 1, size_t(0.99 * double(sorted.size())))];
        std::sort(batch_ns.begin(), batch_ns.end());
        r.ns_median = batch_ns.empty() ? 0.0 : batch_ns[batch_ns.size() / 2];
        return r;
    }
};

using Clock = std::chrono::steady_clock;
double nsSince(Clock::time_point t0) {
    return double(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
}

// ---- chains -------------------------------------------------------------------------

using ChainSolve = std::function<SolveResult(const ChainView&, const vec3&)>;

struct ChainSolver {
    std::string name;
    ChainSolve solve;
};

std::vector<ChainSolver> chainSolvers(JacobianWorkspace& ws, bool quick) {
    std::vector<ChainSolver> out;
    FabrikSettings fabrik;
    fabrik.max_iterations = 100;
    fabrik.tolerance_m = kTolerance_m;
    out.push_back(
        {"fabrik", [=](const ChainView& c, const vec3& t) { return solveFabrik(fabrik, c, t); }});
    CcdSettings ccd;
    ccd.max_iterations = 100;
    ccd.tolerance_m = kTolerance_m;
    out.push_back({"ccd", [=](const ChainView& c, const vec3& t) { return solveCcd(ccd, c, t); }});
    const std::pair<JacobianMethod, int> jacobians[] = {{JacobianMethod::kTranspose, 500},
                                                        {JacobianMethod::kPseudoInverse, 100},
                                                        {JacobianMethod::kDampedLeastSquares, 100},
                                                        {JacobianMethod::kSelectivelyDamped, 100}};
    for (const auto& [method, iters] : jacobians) {
        JacobianSettings s;
        s.method = method;
        s.max_iterations = iters;
        s.tolerance_m = kTolerance_m;
        out.push_back({toString(method), [s, &ws](const ChainView& c, const vec3& t) {
                           return solveJacobian(s, c, t, ws);
                       }});
    }
    GradientSettings gd;
    gd.max_iterations = quick ? 300 : 1000;
    gd.tolerance_m = kTolerance_m;
    out.push_back({"gradient_descent", [=](const ChainView& c, const vec3& t) {
                       return solveGradientDescent(gd, c, t);
                   }});
    return out;
}

/// A bent start pose: every bone turned 0.3 rad from its parent about a random axis.
ChainModel bentChain(size_t bones, Rng& rng) {
    ChainModel c = buildStraightChain(bones, 1.0f / float(bones));
    std::vector<quat> local(bones);
    for (quat& q : local)
        q = glm::angleAxis(0.3f, glm::normalize(projectOnPlane(rng.unitVector(), kBoneAxis_ls) +
                                                vec3(1e-3f, 0, 0)));
    forwardKinematics(local, c.lengths_m, c.root_frame_ws, c.joints_ws, c.frames_ws);
    return c;
}

vec3 randomReachable(const ChainModel& c, Rng& rng) {
    std::vector<quat> local(c.lengths_m.size()), frames(c.lengths_m.size());
    for (quat& q : local) q = glm::angleAxis(rng.uniform(0.0f, 2.0f), rng.unitVector());
    std::vector<vec3> joints(c.joints_ws.size());
    joints[0] = c.joints_ws[0];
    forwardKinematics(local, c.lengths_m, c.root_frame_ws, joints, frames);
    return joints.back();
}

/// Cold solves: every target from the same start pose.
Row runCold(const std::string& name, const ChainSolver& s, const ChainModel& start,
            const std::vector<vec3>& targets, bool expect_unreachable) {
    Sampler sm;
    ChainModel work = start;
    ChainView v = work.view();
    const float total = chainLength(start.lengths_m);
    std::vector<SolveResult> results(kBatch);
    for (size_t b0 = 0; b0 < targets.size(); b0 += kBatch) {
        const size_t b1 = std::min(targets.size(), b0 + kBatch);
        const auto t0 = Clock::now();
        for (size_t k = b0; k < b1; ++k) {
            std::copy(start.joints_ws.begin(), start.joints_ws.end(), work.joints_ws.begin());
            std::copy(start.frames_ws.begin(), start.frames_ws.end(), work.frames_ws.begin());
            results[k - b0] = s.solve(v, targets[k]);
        }
        sm.batch_ns.push_back(nsSince(t0) / double(b1 - b0));
        for (size_t k = b0; k < b1; ++k) {
            const SolveResult& r = results[k - b0];
            sm.iterations.push_back(r.iterations);
            sm.errors.push_back(r.error_m);
            const float expected = glm::distance(targets[k], start.joints_ws[0]) - total;
            const bool ok = expect_unreachable ? r.status == SolveStatus::kUnreachable &&
                                                     std::abs(r.error_m - expected) <= kTolerance_m
                                               : r.status == SolveStatus::kReached;
            sm.successes += ok;
        }
    }
    return sm.finish(name, s.name);
}

/// Warm-started solves along a target path (one solve per frame, in order).
Row runWarm(const std::string& name, const std::string& solver, ChainModel start,
            const std::vector<vec3>& path, const ChainSolve& solve) {
    Sampler sm;
    ChainView v = start.view();
    // Settle on the first target (not timed).
    for (int k = 0; k < 5; ++k) solve(v, path[0]);
    std::vector<SolveResult> results(kBatch);
    for (size_t b0 = 1; b0 < path.size(); b0 += kBatch) {
        const size_t b1 = std::min(path.size(), b0 + kBatch);
        const auto t0 = Clock::now();
        for (size_t k = b0; k < b1; ++k) results[k - b0] = solve(v, path[k]);
        sm.batch_ns.push_back(nsSince(t0) / double(b1 - b0));
        for (size_t k = b0; k < b1; ++k) {
            sm.iterations.push_back(results[k - b0].iterations);
            sm.errors.push_back(results[k - b0].error_m);
            sm.successes += results[k - b0].status == SolveStatus::kReached;
        }
    }
    return sm.finish(name, solver);
}

/// A smooth random walk of 1 cm steps inside the shell [0.2, 0.8] × reach.
std::vector<vec3> movingPath(const vec3& root, float reach, size_t frames, Rng& rng) {
    std::vector<vec3> path;
    vec3 p = root + glm::normalize(vec3(0.3f, 1.0f, 0.2f)) * 0.5f * reach;
    vec3 dir = rng.unitVector();
    for (size_t f = 0; f < frames; ++f) {
        path.push_back(p);
        dir = glm::normalize(dir + rng.unitVector() * 0.3f);
        vec3 next = p + dir * 0.01f;
        const float r = glm::distance(next, root);
        if (r > 0.8f * reach || r < 0.2f * reach) {
            dir = glm::normalize((root + glm::normalize(p - root) * 0.5f * reach) - p);
            next = p + dir * 0.01f;
        }
        p = next;
    }
    return path;
}

// ---- spider leg ---------------------------------------------------------------------

/// A walking foot path: stance drags the foot back along the ground, swing lifts it
/// forward again; ~1 cm per frame in stance.
std::vector<vec3> walkPath(const vec3& foot, size_t frames) {
    std::vector<vec3> path;
    const int stance = 16, swing = 8;
    const float half = 0.08f;
    for (size_t f = 0; f < frames; ++f) {
        const int phase = int(f % size_t(stance + swing));
        vec3 p = foot;
        if (phase < stance) {
            p.z += half - 2.0f * half * float(phase) / float(stance);
        } else {
            const float s = float(phase - stance) / float(swing);
            p.z += -half + 2.0f * half * s;
            p.y += 0.05f * std::sin(kPi * s);
        }
        path.push_back(p);
    }
    return path;
}

/// The yardstick: textbook FABRIK on positions (Aristidou & Lasenby 2011, algorithm 1),
/// warm-started, with nothing else. Out of line, as are the rows' solves below, so that
/// callgrind gives each row's instructions per call (see docs/ik.md, "Instructions").
[[gnu::noinline]] SolveResult bareFabrik(vec3* j, const float* len, size_t n, const vec3& target,
                                         float tol, int max_iterations) {
    float total = 0.0f;
    for (size_t i = 0; i < n; ++i) total += len[i];
    const vec3 root = j[0];
    if (glm::distance(root, target) >= total) {
        const vec3 d = glm::normalize(target - root);
        for (size_t i = 0; i < n; ++i) j[i + 1] = j[i] + d * len[i];
        return {SolveStatus::kUnreachable, 1, glm::distance(j[n], target)};
    }
    float err = glm::distance(j[n], target);
    int it = 0;
    while (err > tol && it < max_iterations) {
        ++it;
        j[n] = target;
        for (size_t i = n; i-- > 1;) j[i] = j[i + 1] + glm::normalize(j[i] - j[i + 1]) * len[i];
        for (size_t i = 0; i < n; ++i) j[i + 1] = j[i] + glm::normalize(j[i + 1] - j[i]) * len[i];
        err = glm::distance(j[n], target);
    }
    return {err <= tol ? SolveStatus::kReached : SolveStatus::kIterationLimit, it, err};
}

[[gnu::noinline]] SolveResult rowLeg(const LegModel& m, const FabrikSettings& s, const LegGoal& g,
                                     std::span<vec3> joints, LegState& state) {
    return solveLeg(m, s, g, joints, state);
}
[[gnu::noinline]] SolveResult rowLegFrames(const LegModel& m, const FabrikSettings& s,
                                           const LegGoal& g, std::span<vec3> joints,
                                           LegState& state, std::span<quat> frames) {
    return solveLeg(m, s, g, joints, state, frames);
}
[[gnu::noinline]] void rowLegBatch8(const LegGroup& group, const FabrikSettings& s,
                                    std::span<const LegGoal> goals, std::span<vec3> joints,
                                    std::span<LegState> states, std::span<SolveResult> results) {
    solveLegs(group, s, goals, joints, states, results);
}
[[gnu::noinline]] SolveResult rowTwoBone(const TwoBoneModel& m, const TwoBoneGoal& g,
                                         std::span<vec3, 3> joints, std::span<quat> frames) {
    return solveTwoBone(m, g, joints, frames);
}
[[gnu::noinline]] SolveResult rowTwoBonePositions(const TwoBoneModel& m, const TwoBoneGoal& g,
                                                  std::span<vec3, 3> joints) {
    return solveTwoBone(m, g, joints, {});
}
[[gnu::noinline]] SolveResult rowTwoBoneView(const ChainView& c, const vec3& t) {
    return solveTwoBone(c, t);
}

LegGoal legGoal(const ChainModel& leg, const vec3& target) {
    LegGoal g;
    g.hip_ws = leg.joints_ws[0];
    g.root_frame_ws = leg.root_frame_ws;
    g.target_ws = target;
    g.pole_ws = leg.pole_ws;
    return g;
}

/// Eight copies of the leg, each a few frames further along the walk, solved by
/// solveLegs; the ns column is per leg.
Row runLegBatch(const std::string& name, const ChainModel& leg, const LegGroup& group,
                const std::vector<vec3>& path) {
    constexpr size_t kLegs = kLegLanes;
    std::vector<vec3> joints;
    for (size_t l = 0; l < kLegs; ++l)
        joints.insert(joints.end(), leg.joints_ws.begin(), leg.joints_ws.end());
    std::vector<LegState> states(kLegs, group.model(0).restState());
    std::vector<LegGoal> goals(kLegs);
    std::vector<SolveResult> results(kLegs);
    FabrikSettings fs;
    fs.tolerance_m = kTolerance_m;
    const auto frameGoals = [&](size_t k) {
        for (size_t l = 0; l < kLegs; ++l) goals[l] = legGoal(leg, path[(k + 3 * l) % path.size()]);
    };
    for (int k = 0; k < 5; ++k) {
        frameGoals(0);
        rowLegBatch8(group, fs, goals, joints, states, results);
    }
    Sampler sm;
    constexpr size_t kCalls = kBatch / kLegs;  // solves per timed batch, as for the others
    std::vector<SolveResult> all(kBatch);
    for (size_t b0 = 1; b0 + kCalls <= path.size(); b0 += kCalls) {
        const auto t0 = Clock::now();
        for (size_t c = 0; c < kCalls; ++c) {
            frameGoals(b0 + c);
            rowLegBatch8(group, fs, goals, joints, states, results);
            std::copy(results.begin(), results.end(), all.begin() + std::ptrdiff_t(c * kLegs));
        }
        sm.batch_ns.push_back(nsSince(t0) / double(kCalls * kLegs));
        for (const SolveResult& r : all) {
            sm.iterations.push_back(r.iterations);
            sm.errors.push_back(r.error_m);
            sm.successes += r.status == SolveStatus::kReached;
        }
    }
    return sm.finish(name, "leg_batch8");
}

// ---- trees --------------------------------------------------------------------------

Row runTree(const std::string& name, const std::string& solver, TreeModel model, size_t frames,
            const std::function<SolveResult(const TreeView&, std::span<const vec3>)>& solve) {
    const TreeModel rest = model;
    const size_t e = model.effectors.size();
    // Targets: the effectors of a pose whose bones swing on sinusoids about the rest
    // pose (0.35 rad, different phase and axis per bone), so that every frame's
    // targets are reachable together; about 1 cm per frame at the tips.
    std::vector<std::vector<vec3>> targets(frames, std::vector<vec3>(e));
    std::vector<vec3> pose = rest.joints_ws;
    for (size_t f = 0; f < frames; ++f) {
        const float t = float(f) * 0.04f;
        std::vector<quat> cum(pose.size(), quat(1, 0, 0, 0));
        for (size_t k = 1; k < pose.size(); ++k) {
            const size_t pk = size_t(rest.parents[k]);
            const vec3 axis =
                glm::normalize(vec3(std::sin(1.7f * float(k)), 0.5f, std::cos(1.3f * float(k))));
            cum[k] = cum[pk] * glm::angleAxis(0.35f * std::sin(t + 0.9f * float(k)), axis);
            pose[k] = pose[pk] + cum[k] * (rest.joints_ws[k] - rest.joints_ws[pk]);
        }
        for (size_t l = 0; l < e; ++l) targets[f][l] = pose[size_t(rest.effectors[l])];
    }
    Sampler sm;
    TreeView v = model.view();
    for (int k = 0; k < 5; ++k) solve(v, targets[0]);
    std::vector<SolveResult> results(kBatch);
    for (size_t b0 = 1; b0 < frames; b0 += kBatch) {
        const size_t b1 = std::min(frames, b0 + kBatch);
        const auto t0 = Clock::now();
        for (size_t k = b0; k < b1; ++k) results[k - b0] = solve(v, targets[k]);
        sm.batch_ns.push_back(nsSince(t0) / double(b1 - b0));
        for (size_t k = b0; k < b1; ++k) {
            sm.iterations.push_back(results[k - b0].iterations);
            sm.errors.push_back(results[k - b0].error_m);
            sm.successes += results[k - b0].status == SolveStatus::kReached;
        }
    }
    return sm.finish(name, solver);
}

void printRow(const Row& r) {
    std::printf("%-24s %-20s %8.1f%% %9.1f %8.0f %12.0f %12.2e\n", r.name.c_str(), r.solver.c_str(),
                100.0 * r.success_rate, r.iterations_mean, r.iterations_p99, r.ns_median,
                r.error_mean);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    const auto cli = ik_bench::parseCommandLine(argc, argv);
    if (const int status = apps::finishCli(cli); status >= 0) return status;
    const bool quick = cli.options.quick;
    const std::string& json_path = cli.options.json_path;
    const uint64_t seed = cli.options.seed;
    const std::string& filter = cli.options.filter;

    const size_t reachable_n = quick ? 32 : 1000;
    const size_t unreachable_n = quick ? 16 : 200;
    const size_t moving_n = quick ? 64 : 2000;
    const size_t leg_n = quick ? 240 : 24000;
    const size_t tree_n = quick ? 64 : 2000;
    const std::vector<size_t> chain_sizes =
        quick ? std::vector<size_t>{3, 10} : std::vector<size_t>{3, 4, 10, 20};

    std::printf("%-24s %-20s %9s %9s %8s %12s %12s\n", "case", "solver", "success", "it mean",
                "it p99", "ns/solve", "error mean");
    std::vector<Row> rows;
    JacobianWorkspace ws;
    const std::vector<ChainSolver> solvers = chainSolvers(ws, quick);

    const auto wanted = [&](const std::string& name) {
        return filter.empty() || name.find(filter) != std::string::npos;
    };
    for (size_t n : chain_sizes) {
        if (!wanted("chain" + std::to_string(n))) continue;
        Rng rng(seed * 1000 + n);
        const ChainModel start = bentChain(n, rng);
        const float total = chainLength(start.lengths_m);
        std::vector<vec3> reachable, unreachable;
        for (size_t k = 0; k < reachable_n; ++k) reachable.push_back(randomReachable(start, rng));
        for (size_t k = 0; k < unreachable_n; ++k)
            unreachable.push_back(start.joints_ws[0] + rng.unitVector() * total * 1.5f);
        const std::vector<vec3> path = movingPath(start.joints_ws[0], total, moving_n, rng);
        const std::string prefix = "chain" + std::to_string(n);
        ws.reserve(n + 1, 1);
        for (const ChainSolver& s : solvers) {
            rows.push_back(runCold(prefix + "_reachable", s, start, reachable, false));
            printRow(rows.back());
        }
        for (const ChainSolver& s : solvers) {
            rows.push_back(runCold(prefix + "_unreachable", s, start, unreachable, true));
            printRow(rows.back());
        }
        for (const ChainSolver& s : solvers) {
            rows.push_back(runWarm(prefix + "_moving", s.name, start, path, s.solve));
            printRow(rows.back());
        }
    }

    // The yardstick and the leg solver on the constrained spider leg's walk.
    const auto ratio_of = [&](const std::string& name, const std::string& solver) {
        for (const Row& r : rows)
            if (r.name == name && r.solver == solver) return r.ns_median;
        return 0.0;
    };
    if (wanted("spider_leg_walk")) {
        ChainModel leg = buildSpiderLeg(true);
        const std::vector<vec3> path = walkPath(leg.joints_ws.back(), leg_n);
        ChainModel bare = leg;
        bare.frames_ws.clear();
        bare.constraints.clear();
        rows.push_back(runWarm("spider_leg_walk_bare", "bare_fabrik", bare, path,
                               [](const ChainView& c, const vec3& t) {
                                   return bareFabrik(c.joints_ws.data(), c.lengths_m.data(),
                                                     c.lengths_m.size(), t, kTolerance_m, 10);
                               }));
        printRow(rows.back());
        std::vector<quat> rest_local(leg.lengths_m.size());
        localRotations(leg.frames_ws, leg.root_frame_ws, rest_local);
        auto built = buildLegModel({leg.lengths_m, leg.constraints, rest_local});
        if (!built.ok()) {
            std::fprintf(stderr, "tarsus-ik-bench: spider leg: %s\n", built.error().c_str());
            return 1;
        }
        const LegModel model = built.value();
        FabrikSettings fs;
        fs.tolerance_m = kTolerance_m;
        for (bool frames : {false, true}) {
            LegState state = model.restState();
            std::vector<quat> out(frames ? leg.lengths_m.size() : 0);
            rows.push_back(runWarm(
                "spider_leg_walk", frames ? "leg_frames" : "leg", leg, path,
                [&](const ChainView& c, const vec3& t) {
                    return frames
                               ? rowLegFrames(model, fs, legGoal(leg, t), c.joints_ws, state, out)
                               : rowLeg(model, fs, legGoal(leg, t), c.joints_ws, state);
                }));
            printRow(rows.back());
        }
        auto group = LegGroup::build(std::span<const LegModel>(&model, 1));
        rows.push_back(runLegBatch("spider_leg_walk", leg, group.value(), path));
        printRow(rows.back());
    }

    // Spider leg, warm-started along a walking path.
    for (bool constrained : {true, false}) {
        ChainModel leg = buildSpiderLeg(constrained);
        if (!constrained) leg.frames_ws.clear();  // positions only: the bare solve
        const std::vector<vec3> path = walkPath(leg.joints_ws.back(), leg_n);
        const std::string name = constrained ? "spider_leg_walk" : "spider_leg_walk_free";
        if (!wanted(name)) continue;
        FabrikSettings fs;
        fs.tolerance_m = kTolerance_m;
        rows.push_back(runWarm(name, "fabrik", leg, path, [&](const ChainView& c, const vec3& t) {
            return solveFabrik(fs, c, t);
        }));
        printRow(rows.back());
        CcdSettings cs;
        cs.tolerance_m = kTolerance_m;
        rows.push_back(runWarm(name, "ccd", leg, path, [&](const ChainView& c, const vec3& t) {
            return solveCcd(cs, c, t);
        }));
        printRow(rows.back());
        for (JacobianMethod m :
             {JacobianMethod::kDampedLeastSquares, JacobianMethod::kSelectivelyDamped}) {
            JacobianSettings js;
            js.method = m;
            js.tolerance_m = kTolerance_m;
            ws.reserve(4, 1);
            rows.push_back(runWarm(
                name, toString(m), leg, path,
                [&](const ChainView& c, const vec3& t) { return solveJacobian(js, c, t, ws); }));
            printRow(rows.back());
        }
    }
    // The analytic two-bone leg (level of detail), warm-started on the same kind of path.
    if (wanted("two_bone_leg_walk")) {
        ChainModel leg = buildStraightChain(2, 0.2f);
        leg.joints_ws[1] = vec3(0.1f, 0.12f, 0.0f);
        leg.joints_ws[2] = vec3(0.25f, -0.1f, 0.0f);
        leg.lengths_m = {glm::distance(leg.joints_ws[0], leg.joints_ws[1]),
                         glm::distance(leg.joints_ws[1], leg.joints_ws[2])};
        initFrames(leg.joints_ws, leg.root_frame_ws, vec3(0, 1, 0), leg.frames_ws);
        leg.pole_ws = vec3(0.1f, 0.5f, 0.0f);
        leg.use_pole = true;
        const std::vector<vec3> path = walkPath(leg.joints_ws.back(), leg_n);
        auto built = buildTwoBoneModel(leg.lengths_m[0], leg.lengths_m[1]);
        if (!built.ok()) {
            std::fprintf(stderr, "tarsus-ik-bench: two-bone leg: %s\n", built.error().c_str());
            return 1;
        }
        const TwoBoneModel model = built.value();
        TwoBoneGoal goal;
        goal.root_ws = leg.joints_ws[0];
        goal.root_frame_ws = leg.root_frame_ws;
        goal.pole_ws = leg.pole_ws;
        goal.use_pole = leg.use_pole;
        // The model form: the limb validated once, per call only what changes.
        rows.push_back(runWarm(
            "two_bone_leg_walk", "two_bone", leg, path, [&](const ChainView& c, const vec3& t) {
                goal.target_ws = t;
                return rowTwoBone(model, goal, std::span<vec3, 3>(c.joints_ws.data(), 3),
                                  c.frames_ws);
            }));
        printRow(rows.back());
        // No frames: what the yardstick computes.
        rows.push_back(runWarm("two_bone_leg_walk", "two_bone_positions", leg, path,
                               [&](const ChainView& c, const vec3& t) {
                                   goal.target_ws = t;
                                   return rowTwoBonePositions(
                                       model, goal, std::span<vec3, 3>(c.joints_ws.data(), 3));
                               }));
        printRow(rows.back());
        // The view form: every call validates the whole chain.
        rows.push_back(runWarm("two_bone_leg_walk", "two_bone_view", leg, path, rowTwoBoneView));
        printRow(rows.back());
        FabrikSettings fs;
        rows.push_back(
            runWarm("two_bone_leg_walk", "fabrik", leg, path,
                    [&](const ChainView& c, const vec3& t) { return solveFabrik(fs, c, t); }));
        printRow(rows.back());
    }

    // Buss & Kim's trees.
    for (int shape = 0; shape < 2; ++shape) {
        const TreeModel model = shape == 0 ? buildYTree() : buildDoubleYTree();
        const std::string name = shape == 0 ? "tree_y_sinusoids" : "tree_double_y_sinusoids";
        if (!wanted(name)) continue;
        TreeWorkspace tws;
        tws.reserve(model.joints_ws.size());
        FabrikTreeSettings fs;
        fs.max_iterations = 100;
        fs.tolerance_m = kTolerance_m;
        rows.push_back(
            runTree(name, "fabrik", model, tree_n, [&](const TreeView& t, std::span<const vec3> g) {
                return solveFabrikTree(fs, t, g, tws);
            }));
        printRow(rows.back());
        ws.reserve(model.joints_ws.size(), model.effectors.size());
        for (JacobianMethod m :
             {JacobianMethod::kTranspose, JacobianMethod::kPseudoInverse,
              JacobianMethod::kDampedLeastSquares, JacobianMethod::kSelectivelyDamped}) {
            JacobianSettings js;
            js.method = m;
            js.max_iterations = m == JacobianMethod::kTranspose ? 500 : 100;
            js.tolerance_m = kTolerance_m;
            rows.push_back(runTree(name, toString(m), model, tree_n,
                                   [&](const TreeView& t, std::span<const vec3> g) {
                                       return solveJacobian(js, t, g, ws);
                                   }));
            printRow(rows.back());
        }
    }

    // Ratios to the yardstick, all from this run.
    const double bare_ns = ratio_of("spider_leg_walk_bare", "bare_fabrik");
    std::vector<std::pair<std::string, double>> ratios;
    if (bare_ns > 0.0) {
        for (const auto& [name, solver] : std::vector<std::pair<std::string, std::string>>{
                 {"spider_leg_walk", "leg"},
                 {"spider_leg_walk", "leg_frames"},
                 {"spider_leg_walk", "leg_batch8"},
                 {"spider_leg_walk", "fabrik"},
                 {"two_bone_leg_walk", "two_bone"},
                 {"two_bone_leg_walk", "two_bone_positions"},
                 {"two_bone_leg_walk", "two_bone_view"}}) {
            const double ns = ratio_of(name, solver);
            if (ns <= 0.0) continue;
            ratios.push_back({name + "/" + solver, ns / bare_ns});
            std::printf("ratio %-36s %6.2f x spider_leg_walk_bare\n", (name + "/" + solver).c_str(),
                        ns / bare_ns);
        }
    }

    if (!json_path.empty()) {
        nlohmann::json j;
        j["ratios_to_spider_leg_walk_bare"] = nlohmann::json::object();
        for (const auto& [key, value] : ratios) j["ratios_to_spider_leg_walk_bare"][key] = value;
        j["tool"] = "tarsus-ik-bench";
        j["quick"] = quick;
        j["seed"] = seed;
        j["tolerance_m"] = kTolerance_m;
        j["cases"] = nlohmann::json::array();
        for (const Row& r : rows)
            j["cases"].push_back({{"name", r.name},
                                  {"solver", r.solver},
                                  {"success_rate", r.success_rate},
                                  {"iterations_mean", r.iterations_mean},
                                  {"iterations_p99", r.iterations_p99},
                                  {"ns_per_solve_median", r.ns_median},
                                  {"error_mean", r.error_mean},
                                  {"solves", r.solves}});
        std::ofstream out(json_path);
        if (!out) {
            std::fprintf(stderr, "tarsus-ik-bench: cannot write %s\n", json_path.c_str());
            return 1;
        }
        out << j.dump(2) << "\n";
        if (!out) {
            std::fprintf(stderr, "tarsus-ik-bench: error while writing %s\n", json_path.c_str());
            return 1;
        }
    }
    return 0;
}
