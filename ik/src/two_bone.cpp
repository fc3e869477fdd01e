// Analytic 3D two-bone IK with a pole vector.
//
// Design note. The law of cosines gives the angle at the root between the reach line
// and the first bone: cos a = (l1² + d² - l2²) / (2 l1 d), with d clamped to
// [|l1 - l2|, l1 + l2] so that unreachable targets give a straight (or fully folded)
// chain. The knee lies in the plane through root, target and the pole (the bend hint),
// on the pole's side; without a pole, on the side of the current knee (warm start),
// else along the root frame's +X. This is the closed form used for level of detail in
// animation runtimes (e.g. ozz-animation's IKTwoBoneJob, which solves the same
// triangle with a pole vector). With constraints, the resulting directions are then
// projected into the joint limits by the same forward pass as FABRIK. The closed form
// costs what it computes: O(1) checks instead of the chain validation (constraints, when
// given, are still fully checked), and unconstrained frames are recovered by two shortest
// arcs instead of the general forward pass.

#include "tarsus/ik/fabrik.h"

#include <cstring>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "chain_internal.h"

namespace tarsus::ik {

namespace {

constexpr float kTwoBoneTolerance_m = 1e-4f;

inline bool unitQuat(const quat& q) {
    const float n = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    return n > 0.998f && n < 1.002f;  // also false for NaN
}

/// Four floats in one GCC/Clang vector-extension value (SSE/AVX register); a quaternion
/// as glm stores it: x, y, z, w.
typedef float F4 __attribute__((vector_size(16)));

inline F4 load4(const quat& q) {
    F4 r;
    std::memcpy(&r, &q, sizeof(r));
    return r;
}
inline void store4(quat& q, F4 v) { std::memcpy(&q, &v, sizeof(v)); }
inline F4 splat4(float x) { return F4{x, x, x, x}; }
inline float sum4(F4 p) { return (p[0] + p[1]) + (p[2] + p[3]); }
inline float dot4(F4 a, F4 b) { return sum4(a * b); }

/// Four square roots of non-negative values in one instruction where there is one (the
/// scalar std::sqrt keeps a branch for errno).
inline F4 sqrt4(F4 x) {
#if defined(__SSE__)
    return _mm_sqrt_ps(x);
#else
    F4 r;
    for (int i = 0; i < 4; ++i) r[i] = __builtin_sqrtf(x[i]);
    return r;
#endif
}

/// The Hamilton product a b on x, y, z, w lanes, for one a and several b: each of b's
/// lane permutations is scaled by one component of a (with its signs), so a product is
/// four vector multiplies and the splats of a are made once.
struct LeftProduct {
    F4 w, x, y, z;
    explicit LeftProduct(F4 a)
        : w(splat4(a[3])),
          x(splat4(a[0]) * F4{1.0f, -1.0f, 1.0f, -1.0f}),
          y(splat4(a[1]) * F4{1.0f, 1.0f, -1.0f, -1.0f}),
          z(splat4(a[2]) * F4{-1.0f, 1.0f, 1.0f, -1.0f}) {}
    F4 operator()(F4 b) const {
        return (w * b + x * __builtin_shufflevector(b, b, 3, 2, 1, 0)) +
               (y * __builtin_shufflevector(b, b, 2, 3, 0, 1) +
                z * __builtin_shufflevector(b, b, 1, 0, 3, 2));
    }
};

/// What a two-bone solve can check in O(1) without isValid's loops (x · 0 is 0 for a
/// finite x and NaN for an infinite or NaN one, so a sum of these is 0 exactly when every
/// term is finite: one test for many values, four at a time); constrained chains
/// (rare at this level of detail) still get the full check of their constraints. The
/// frames' squared norms are returned in `n0`, `n1` (left as they are without frames): the frame
/// update needs them too.
inline bool validTwoBone(const ChainView& c, const vec3& target, float& n0, float& n1) {
    if (c.lengths_m.size() != 2 || c.joints_ws.size() != 3) return false;
    const float l1 = c.lengths_m[0], l2 = c.lengths_m[1];
    if (!(l1 >= 0.0f) || !(l2 >= 0.0f)) return false;
    // The joints' nine floats are two vectors and one float; the rest fills two more.
    const float* j = &c.joints_ws[0].x;
    F4 j03, j47;
    std::memcpy(&j03, j, sizeof(j03));
    std::memcpy(&j47, j + 4, sizeof(j47));
    const vec3 pole = c.use_pole ? c.pole_ws : vec3(0.0f);
    const F4 rest0{target.x, target.y, target.z, j[8]}, rest1{pole.x, pole.y, pole.z, l1 + l2};
    const F4 zero{};
    const F4 z4 = (j03 * zero + j47 * zero) + (rest0 * zero + rest1 * zero);
    if (!(sum4(z4) == 0.0f)) return false;
    if (!unitQuat(c.root_frame_ws)) return false;
    if (!c.constraints.empty()) return isValid(c);
    if (c.frames_ws.empty()) return true;
    if (c.frames_ws.size() != 2) return false;
    const F4 f0 = load4(c.frames_ws[0]), f1 = load4(c.frames_ws[1]);
    n0 = dot4(f0, f0);
    n1 = dot4(f1, f1);
    return n0 > 0.998f && n0 < 1.002f && n1 > 0.998f && n1 < 1.002f;  // also false for NaN
}

/// A point or direction in lanes x, y, z, with 0 in w (so that dot4 is the 3D dot).
inline F4 load3(const vec3& v) { return F4{v.x, v.y, v.z, 0.0f}; }
inline vec3 xyz(F4 v) { return {v[0], v[1], v[2]}; }
/// a × b with three shuffles: a · b.yzx − a.yzx · b is the cross product in yzx order.
inline F4 cross4(F4 a, F4 b) {
    const F4 c = a * __builtin_shufflevector(b, b, 1, 2, 0, 3) -
                 __builtin_shufflevector(a, a, 1, 2, 0, 3) * b;
    return __builtin_shufflevector(c, c, 1, 2, 0, 3);
}
inline F4 withW(F4 v, float w) {
    v[3] = w;
    return v;
}
/// q (0, 1, 0) q* for a quaternion q with |q|² = n: n times +Y rotated by q, 0 in w. Its
/// y is 2 (y² + w²) − n, so the lanes are two products of q with a splat of its own.
inline F4 axisYScaled(F4 q, float n) {
    const F4 p = q * splat4(q[1]);                                          // xy yy zy wy
    const F4 r = splat4(q[3]) * __builtin_shufflevector(q, q, 2, 3, 0, 1);  // wz ww wx wy
    const F4 s = p + r * F4{-1.0f, 1.0f, 1.0f, -1.0f};
    return (s + s) - F4{0.0f, n, 0.0f, 0.0f};
}

/// The general form, for the cases the closed form below hands over (valid input only):
/// out of line, so that the common call saves no registers for it.
[[gnu::noinline]] SolveResult solveTwoBoneGeneral(const ChainView& chain, const vec3& target_ws) {
    vec3* j = chain.joints_ws.data();
    const float l1 = chain.lengths_m[0], l2 = chain.lengths_m[1];
    const vec3 root = j[0];
    const vec3 to_target = target_ws - root;
    const float dist2 = glm::dot(to_target, to_target);
    const float dist = std::sqrt(dist2);
    const vec3 dir = dist > 1e-9f
                         ? to_target * (1.0f / dist)
                         : detail::normalizeOr(chain.root_frame_ws * kBoneAxis_ls, vec3(0, 1, 0));
    const float d = std::clamp(dist, std::abs(l1 - l2), l1 + l2);

    // Bend direction: perpendicular to the reach line, toward the hint.
    const vec3 hint = chain.use_pole ? chain.pole_ws - root : j[1] - root;
    vec3 bend = hint - dir * glm::dot(hint, dir);
    float b2 = glm::dot(bend, bend);
    if (b2 < 1e-12f) {
        const vec3 x = chain.root_frame_ws * vec3(1, 0, 0);
        bend = x - dir * glm::dot(x, dir);
        b2 = glm::dot(bend, bend);
        if (b2 < 1e-12f) {
            bend = anyPerpendicular(dir);
            b2 = 1.0f;
        }
    }
    bend *= 1.0f / std::sqrt(b2);

    float cos_a = 1.0f;
    if (l1 > 1e-9f) cos_a = (l1 * l1 + d * d - l2 * l2) / (2.0f * l1 * std::max(d, 1e-9f));
    cos_a = std::clamp(cos_a, -1.0f, 1.0f);
    const float sin_a = std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a));
    const vec3 old_d0 = j[1] - root, old_d1 = j[2] - j[1];
    j[1] = root + (dir * cos_a + bend * sin_a) * l1;
    j[2] = j[1] + detail::normalizeOr(target_ws - j[1], dir) * l2;

    if (!chain.constraints.empty()) {
        detail::forwardPass(chain, dir, true);
    } else if (!chain.frames_ws.empty()) {
        // Rotation recovery without the general pass: bone 0 turns by the shortest arc
        // between its directions; bone 1 is carried along, then turned by the arc from the
        // carried direction to its new one (the parent-space recovery, written in world).
        quat* f = chain.frames_ws.data();
        const vec3 d0 = detail::normalizeOr(j[1] - root, dir);
        const vec3 o0 = detail::normalizeOrElse(old_d0, [&] { return f[0] * kBoneAxis_ls; });
        const quat g = detail::shortestArc(o0, d0);
        const vec3 carried =
            g * detail::normalizeOrElse(old_d1, [&] { return f[1] * kBoneAxis_ls; });
        const vec3 d1 = detail::normalizeOr(j[2] - j[1], carried);
        f[0] = glm::normalize(g * f[0]);
        f[1] = glm::normalize(detail::shortestArc(carried, d1) * (g * f[1]));
    }
    const float error = glm::distance(j[2], target_ws);
    return {detail::finalStatus(error, kTwoBoneTolerance_m, dist, l1 + l2), 1, error};
}

}  // namespace

/// The checks, then the unconstrained solve when the triangle exists (target strictly
/// between |l1 - l2| and l1 + l2 from the root, a bend direction, no opposite arcs): the
/// same pose and frames as the general form above, with the square roots off each
/// other's paths. The knee is root + t·x + b̂·h with t the reach vector,
/// x = (l1² + d² - l2²) / 2d² (no |t| needed) and b the hint's part normal to t scaled by
/// d² (no division); the foot is at l2 from the knee along the line to the target, whose
/// length is l2 up to rounding, so one Newton step from 1/l2 gives 1/|v|. Frames: each bone
/// turns by the shortest arc from its frame's +Y (the frames are the state, as in the
/// general recovery) to its new direction; the arcs are kept unnormalised and each frame's
/// norm is the product of its factors' norms, so the quaternion products run on 4-float
/// vectors and both frames share one vector square root and one division. Constrained
/// chains and the cases the closed form does not cover go to the general form, with
/// nothing written.
//
// Compiled twice on x86-64, as the leg kernels are: for x86-64-v3 (three-operand AVX
// forms) and for the baseline, picked by the loader. Contraction stays off in both, so
// that both clones round alike.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default"), optimize("fp-contract=off")))
#endif
SolveResult
solveTwoBone(const ChainView& chain, const vec3& target_ws) {
    float n0 = 1.0f, n1 = 1.0f;
    if (!validTwoBone(chain, target_ws, n0, n1)) return {SolveStatus::kInvalidInput, 0, 0.0f};
    if (!chain.constraints.empty()) return solveTwoBoneGeneral(chain, target_ws);
    vec3* j = chain.joints_ws.data();
    const float l1 = chain.lengths_m[0], l2 = chain.lengths_m[1];
    const F4 root = load3(j[0]), target = load3(target_ws);
    const F4 t = target - root;
    const float d2 = dot4(t, t);
    const float lo = l1 - l2, hi = l1 + l2;
    if (!(d2 > lo * lo && d2 < hi * hi && d2 > 1e-18f && l1 > 1e-9f && l2 > 1e-6f))
        return solveTwoBoneGeneral(chain, target_ws);
    const F4 hint = load3(chain.use_pole ? chain.pole_ws : j[1]) - root;
    const F4 bend = hint * d2 - t * dot4(hint, t);
    const float b2 = dot4(bend, bend);
    if (!(b2 >= 1e-12f * d2 * d2)) return solveTwoBoneGeneral(chain, target_ws);
    const float x = (l1 * l1 + d2 - l2 * l2) * (0.5f / d2);
    // The bend part of the knee, h / |bend| with h² = l1² - x² d²: one square root.
    const float h_over_b = std::sqrt(std::max(0.0f, l1 * l1 - x * x * d2) / b2);
    const F4 knee_off = t * x + bend * h_over_b;
    const F4 knee = root + knee_off;
    const F4 v = target - knee;
    const float r2 = dot4(v, v);
    const float inv_l2 = 1.0f / l2;
    const float q = r2 * inv_l2 * inv_l2;
    float inv_r;
    if (std::abs(q - 1.0f) < 1e-3f)
        inv_r = inv_l2 * (1.5f - 0.5f * q);  // relative error below 4e-7
    else if (r2 > 1e-18f)
        inv_r = 1.0f / std::sqrt(r2);
    else
        return solveTwoBoneGeneral(chain, target_ws);
    const F4 d1 = v * inv_r;
    F4 f0 = splat4(0.0f), f1 = splat4(0.0f);  // written only with frames
    const bool frames = !chain.frames_ws.empty();
    if (frames) {
        const F4 g0 = load4(chain.frames_ws[0]), g1 = load4(chain.frames_ws[1]);
        // Bone 0's old direction is its frame's +Y scaled by n0 = |g0|², so the arc to
        // knee_off (length l1) is scaled by n0 l1.
        const F4 a0 = axisYScaled(g0, n0);
        const F4 a = withW(cross4(a0, knee_off), n0 * l1 + dot4(a0, knee_off));
        // Opposite directions: the general form's axis.
        if (!(a[3] > 1e-6f * l1)) return solveTwoBoneGeneral(chain, target_ws);
        const float a2 = dot4(a, a);
        // Bone 1's old direction carried by bone 0's arc, scaled by |a|² n1: the +Y of the
        // carried frame a · g1 (needed for the new frame anyway).
        const LeftProduct la(a);
        const F4 ag0 = la(g0), ag1 = la(g1);
        const float c_len = a2 * n1;
        const F4 carried = axisYScaled(ag1, c_len);
        const F4 b = withW(cross4(carried, d1), c_len + dot4(carried, d1));
        if (!(b[3] > 1e-6f * c_len)) return solveTwoBoneGeneral(chain, target_ws);
        // |a g0|² = |a|² n0 and |b a g1|² = |b|² |a|² n1: both norms from their factors,
        // both square roots and divisions in one vector operation each.
        const F4 sq = F4{a2 * n0, dot4(b, b) * c_len, 1.0f, 1.0f};
        const F4 inv = splat4(1.0f) / sqrt4(sq);
        f0 = ag0 * inv[0];
        f1 = LeftProduct(b)(ag1) * inv[1];
    }
    const F4 foot = knee + d1 * l2;
    j[1] = xyz(knee);
    j[2] = xyz(foot);
    if (frames) {
        store4(chain.frames_ws[0], f0);
        store4(chain.frames_ws[1], f1);
    }
    const F4 miss = foot - target;
    const float error = std::sqrt(dot4(miss, miss));
    // The distance to the target only tells a miss apart (stretched or not).
    const SolveStatus status =
        error <= kTwoBoneTolerance_m
            ? SolveStatus::kReached
            : detail::finalStatus(error, kTwoBoneTolerance_m, std::sqrt(d2), hi);
    return {status, 1, error};
}

}  // namespace tarsus::ik
