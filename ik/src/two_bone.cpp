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

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "chain_internal.h"

namespace tarsus::ik {

namespace {

constexpr float kTwoBoneTolerance_m = 1e-4f;
constexpr float kMaxTwoBoneLength_m = 1e4f;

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
/// (p0 + p2) + (p1 + p3) in lane 0: two shuffles and two vector adds, no lane moves.
inline float sum4(F4 p) {
    const F4 h = p + __builtin_shufflevector(p, p, 2, 3, 0, 1);
    return (h + __builtin_shufflevector(h, h, 1, 0, 3, 2))[0];
}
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
    // A reach too long to square has no direction in float.
    if (!(dist2 <= std::numeric_limits<float>::max())) return {SolveStatus::kInvalidInput, 0, 0.0f};
    const float dist = std::sqrt(dist2);
    const vec3 dir = dist > 1e-9f
                         ? to_target * (1.0f / dist)
                         : detail::normalizeOr(chain.root_frame_ws * kBoneAxis_ls, vec3(0, 1, 0));
    const float d = std::clamp(dist, std::abs(l1 - l2), l1 + l2);

    // Bend direction: perpendicular to the reach line, toward the hint. The hint is
    // scaled to its largest component first (a far one would overflow its square), and
    // its part along the line is projected out twice (once leaves, for a far hint nearly on
    // the line, a part along it as large as what is normal to it).
    vec3 hint = chain.use_pole ? chain.pole_ws - root : j[1] - root;
    const float hint_max = std::max({std::abs(hint.x), std::abs(hint.y), std::abs(hint.z)});
    if (hint_max > 1.0f) hint *= 1.0f / hint_max;
    vec3 bend = hint - dir * glm::dot(hint, dir);
    bend -= dir * glm::dot(bend, dir);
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

/// What the closed form needs of a limb: its lengths and the terms derived from them
/// (precomputed once in a TwoBoneModel, derived per call for a ChainView). The closed form
/// takes squared reaches strictly between lo_sq and hi_sq: lo_sq is at least 1e-18 (a
/// target on the root has no reach line), and hi_sq is -1 when a bone is too short for the
/// closed form's divisions (so that every reach goes to the general form).
struct Limb {
    float l1, l2, l1_sq, l2_sq, inv_l2, lo_sq, hi_sq;
};

inline Limb limbOf(float l1, float l2) {
    const float lo = l1 - l2, hi = l1 + l2;
    const bool closed = l1 > 1e-9f && l2 > 1e-6f;
    return {
        l1, l2, l1 * l1, l2 * l2, 1.0f / l2, std::max(lo * lo, 1e-18f), closed ? hi * hi : -1.0f};
}

/// The unconstrained solve when the triangle exists (target strictly between |l1 - l2| and
/// l1 + l2 from the root, a bend direction, no opposite arcs), on valid input: writes
/// joints 1 and 2 (and the frames when `frames` is not null, whose squared norms are `n0`,
/// `n1`) and returns true; returns false with nothing written for the cases the general
/// form handles. The knee is root + t·x + b̂·h with t the reach vector,
/// x = (l1² + d² - l2²) / 2d² (no |t| needed) and b the hint's part normal to t scaled by
/// d² (no division); the foot is at l2 from the knee along the line to the target, whose
/// length is l2 up to rounding, so one Newton step from 1/l2 gives 1/|v|. Frames: each bone
/// turns by the shortest arc from its frame's +Y (the frames are the state, as in the
/// general recovery) to its new direction; the arcs are kept unnormalised and each frame's
/// norm is the product of its factors' norms, so the quaternion products run on 4-float
/// vectors and both frames share one vector square root and one division.
[[gnu::always_inline]] inline bool closedForm(const Limb& L, const vec3& root_ws,
                                              const vec3& target_ws, const vec3& hint_ws, vec3* j,
                                              quat* frames, float n0, float n1, SolveResult& out) {
    const float l1 = L.l1, l2 = L.l2;
    const F4 root = load3(root_ws), target = load3(target_ws);
    const F4 t = target - root;
    const float d2 = dot4(t, t);
    if (!(d2 > L.lo_sq && d2 < L.hi_sq)) return false;
    const F4 hint = load3(hint_ws) - root;
    // The hint's part normal to t, scaled by d² (no division). Its rounding leaves a part
    // along t of about the float epsilon times |hint|, which tilts the knee off its bone's
    // length by that over |hint's normal part|: the closed form takes hints at least a
    // tenth as far from the reach line as from the root (an error below 2e-6), the general
    // form (which projects twice) the others, such as a far pole nearly on the line.
    const F4 bend = hint * d2 - t * dot4(hint, t);
    const float b2 = dot4(bend, bend);
    const float h2 = dot4(hint, hint);
    // A non-finite root, target or hint fails here or above: NaN compares false, and an
    // infinite hint makes b2 infinite or NaN (so does a finite one too large to square).
    if (!(b2 >= d2 * d2 * std::max(1e-12f, 0.01f * h2) && b2 <= std::numeric_limits<float>::max()))
        return false;
    const float x = (L.l1_sq + d2 - L.l2_sq) * (0.5f / d2);
    // The bend part of the knee, h / |bend| with h² = l1² - x² d²: one square root.
    const float h_over_b = std::sqrt(std::max(0.0f, L.l1_sq - x * x * d2) / b2);
    const F4 knee_off = t * x + bend * h_over_b;
    const F4 knee = root + knee_off;
    const F4 v = target - knee;
    const float r2 = dot4(v, v);
    const float inv_l2 = L.inv_l2;
    const float q = r2 * inv_l2 * inv_l2;
    float inv_r;
    if (std::abs(q - 1.0f) < 1e-3f)
        inv_r = inv_l2 * (1.5f - 0.5f * q);  // relative error below 4e-7
    else if (r2 > 1e-18f)
        inv_r = 1.0f / std::sqrt(r2);
    else
        return false;
    const F4 d1 = v * inv_r;
    F4 f0 = splat4(0.0f), f1 = splat4(0.0f);  // written only with frames
    if (frames) {
        const F4 g0 = load4(frames[0]), g1 = load4(frames[1]);
        // Bone 0's old direction is its frame's +Y scaled by n0 = |g0|², so the arc to
        // knee_off (length l1) is scaled by n0 l1.
        const F4 a0 = axisYScaled(g0, n0);
        const F4 a = withW(cross4(a0, knee_off), n0 * l1 + dot4(a0, knee_off));
        // Opposite directions: the general form's axis.
        if (!(a[3] > 1e-6f * l1)) return false;
        // (Not 2 |u||v| a.w, which equals |a|² only with exact norms: near opposite
        // directions its rounding leaves the frames off unit and their +Y off the bone.)
        const float a2 = dot4(a, a);
        // Bone 1's old direction carried by bone 0's arc, scaled by |a|² n1: the +Y of the
        // carried frame a · g1 (needed for the new frame anyway).
        const LeftProduct la(a);
        const F4 ag0 = la(g0), ag1 = la(g1);
        const float c_len = a2 * n1;
        const F4 carried = axisYScaled(ag1, c_len);
        const F4 b = withW(cross4(carried, d1), c_len + dot4(carried, d1));
        if (!(b[3] > 1e-6f * c_len)) return false;
        // |a g0|² = |a|² n0 and |b a g1|² = |b|² |a|² n1: both norms from their factors,
        // both square roots and divisions in one vector operation each.
        const F4 inv = splat4(1.0f) / sqrt4(F4{a2 * n0, dot4(b, b) * c_len, 1.0f, 1.0f});
        const float inv0 = inv[0], inv1 = inv[1];
        f0 = ag0 * inv0;
        f1 = LeftProduct(b)(ag1) * inv1;
    }
    const F4 foot = knee + d1 * l2;
    j[1] = xyz(knee);
    j[2] = xyz(foot);
    if (frames) {
        store4(frames[0], f0);
        store4(frames[1], f1);
    }
    const F4 miss = foot - target;
    const float error = std::sqrt(dot4(miss, miss));
    // The distance to the target only tells a miss apart (stretched or not).
    const SolveStatus status =
        error <= kTwoBoneTolerance_m
            ? SolveStatus::kReached
            : detail::finalStatus(error, kTwoBoneTolerance_m, std::sqrt(d2), l1 + l2);
    out = {status, 1, error};
    return true;
}

/// The squared norms of two frames, true when both are unit (false for NaN).
inline bool unitFrames(const quat* f, float& n0, float& n1) {
    const F4 f0 = load4(f[0]), f1 = load4(f[1]);
    n0 = dot4(f0, f0);
    n1 = dot4(f1, f1);
    return n0 > 0.998f && n0 < 1.002f && n1 > 0.998f && n1 < 1.002f;
}

}  // namespace

/// The checks, then the closed form; constrained chains and the cases the closed form does
/// not cover go to the general form.
//
// Both entry points are compiled twice on x86-64, as the leg kernels are: for x86-64-v3
// (three-operand AVX forms) and for the baseline, picked by the loader. Contraction stays
// off in both, so that both clones round alike.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TARSUS_TWO_BONE_CLONES \
    __attribute__((target_clones("arch=x86-64-v3", "default"), optimize("fp-contract=off")))
#else
#define TARSUS_TWO_BONE_CLONES
#endif

TARSUS_TWO_BONE_CLONES SolveResult solveTwoBone(const ChainView& chain, const vec3& target_ws) {
    float n0 = 1.0f, n1 = 1.0f;
    if (!validTwoBone(chain, target_ws, n0, n1)) return {SolveStatus::kInvalidInput, 0, 0.0f};
    if (!chain.constraints.empty()) return solveTwoBoneGeneral(chain, target_ws);
    vec3* j = chain.joints_ws.data();
    const Limb limb = limbOf(chain.lengths_m[0], chain.lengths_m[1]);
    SolveResult r;
    if (closedForm(limb, j[0], target_ws, chain.use_pole ? chain.pole_ws : j[1], j,
                   chain.frames_ws.empty() ? nullptr : chain.frames_ws.data(), n0, n1, r))
        return r;
    return solveTwoBoneGeneral(chain, target_ws);
}

Result<TwoBoneModel> buildTwoBoneModel(float length0_m, float length1_m) {
    const float l[2] = {length0_m, length1_m};
    for (int i = 0; i < 2; ++i)
        if (!(l[i] > 0.0f) || !std::isfinite(l[i]))
            return Error{"length" + std::to_string(i) + "_m: must be > 0 and finite, got " +
                         std::to_string(l[i])};
    // The frames' norms square products of squared lengths: up to 10 km they stay finite.
    for (int i = 0; i < 2; ++i)
        if (l[i] > kMaxTwoBoneLength_m)
            return Error{"length" + std::to_string(i) + "_m: must be at most " +
                         std::to_string(kMaxTwoBoneLength_m) + ", got " + std::to_string(l[i])};
    const Limb limb = limbOf(l[0], l[1]);
    TwoBoneModel m;
    static_assert(sizeof(Limb) == sizeof(m.terms_));
    std::memcpy(m.terms_, &limb, sizeof(limb));
    return m;
}

/// The model's precomputed terms, for the solve below.
struct TwoBoneAccess {
    static Limb limb(const TwoBoneModel& m) {
        Limb l;
        std::memcpy(&l, m.terms_, sizeof(l));
        return l;
    }
};

/// The model form's cases the closed form hands over, out of line (so that the common
/// call saves no registers for it). Every non-finite root, target or hint fails one of the
/// closed form's tests, so they are checked here, off the common path (a model that was
/// not built, whose lengths are 0, always comes here too); then the general form runs on a
/// view of the same limb. Joints 1 and 2 are outputs (the hint aside): the general form
/// reads them only as old directions, and falls back to the frames' where they are not
/// finite.
[[gnu::noinline]] static SolveResult twoBoneModelFallback(const TwoBoneModel& model,
                                                          const TwoBoneGoal& goal,
                                                          std::span<vec3, 3> joints_ws,
                                                          std::span<quat> frames_ws) {
    vec3* j = joints_ws.data();
    const vec3& hint = goal.use_pole ? goal.pole_ws : j[1];
    if (!(model.length0() > 0.0f) || !isFinite(goal.root_ws) || !isFinite(goal.target_ws) ||
        !isFinite(hint))
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    // The general form refuses a reach too long to square only after joint 0 is set to the
    // root below: refused here first, so that nothing is written.
    const vec3 reach = goal.target_ws - goal.root_ws;
    if (!(glm::dot(reach, reach) <= std::numeric_limits<float>::max()))
        return {SolveStatus::kInvalidInput, 0, 0.0f};
    const float lengths[2] = {model.length0(), model.length1()};
    j[0] = goal.root_ws;
    ChainView view;
    view.joints_ws = joints_ws;
    view.lengths_m = lengths;
    view.frames_ws = frames_ws;
    view.root_frame_ws = goal.root_frame_ws;
    view.pole_ws = goal.pole_ws;
    view.use_pole = goal.use_pole;
    return solveTwoBoneGeneral(view, goal.target_ws);
}

TARSUS_TWO_BONE_CLONES SolveResult solveTwoBone(const TwoBoneModel& model, const TwoBoneGoal& goal,
                                                std::span<vec3, 3> joints_ws,
                                                std::span<quat> frames_ws) {
    const vec3& hint = goal.use_pole ? goal.pole_ws : joints_ws[1];
    if (!unitQuat(goal.root_frame_ws)) return {SolveStatus::kInvalidInput, 0, 0.0f};
    float n0 = 1.0f, n1 = 1.0f;
    quat* frames = nullptr;
    if (!frames_ws.empty()) {
        if (frames_ws.size() != 2 || !unitFrames(frames_ws.data(), n0, n1))
            return {SolveStatus::kInvalidInput, 0, 0.0f};
        frames = frames_ws.data();
    }
    vec3* j = joints_ws.data();
    SolveResult r;
    if (closedForm(TwoBoneAccess::limb(model), goal.root_ws, goal.target_ws, hint, j, frames, n0,
                   n1, r)) {
        j[0] = goal.root_ws;
        return r;
    }
    return twoBoneModelFallback(model, goal, joints_ws, frames_ws);
}

}  // namespace tarsus::ik
