// The Jacobian family: transpose, pseudo-inverse, damped least squares, SDLS.
//
// Design note. With every bone a ball joint (three rotations about the world axes at
// its start), the Jacobian of effector l with respect to rotation a of bone k is
// a × (s_l - pivot_k) when l lies below k, else 0. Each iteration builds J at the
// current pose and takes one step Δθ toward the (clamped) error e = t - s:
// - transpose (Wolovich & Elliott 1984): Δθ = α Jᵀe with the step α = ⟨e, JJᵀe⟩/|JJᵀe|²
//   that minimises the linearised error along Jᵀe (Buss, "Introduction to inverse
//   kinematics with Jacobian transpose, pseudoinverse and damped least squares
//   methods", 2004);
// - pseudo-inverse: Δθ = Σ σᵢ⁻¹ (uᵢ·e) vᵢ over the SVD of J, dropping σᵢ below
//   singular_threshold·σ_max. J is wide (3E ≤ 3B), so its SVD comes from the symmetric
//   eigen-decomposition of the small JJᵀ = U Σ² Uᵀ (vᵢ = Jᵀuᵢ/σᵢ), which costs what the
//   3E × 3E problem costs rather than a Jacobi SVD of the whole 3E × 3B matrix;
// - damped least squares (Wampler 1986; Nakamura & Hanafusa 1986):
//   Δθ = Jᵀ(JJᵀ + λ²I)⁻¹e, solved with an LDLT of the small 3E×3E matrix;
// - SDLS (Buss & Kim, "Selectively damped least squares for inverse kinematics",
//   Journal of Graphics Tools 10(3), 2005): each singular direction gets its own
//   maximum joint change γᵢ = min(1, Nᵢ/Mᵢ)·γ_max, where Nᵢ = Σ_l |uᵢ,l| and
//   Mᵢ = σᵢ⁻¹ Σ_j |vᵢ,j| ρ_j with ρ_j = Σ_l |∂s_l/∂θ_j|; its term is clamped to γᵢ
//   (largest component) and the sum to γ_max.
// Every method clamps each effector's error to max_target_step_m first (target
// clamping) and the step to max_joint_step_rad. The step is applied as rotations
// composed from the root out, and every joint is re-placed at its bone's length, so
// lengths stay exact. A constrained chain is projected into its limits after each step.
// All matrices live in the caller's workspace, sized once per model: no allocation.

#include "tarsus/ik/jacobian.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <vector>

#include "chain_internal.h"

namespace tarsus::ik {

struct JacobianWorkspace::Impl {
    Eigen::MatrixXf jac;     // 3E × 3B
    Eigen::MatrixXf jjt;     // 3E × 3E
    Eigen::VectorXf err;     // 3E
    Eigen::VectorXf tmp;     // 3E
    Eigen::VectorXf dtheta;  // 3B
    Eigen::VectorXf term;    // 3B
    Eigen::VectorXf rho;     // 3B
    Eigen::LDLT<Eigen::MatrixXf> ldlt;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXf> eig;  // of JJᵀ: the SVD of a wide J
    Eigen::VectorXf vcol;                                // 3B: one right singular vector
    std::vector<vec3> old_pos;
    std::vector<quat> cumulative;
    std::vector<int32_t> parents;
    std::vector<float> lengths;
    size_t joints = 0, effectors = 0;

    void size(size_t m, size_t e) {
        if (m == joints && e == effectors) return;
        joints = m;
        effectors = e;
        const Eigen::Index rows = Eigen::Index(3 * e), cols = Eigen::Index(3 * (m - 1));
        jac.resize(rows, cols);
        jjt.resize(rows, rows);
        err.resize(rows);
        tmp.resize(rows);
        dtheta.resize(cols);
        term.resize(cols);
        rho.resize(cols);
        // Decompose once at this size so that both solvers own their storage.
        jac.setZero();
        jjt.setIdentity();
        ldlt.compute(jjt);
        eig.compute(jjt);
        vcol.resize(cols);
        old_pos.resize(m);
        cumulative.resize(m);
        parents.resize(m);
        lengths.resize(m);
    }
};

JacobianWorkspace::JacobianWorkspace() : impl_(std::make_unique<Impl>()) {}
JacobianWorkspace::~JacobianWorkspace() = default;
JacobianWorkspace::JacobianWorkspace(JacobianWorkspace&&) noexcept = default;
JacobianWorkspace& JacobianWorkspace::operator=(JacobianWorkspace&&) noexcept = default;
void JacobianWorkspace::reserve(size_t joints, size_t effectors) {
    if (joints >= 2 && effectors >= 1) impl_->size(joints, effectors);
}
JacobianWorkspace::Impl& implOf(JacobianWorkspace& ws) { return *ws.impl_; }

const char* toString(JacobianMethod method) {
    switch (method) {
        case JacobianMethod::kTranspose: return "jacobian_transpose";
        case JacobianMethod::kPseudoInverse: return "pseudo_inverse";
        case JacobianMethod::kDampedLeastSquares: return "dls";
        case JacobianMethod::kSelectivelyDamped: return "sdls";
    }
    return "dls";
}

namespace {

struct Model {
    vec3* p;
    const int32_t* parent;
    const float* len;
    size_t m;
    const int32_t* eff;
    const vec3* targets;
    size_t e;
};

float maxError(const Model& md) {
    float err = 0.0f;
    for (size_t l = 0; l < md.e; ++l)
        err = std::max(err, glm::distance(md.p[size_t(md.eff[l])], md.targets[l]));
    return err;
}

void clampMaxAbs(Eigen::VectorXf& v, float limit) {
    const float m = v.cwiseAbs().maxCoeff();
    if (m > limit) v *= limit / m;
}

bool validSettings(const JacobianSettings& s) {
    return s.max_iterations >= 1 && s.tolerance_m > 0.0f && isFinite(s.tolerance_m) &&
           s.damping_m >= 0.0f && isFinite(s.damping_m) && s.singular_threshold >= 0.0f &&
           s.singular_threshold < 1.0f && s.max_target_step_m >= 0.0f &&
           isFinite(s.max_target_step_m) && s.max_joint_step_rad > 0.0f &&
           isFinite(s.max_joint_step_rad) && s.min_progress_fraction >= 0.0f;
}

void buildJacobian(const Model& md, Eigen::MatrixXf& jac) {
    jac.setZero();
    for (size_t l = 0; l < md.e; ++l) {
        const vec3 s = md.p[size_t(md.eff[l])];
        const Eigen::Index row = Eigen::Index(3 * l);
        for (int32_t k = md.eff[l]; k > 0; k = md.parent[size_t(k)]) {
            const vec3 r = s - md.p[size_t(md.parent[size_t(k)])];
            const Eigen::Index col = Eigen::Index(3 * (size_t(k) - 1));
            // Columns: x × r, y × r, z × r.
            jac(row + 0, col + 0) = 0.0f;
            jac(row + 1, col + 0) = -r.z;
            jac(row + 2, col + 0) = r.y;
            jac(row + 0, col + 1) = r.z;
            jac(row + 1, col + 1) = 0.0f;
            jac(row + 2, col + 1) = -r.x;
            jac(row + 0, col + 2) = -r.y;
            jac(row + 1, col + 2) = r.x;
            jac(row + 2, col + 2) = 0.0f;
        }
    }
}

void computeStep(const JacobianSettings& s, JacobianWorkspace::Impl& w) {
    switch (s.method) {
        case JacobianMethod::kTranspose: {
            w.dtheta.noalias() = w.jac.transpose() * w.err;
            w.tmp.noalias() = w.jac * w.dtheta;
            const float denom = w.tmp.squaredNorm();
            const float alpha = denom > 1e-20f ? w.err.dot(w.tmp) / denom : 0.0f;
            w.dtheta *= alpha;
            break;
        }
        case JacobianMethod::kDampedLeastSquares: {
            w.jjt.noalias() = w.jac * w.jac.transpose();
            w.jjt.diagonal().array() += s.damping_m * s.damping_m + 1e-12f;
            w.ldlt.compute(w.jjt);
            w.tmp = w.ldlt.solve(w.err);
            w.dtheta.noalias() = w.jac.transpose() * w.tmp;
            break;
        }
        case JacobianMethod::kPseudoInverse:
        case JacobianMethod::kSelectivelyDamped: {
            // J is wide (3E rows <= 3B columns): its SVD from the eigen-decomposition of
            // the small JJᵀ = U Σ² Uᵀ, with v_i = Jᵀ u_i / σ_i, costs what the 3E × 3E
            // problem costs instead of a Jacobi SVD of the whole 3E × 3B matrix.
            w.jjt.noalias() = w.jac * w.jac.transpose();
            w.eig.compute(w.jjt);
            const auto& lambda = w.eig.eigenvalues();  // ascending
            const auto& u = w.eig.eigenvectors();
            w.dtheta.setZero();
            const Eigen::Index r = lambda.size();
            const float sigma_max = r > 0 ? std::sqrt(std::max(lambda(r - 1), 0.0f)) : 0.0f;
            if (!(sigma_max > 1e-12f)) break;
            const bool sdls = s.method == JacobianMethod::kSelectivelyDamped;
            const size_t effectors = size_t(w.err.size() / 3);
            if (sdls) {
                for (Eigen::Index j = 0; j < w.jac.cols(); ++j) {
                    float rho = 0.0f;
                    for (size_t l = 0; l < effectors; ++l)
                        rho += w.jac.col(j).segment<3>(Eigen::Index(3 * l)).norm();
                    w.rho(j) = rho;
                }
            }
            for (Eigen::Index i = r - 1; i >= 0; --i) {
                const float si = std::sqrt(std::max(lambda(i), 0.0f));
                if (!sdls && si < s.singular_threshold * sigma_max) continue;
                if (si < 1e-6f * sigma_max || si <= 0.0f) continue;
                w.vcol.noalias() = w.jac.transpose() * u.col(i);
                w.vcol *= 1.0f / si;
                const float alpha = u.col(i).dot(w.err);
                w.term = w.vcol * (alpha / si);
                if (sdls) {
                    float n_i = 0.0f;
                    for (size_t l = 0; l < effectors; ++l)
                        n_i += u.col(i).segment<3>(Eigen::Index(3 * l)).norm();
                    const float m_i = w.vcol.cwiseAbs().dot(w.rho) / si;
                    const float gamma =
                        (m_i > 0.0f ? std::min(1.0f, n_i / m_i) : 1.0f) * s.max_joint_step_rad;
                    clampMaxAbs(w.term, gamma);
                }
                w.dtheta += w.term;
            }
            break;
        }
    }
    if (!w.dtheta.allFinite()) w.dtheta.setZero();
    clampMaxAbs(w.dtheta, s.max_joint_step_rad);
}

/// Applies Δθ: rotations composed from the root out; joints re-placed at bone length.
void applyStep(const Model& md, JacobianWorkspace::Impl& w) {
    for (size_t k = 0; k < md.m; ++k) w.old_pos[k] = md.p[k];
    w.cumulative[0] = quat(1, 0, 0, 0);
    for (size_t k = 1; k < md.m; ++k) {
        const size_t pk = size_t(md.parent[k]);
        const Eigen::Index c = Eigen::Index(3 * (k - 1));
        const vec3 omega(w.dtheta(c), w.dtheta(c + 1), w.dtheta(c + 2));
        const float angle = glm::length(omega);
        const quat r = angle > 1e-12f ? glm::angleAxis(angle, omega / angle) : quat(1, 0, 0, 0);
        w.cumulative[k] = w.cumulative[pk] * r;
        const vec3 b = w.old_pos[k] - w.old_pos[pk];
        md.p[k] = md.p[pk] + safeNormalize(w.cumulative[k] * b, vec3(0, 1, 0)) * md.len[k];
    }
}

template <class Project>
std::pair<int, float> iterate(const JacobianSettings& s, const Model& md, float reach,
                              JacobianWorkspace::Impl& w, Project&& project) {
    float error = maxError(md);
    if (error <= s.tolerance_m) return {0, error};
    const float dmax = s.max_target_step_m > 0.0f ? s.max_target_step_m : 0.2f * reach;
    const float min_progress = s.min_progress_fraction * s.tolerance_m;
    int it = 0;
    while (it < s.max_iterations) {
        ++it;
        for (size_t l = 0; l < md.e; ++l) {
            vec3 d = md.targets[l] - md.p[size_t(md.eff[l])];
            const float len = glm::length(d);
            if (len > dmax && dmax > 0.0f) d *= dmax / len;
            w.err.segment<3>(Eigen::Index(3 * l)) = Eigen::Vector3f(d.x, d.y, d.z);
        }
        buildJacobian(md, w.jac);
        computeStep(s, w);
        applyStep(md, w);
        project();
        const float e = maxError(md);
        const float gain = error - e;
        error = e;
        if (error <= s.tolerance_m || (gain >= 0.0f && gain < min_progress)) break;
    }
    return {it, error};
}

}  // namespace

SolveResult solveJacobian(const JacobianSettings& settings, const ChainView& chain,
                          const vec3& target_ws, JacobianWorkspace& workspace) {
    if (!isFinite(target_ws) || !validSettings(settings) || !isValid(chain))
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    JacobianWorkspace::Impl& w = implOf(workspace);
    const size_t n = chain.lengths_m.size();
    w.size(n + 1, 1);
    w.parents[0] = -1;
    w.lengths[0] = 0.0f;
    for (size_t k = 1; k <= n; ++k) {
        w.parents[k] = int32_t(k - 1);
        w.lengths[k] = chain.lengths_m[k - 1];
    }
    const int32_t effector = int32_t(n);
    const Model md{chain.joints_ws.data(),
                   w.parents.data(),
                   w.lengths.data(),
                   n + 1,
                   &effector,
                   &target_ws,
                   1};
    const float total = chainLength(chain.lengths_m);
    const vec3 reach_dir = detail::reachDirection(chain, target_ws);
    const bool constrained = !chain.constraints.empty();
    const float dist = glm::distance(chain.joints_ws[0], target_ws);
    detail::ensureLengths(chain, reach_dir);
    if (!constrained && dist >= total - settings.tolerance_m &&
        glm::distance(chain.joints_ws[n], target_ws) > settings.tolerance_m) {
        detail::stretchToward(chain, reach_dir);
        const float e = glm::distance(chain.joints_ws[n], target_ws);
        return {detail::finalStatus(e, settings.tolerance_m, dist, total), 1, e};
    }
    const auto [it, error] = iterate(settings, md, total, w, [&] {
        if (constrained) detail::forwardPass(chain, reach_dir);
    });
    if (!constrained && !chain.frames_ws.empty() && it > 0)
        detail::forwardPass(chain, reach_dir, false);
    return {detail::finalStatus(error, settings.tolerance_m, dist, total), it, error};
}

SolveResult solveJacobian(const JacobianSettings& settings, const TreeView& tree,
                          std::span<const vec3> targets_ws, JacobianWorkspace& workspace) {
    if (!validSettings(settings) || !isValid(tree) || targets_ws.size() != tree.effectors.size())
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    for (const vec3& t : targets_ws)
        if (!isFinite(t)) return {SolveStatus::kInvalidInput, 0, 0.0f};
    JacobianWorkspace::Impl& w = implOf(workspace);
    w.size(tree.joints_ws.size(), tree.effectors.size());
    const Model md{tree.joints_ws.data(), tree.parents.data(),   tree.lengths_m.data(),
                   tree.joints_ws.size(), tree.effectors.data(), targets_ws.data(),
                   tree.effectors.size()};
    float reach = 0.0f;
    bool unreachable = false;
    for (size_t l = 0; l < md.e; ++l) {
        float r = 0.0f;
        for (int32_t k = md.eff[l]; k > 0; k = md.parent[size_t(k)]) r += md.len[size_t(k)];
        reach = std::max(reach, r);
        if (glm::distance(md.p[0], md.targets[l]) > r - settings.tolerance_m) unreachable = true;
    }
    detail::ensureTreeLengths(md.p, md.parent, md.len, md.m);
    const auto [it, error] = iterate(settings, md, reach, w, [] {});
    SolveStatus status = SolveStatus::kIterationLimit;
    if (error <= settings.tolerance_m)
        status = SolveStatus::kReached;
    else if (unreachable)
        status = SolveStatus::kUnreachable;
    return {status, it, error};
}

}  // namespace tarsus::ik
