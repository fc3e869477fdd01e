#pragma once
// The planar leg solve over a lane type (see leg_lanes.h): one leg (float) or eight
// (F8), from the same code.
//
// Design note. A leg whose knees are hinges about parallel axes lies in one plane below
// the hip. The solve (1) picks the plane and its origin O from the hip kind: ball hips
// take the plane through hip, target and pole, with the normal's sign kept from the last
// frame; yaw hips solve A cos Δ + B sin Δ = C for the hinge angle Δ that puts the target
// in the plane (no trig: the two roots are the unit vector (A, B)/R turned by ± acos(C/R),
// formed from C/R and its complement); pitch hips have a fixed plane. (2) It solves the
// planar chain by 2D FABRIK with the limits as angle clamps: every limit is an arc kept
// as its centre and end directions and the cosine of its half-width, so a range test is
// one dot product and a clamp one cross product (no trig in the loops). Backward passes
// apply each knee's limit in reverse, bone k relative to bone k+1 (the arc mirrored);
// forward passes have the last word, so the pose is always inside the knee limits.
// (3) Ball hips then check the coxa against its cone: a circular cone meets the plane in
// an arc known in closed form (cos w = cos h / cos δ, δ the axis' elevation off the
// plane); an elliptical cone's arc ends are found by bisection on the ellipse test in
// the swing plane, only for lanes whose coxa left the cone. Twist limits are met by
// turning the plane about the hip–target line (which keeps the planar solution and the
// target): the local hip rotation along that family is c·q_a + s·q_b, so the turn that
// puts the twist on its limit is a 2-vector normalisation. Lanes still outside a hip limit
// after three rounds are flagged for the general path.

#include <cstddef>
#include <type_traits>

#include "leg_lanes.h"
#include "tarsus/ik/leg.h"

namespace tarsus::ik::detail {

/// Eight lanes of LegPlanarParams (see leg.h for the fields' meaning). Aligned to 32 bytes
/// with every lane vector at a multiple of 32 (the small fields last): code built for the
/// baseline target aligns F8 to 16 only, and the AVX2 build of the kernel, which reads
/// blocks built by the baseline code, loads F8 with 32-byte aligned moves.
struct alignas(32) LegBlock {
    F8 len[kMaxLegBones];
    F8 reach_m;
    F8 rel_cx[kMaxLegBones], rel_cy[kMaxLegBones], rel_cos_hw[kMaxLegBones];
    F8 rel_lox[kMaxLegBones], rel_loy[kMaxLegBones], rel_hix[kMaxLegBones], rel_hiy[kMaxLegBones];
    V3<F8> base_c_rs, base_lo_rs, base_hi_rs;
    F8 base_cos_hw;
    V3<F8> normal_rest_rs, plane_axis_ls;
    V3<F8> cone_axis_rs, cone_ref_rs, cone_ref2_rs;
    F8 cone_ha, cone_hb, cone_cos_h;
    F8 twist_lo_c, twist_lo_s, twist_hi_c, twist_hi_s;
    V3<F8> yaw_u_rs, yaw_m_par_rs, yaw_m_perp_rs, yaw_w_rs, yaw_coxa_rs;
    F8 yaw_k, yaw_len;
    F8 yaw_cx, yaw_cy, yaw_cos_hw, yaw_lox, yaw_loy, yaw_hix, yaw_hiy;
    // For the frames (planarFramesLanes).
    V3<F8> rest_dir_ps[kMaxLegBones], hinge_axis_ps[kMaxLegBones];
    Q4<F8> rest_local[kMaxLegBones];
    V3<F8> plane_axis_o_ls;
    uint8_t planar_bones = 0, cone = 0;
    bool twist_limited = false;
};
static_assert(sizeof(V3<F8>) % 32 == 0 && sizeof(Q4<F8>) % 32 == 0 &&
                  offsetof(LegBlock, plane_axis_o_ls) % 32 == 0,
              "every lane vector of a LegBlock at a multiple of 32 bytes");

/// x · 0 is 0 for a finite x and NaN for an infinite or NaN one, so a sum of these is 0
/// exactly when every term is finite: one test for many values, no branch per value.
inline float zeroIfFinite(const vec3& v) { return v.x * 0.0f + v.y * 0.0f + v.z * 0.0f; }

/// Whether every field of a goal and the state is finite (the per-solve check of the leg
/// handle).
inline bool finiteGoalAndState(const LegGoal& g, const LegState& s) {
    const quat& r = g.root_frame_ws;
    const float z = zeroIfFinite(g.hip_ws) + zeroIfFinite(g.target_ws) + zeroIfFinite(g.pole_ws) +
                    zeroIfFinite(vec3(r.x, r.y, r.z)) + r.w * 0.0f + zeroIfFinite(s.normal_rs);
    return z == 0.0f;
}

inline float ld(float x) { return x; }
inline F8 ld(F8 x) { return x; }
inline V3<float> ld(const vec3& v) { return {v.x, v.y, v.z}; }
inline V3<F8> ld(const V3<F8>& v) { return v; }

/// One or eight legs' inputs and outputs.
template <class F>
struct LegLanes {
    V3<F> hip, target, pole;
    Q4<F> root;
    V3<F> joints[kMaxLegBones + 1];  // in: warm start; out: the pose
    V3<F> normal_rs;                 // in/out: LegState
    F error, iterations, status;     // status: 0 reached, 1 unreachable, 2 iteration limit
    MaskOf<F> fallback;              // a hip limit is still violated: take the general path
};
static_assert(offsetof(LegLanes<F8>, fallback) % 32 == 0,
              "every lane vector of LegLanes<F8> at a multiple of 32 bytes (see LegBlock)");

/// An arc of allowed directions: centre, cosine of the half-width (< -1: no limit), ends.
template <class F>
struct Arc {
    V2<F> c;
    F cos_hw;
    V2<F> lo, hi;
};

/// `r` (a unit direction in the arc's frame) clamped into the arc: the nearer end when
/// outside.
template <class F>
inline V2<F> clampArc(const Arc<F>& a, const V2<F>& r) {
    if constexpr (std::is_same_v<F, float>) {
        // One lane: the usual case (inside) costs one dot product.
        if (dot(r, a.c) >= a.cos_hw) return r;
        return cross(a.c, r) >= 0.0f ? a.hi : a.lo;
    }
    const auto inside = dot(r, a.c) >= a.cos_hw;
    const auto hi_side = cross(a.c, r) >= splat<F>(0.0f);
    return sel(inside, r, sel(hi_side, a.hi, a.lo));
}
/// Direction `d` clamped so that its angle from `parent` lies in `a`: `d` itself when
/// inside (turning r back by parent would give d again, up to rounding, one step later on
/// the passes' critical path), else the nearer end turned back by parent.
template <class F>
inline V2<F> clampRelative(const Arc<F>& a, const V2<F>& parent, const V2<F>& d) {
    const V2<F> r{dot(parent, d), cross(parent, d)};
    const auto back = [&](const V2<F>& c) {
        return V2<F>{parent.x * c.x - parent.y * c.y, parent.y * c.x + parent.x * c.y};
    };
    if constexpr (std::is_same_v<F, float>) {
        if (dot(r, a.c) >= a.cos_hw) return d;
        return back(cross(a.c, r) >= 0.0f ? a.hi : a.lo);
    }
    const auto inside = dot(r, a.c) >= a.cos_hw;
    const auto hi_side = cross(a.c, r) >= splat<F>(0.0f);
    return sel(inside, d, back(sel(hi_side, a.hi, a.lo)));
}
/// The arc of angles from the child back to the parent (the mirror of `a`).
template <class F>
inline Arc<F> mirrored(const Arc<F>& a) {
    return {{a.c.x, -a.c.y}, a.cos_hw, {a.hi.x, -a.hi.y}, {a.lo.x, -a.lo.y}};
}
template <class F>
inline V2<F> rot2(const V2<F>& v, F c, F s) {
    return {v.x * c - v.y * s, v.x * s + v.y * c};
}
template <class F>
inline V2<F> project2(const V3<F>& v, const V3<F>& e1, const V3<F>& e2) {
    return {dot(v, e1), dot(v, e2)};
}
/// v turned by (c, s) about the unit axis u (Rodrigues).
template <class F>
inline V3<F> rotateAbout(const V3<F>& v, const V3<F>& u, F c, F s) {
    const V3<F> par = u * dot(u, v);
    const V3<F> perp = v - par;
    return par + perp * c + cross(u, perp) * s;
}

/// The hip's local rotation (root space) whose +Y is `d_rs` and whose `axis_ls` maps to
/// `n_rs` (both pairs unit and perpendicular): the swing Y → d, then the turn about d
/// that takes the swung axis to n.
template <class F>
inline Q4<F> hipLocal(const V3<F>& d, const V3<F>& n, const V3<F>& axis_ls) {
    const F one = splat<F>(1.0f), zero = splat<F>(0.0f);
    const auto opposite = d.y < splat<F>(-1.0f + 1e-6f);
    const Q4<F> s1 =
        sel(opposite, Q4<F>{zero, one, zero, zero}, normalize(Q4<F>{one + d.y, d.z, zero, -d.x}));
    const V3<F> a1 = rotate(s1, axis_ls);
    const F c = dot(a1, n);
    const V3<F> x = cross(a1, n);
    const auto flip = c < splat<F>(-1.0f + 1e-6f);
    const Q4<F> s2 =
        sel(flip, Q4<F>{zero, d.x, d.y, d.z}, normalize(Q4<F>{one + c, x.x, x.y, x.z}));
    return mul(s2, s1);
}

/// Whether the unit `d` (world) lies in the elliptical cone (axis ca, ref cr, cb = ca × cr,
/// half-angles ha toward cr and hb toward cb): the swing angle phi against the ellipse's
/// radius in the swing's direction, phi² ((x/ha)² + (y/hb)²) <= x² + y², no division.
template <class F>
inline MaskOf<F> inEllipticalXyz(F x, F y, F z, F inv_ha, F inv_hb) {
    const F r2 = x * x + y * y;
    const F phi = fastAtan2(lSqrt(r2), z);
    const F qx = x * inv_ha, qy = y * inv_hb;
    return phi * phi * (qx * qx + qy * qy) <= r2 * splat<F>(1.0f - 1e-5f);
}
template <class F>
inline MaskOf<F> inEllipticalCone(const V3<F>& d, const V3<F>& ca, const V3<F>& cr, const V3<F>& cb,
                                  F inv_ha, F inv_hb) {
    return inEllipticalXyz(dot(d, cr), dot(d, cb), dot(d, ca), inv_ha, inv_hb);
}

/// cos and sin of pi / 2^(k+2), k = 0..13: the half-widths of the elliptical arc's
/// bisection steps, which start a quarter turn wide.
inline constexpr float kHalvingCos[14] = {
    0.70710678f, 0.92387953f, 0.98078528f, 0.99518473f, 0.99879546f, 0.99969882f, 0.99992470f,
    0.99998118f, 0.99999529f, 0.99999882f, 0.99999971f, 0.99999993f, 0.99999998f, 1.0f};
inline constexpr float kHalvingSin[14] = {
    0.70710678f, 0.38268343f, 0.19509032f, 0.09801714f, 0.04906767f, 0.02454123f, 0.01227154f,
    0.00613588f, 0.00306796f, 0.00153398f, 0.00076699f, 0.00038350f, 0.00019175f, 0.00009587f};

/// Solves one or eight legs in their bend planes (see the design note). `kBones` > 0 is the
/// planar bone count known at compile time (the passes unroll and their points stay in
/// registers); 0 reads it from `p`.
template <class F, int kBones, LegShape kShape, class P>
void solvePlanarLanes(const P& p, const FabrikSettings& s, LegLanes<F>& io) {
    using M = MaskOf<F>;
    const F zero = splat<F>(0.0f), one = splat<F>(1.0f);
    const F tol = splat<F>(s.tolerance_m);
    const F min_progress = splat<F>(s.min_progress_fraction * s.tolerance_m);
    const int m = kBones > 0 ? kBones : p.planar_bones;
    constexpr bool yaw = kShape == LegShape::kYawHip;
    constexpr bool ball = kShape == LegShape::kBallHip;
    const int j0 = yaw ? 1 : 0;  // first planar joint
    const Q4<F>& root = io.root;

    // ---- 1. The plane: normal, origin, and the absolute arc of planar bone 0 ----
    V3<F> nrm, origin = io.hip;
    V3<F> base_c{zero, zero, zero}, base_lo = base_c, base_hi = base_c;
    F base_cos_hw = splat<F>(-2.0f);
    M no_exact = maskFalse(M{});
    // The target's offset from the origin within the plane (set below for ball hips).
    V3<F> in_plane_ball{zero, zero, zero};
    if constexpr (ball) {
        const V3<F> h = io.target - io.hip, q = io.pole - io.hip;
        const V3<F> prev = rotate(root, io.normal_rs);
        V3<F> c = cross(h, q);
        const auto degenerate = dot(c, c) <= splat<F>(1e-10f) * dot(h, h) * dot(q, q);
        if (anyOf(degenerate)) {
            // Pole on the hip–target line: keep last frame's plane, turned to hold the target.
            const V3<F> hn = normalizeOr(h, prev);
            c = sel(degenerate, prev - hn * dot(prev, hn), c);
        }
        // The normal's sign from c itself (same sign as the unit normal's), so that the
        // normal's square root runs beside the in-plane direction's instead of before it.
        const F c2 = dot(c, c);
        const auto has_c = c2 > splat<F>(1e-24f);
        const F sc = sel(dot(c, prev) < zero, -one, one) / lSqrt(sel(has_c, c2, one));
        nrm = sel(has_c, c * sc, prev);
        // c is normal to h by construction (both branches above), so h is already in the
        // plane; only a lane that fell back to last frame's normal needs the projection.
        in_plane_ball = h;
        if (anyOf(mNot(has_c))) in_plane_ball = sel(has_c, h, h - nrm * dot(h, nrm));
    } else if constexpr (kShape == LegShape::kPitchHip) {
        nrm = rotate(root, ld(p.normal_rest_rs));
        base_c = rotate(root, ld(p.base_c_rs));
        base_lo = rotate(root, ld(p.base_lo_rs));
        base_hi = rotate(root, ld(p.base_hi_rs));
        base_cos_hw = ld(p.base_cos_hw);
    } else {
        // Yaw hip: A cos Δ + B sin Δ = C, the roots nearest rest within the range.
        const V3<F> u = ld(p.yaw_u_rs);
        const V3<F> t_rs = rotateInv(root, io.target - io.hip);
        const F a = dot(t_rs, ld(p.yaw_m_perp_rs)), b = dot(t_rs, ld(p.yaw_w_rs));
        const F cc = ld(p.yaw_k) - dot(t_rs, ld(p.yaw_m_par_rs));
        const F r2 = a * a + b * b;
        const auto has = r2 > splat<F>(1e-18f);
        const F inv_r = one / lSqrt(sel(has, r2, one));
        const V2<F> base{sel(has, a * inv_r, one), sel(has, b * inv_r, zero)};
        const F ch_raw = cc * inv_r;
        no_exact = mOr(mNot(has), lAbs(ch_raw) > one);
        const F ch = lClamp(ch_raw, -one, one);
        const F sh = lSqrt(lMax(zero, one - ch * ch));
        const V2<F> r1 = rot2(base, ch, sh), r2v = rot2(base, ch, -sh);
        const Arc<F> yaw_arc{{ld(p.yaw_cx), ld(p.yaw_cy)},
                             ld(p.yaw_cos_hw),
                             {ld(p.yaw_lox), ld(p.yaw_loy)},
                             {ld(p.yaw_hix), ld(p.yaw_hiy)}};
        const auto in1 = dot(r1, yaw_arc.c) >= yaw_arc.cos_hw;
        const auto in2 = dot(r2v, yaw_arc.c) >= yaw_arc.cos_hw;
        // Prefer a root inside the range, then the one nearer rest (larger cos Δ).
        const auto pick1 = mOr(
            mAnd(in1, mNot(in2)),
            mAnd(mNot(mAnd(in2, mNot(in1))), sel(mAnd(in1, in2), r1.x, dot(r1, yaw_arc.c)) >=
                                                 sel(mAnd(in1, in2), r2v.x, dot(r2v, yaw_arc.c))));
        const V2<F> pick = sel(pick1, r1, r2v);
        const V2<F> delta = clampArc(yaw_arc, pick);
        no_exact = mOr(no_exact, mNot(mOr(in1, in2)));
        const F cd = delta.x, sd = delta.y;
        const V3<F> coxa = rotate(root, rotateAbout(ld(p.yaw_coxa_rs), u, cd, sd));
        origin = io.hip + coxa * ld(p.yaw_len);
        const V3<F> n_rs = ld(p.yaw_m_par_rs) + ld(p.yaw_m_perp_rs) * cd + ld(p.yaw_w_rs) * sd;
        nrm = rotate(root, n_rs);
        base_c = rotate(root, rotateAbout(ld(p.base_c_rs), u, cd, sd));
        base_lo = rotate(root, rotateAbout(ld(p.base_lo_rs), u, cd, sd));
        base_hi = rotate(root, rotateAbout(ld(p.base_hi_rs), u, cd, sd));
        base_cos_hw = ld(p.base_cos_hw);
        io.joints[1] = origin;
    }
    io.joints[0] = io.hip;

    // ---- 2. The plane's basis: e1 toward the target (in the plane), e2 = n × e1 ----
    const V3<F> to_t = io.target - origin;
    const V3<F> in_plane = ball ? in_plane_ball : to_t - nrm * dot(to_t, nrm);
    const auto at_origin = dot(in_plane, in_plane) <= splat<F>(1e-24f);
    V3<F> fb1{one, zero, zero};
    if (anyOf(at_origin)) {
        // Target on the plane's normal through the origin: toward the current foot.
        const V3<F> foot = io.joints[j0 + m] - origin;
        fb1 = normalizeOr(
            foot - nrm * dot(foot, nrm),
            normalizeOr(cross(nrm, V3<F>{zero, zero, one}),
                        normalizeOr(cross(nrm, V3<F>{one, zero, zero}), V3<F>{zero, one, zero})));
    }
    const V3<F> e1 = normalizeOr(in_plane, fb1);
    V3<F> e2 = cross(nrm, e1);
    const V2<F> t2{dot(to_t, e1), zero};

    // Planar warm start: the joints projected on the plane.
    V2<F> pt[kMaxLegBones + 1];
    V2<F> dir[kMaxLegBones];
    pt[0] = {zero, zero};
    for (int k = 1; k <= m; ++k) pt[k] = project2(io.joints[j0 + k] - origin, e1, e2);

    // Knee arcs and lengths are read from the parameters where the passes use them (not
    // copied to locals first): fewer values live across the passes, fewer spills.
    const auto rel = [&](int k) {
        return Arc<F>{{ld(p.rel_cx[k]), ld(p.rel_cy[k])},
                      ld(p.rel_cos_hw[k]),
                      {ld(p.rel_lox[k]), ld(p.rel_loy[k])},
                      {ld(p.rel_hix[k]), ld(p.rel_hiy[k])}};
    };
    Arc<F> base;
    const auto setBaseFromWorld = [&](const V3<F>& e2_now) {
        base = {normalizeOr(project2(base_c, e1, e2_now), V2<F>{one, zero}), base_cos_hw,
                normalizeOr(project2(base_lo, e1, e2_now), V2<F>{one, zero}),
                normalizeOr(project2(base_hi, e1, e2_now), V2<F>{one, zero})};
    };
    if (!ball)
        setBaseFromWorld(e2);
    else
        base = {{one, zero}, splat<F>(-2.0f), {one, zero}, {one, zero}};

    // Ball hips: the cone in world space, and its arc in the current plane.
    const bool has_cone = ball && p.cone != 0;
    V3<F> ca{zero, zero, zero}, cr = ca, cb = ca;
    F inv_ha = one, inv_hb = one;
    if (has_cone) {
        ca = rotate(root, ld(p.cone_axis_rs));
        if (p.cone == 2) {
            cr = rotate(root, ld(p.cone_ref_rs));
            cb = rotate(root, ld(p.cone_ref2_rs));
            inv_ha = one / ld(p.cone_ha);
            inv_hb = one / ld(p.cone_hb);
        }
    }
    const auto coneArc = [&](const V3<F>& e2_now, M lanes) {
        const V2<F> c2 = project2(ca, e1, e2_now);
        const F cp2 = dot(c2, c2);
        Arc<F> a;
        if (p.cone == 1) {
            // The arc's half-width w: cos w = cos h / cp, cp = |c2| (the axis' projection).
            // The range test is kept scaled by cp (dot(r, c2) >= cos h, the same test as
            // dot(r, centre) >= cos w), so that it waits on no square root or division;
            // only the ends, needed when a bone is clamped, do.
            const F cos_h = ld(p.cone_cos_h);
            const auto meets = cp2 > splat<F>(1e-18f);
            const F inv_cp = one / lSqrt(sel(meets, cp2, one));
            const V2<F> centre = sel(meets, c2 * inv_cp, V2<F>{one, zero});
            // Plane outside the cone (cp < cos h): the nearest direction, flagged later.
            const F cos_hw =
                lMin(sel(meets, cos_h * inv_cp, sel(cos_h > zero, splat<F>(2.0f), splat<F>(-2.0f))),
                     one);
            const F sin_hw = sel(meets, lSqrt(lMax(zero, cp2 - cos_h * cos_h)) * inv_cp, zero);
            const auto whole = cos_hw < splat<F>(-1.0f + 1e-6f);
            a = {sel(meets, c2, centre), sel(whole, splat<F>(-2.0f), sel(meets, cos_h, cos_hw)),
                 rot2(centre, cos_hw, -sin_hw), rot2(centre, cos_hw, sin_hw)};
        } else {
            const V2<F> centre = normalizeOr(c2, V2<F>{one, zero});
            // Elliptical: bisect each end between the centre (inside when the plane meets
            // the cone) and the direction a quarter turn away (outside: half-angles < pi/2).
            // The bisection halves an angle, so each step turns the inside end by a known
            // angle (no normalisation), and the cone frame's coordinates of a plane
            // direction v are linear in v (three 2D dot products instead of a 3D point).
            // Both ends run in one loop: two independent chains.
            const V2<F> cx = project2(cr, e1, e2_now), cy = project2(cb, e1, e2_now),
                        cz = project2(ca, e1, e2_now);
            V2<F> lo = centre, hi = centre;
            for (int it = 0; it < 14; ++it) {
                const F c = splat<F>(kHalvingCos[it]), sn = splat<F>(kHalvingSin[it]);
                const V2<F> lo_mid = rot2(lo, c, -sn), hi_mid = rot2(hi, c, sn);
                const auto lo_ok = inEllipticalXyz(dot(lo_mid, cx), dot(lo_mid, cy),
                                                   dot(lo_mid, cz), inv_ha, inv_hb);
                const auto hi_ok = inEllipticalXyz(dot(hi_mid, cx), dot(hi_mid, cy),
                                                   dot(hi_mid, cz), inv_ha, inv_hb);
                lo = sel(lo_ok, lo_mid, lo);
                hi = sel(hi_ok, hi_mid, hi);
            }
            // Fourteen turns leave each end off unit by a few float roundings.
            lo = normalizeOr(lo, centre);
            hi = normalizeOr(hi, centre);
            const V2<F> mid = normalizeOr(lo + hi, centre);
            a = {mid, dot(mid, hi), lo, hi};
        }
        // Only `lanes` take the new arc.
        return Arc<F>{sel(lanes, a.c, base.c), sel(lanes, a.cos_hw, base.cos_hw),
                      sel(lanes, a.lo, base.lo), sel(lanes, a.hi, base.hi)};
    };
    const bool wide_ellipse =
        has_cone && p.cone == 2 && anyOf(lMin(ld(p.cone_ha), ld(p.cone_hb)) >= splat<F>(1.5f));
    const M all = mNot(maskFalse(M{}));
    if (has_cone && p.cone == 1) base = coneArc(e2, all);

    // ---- 3. Planar FABRIK with the limits as clamps ----
    const auto len = [&](int k) { return ld(p.len[k]); };
    // t2 lies on the plane's x axis: its direction is the sign of x (+x when tiny).
    const V2<F> t_dir{sel(t2.x < splat<F>(-1e-12f), -one, one), zero};
    const auto forward = [&]() {
        V2<F> prev = t_dir;
        for (int k = 0; k < m; ++k) {
            V2<F> d = normalizeOr(pt[k + 1] - pt[k], prev);
            d = k == 0 ? clampArc(base, d) : clampRelative(rel(k), prev, d);
            pt[k + 1] = pt[k] + d * len(k);
            dir[k] = d;
            prev = d;
        }
    };
    const auto backward = [&]() {
        pt[m] = t2;
        V2<F> child = dir[m - 1];
        for (int k = m - 1; k >= 1; --k) {
            V2<F> d = normalizeOr(pt[k + 1] - pt[k], dir[k]);
            if (k + 1 < m) d = clampRelative(mirrored(rel(k + 1)), child, d);
            pt[k] = pt[k + 1] - d * len(k);
            child = d;
        }
    };
    // The foot's squared miss: the stop test compares it with tol² and takes the square
    // root only for a leg that goes on (the progress test needs the distance itself).
    const F tol2 = tol * tol;
    const auto miss2 = [&]() {
        const V2<F> e = pt[m] - t2;
        return dot(e, e);
    };
    F iterations = zero;
    F error = zero;
    // Runs the passes on `lanes` from their current pt (others keep theirs). A run starts
    // with a forward pass over the warm start, so that the pose stays nearest the warm start
    // (callers that steer the knees through it rely on that) and a converged leg solved
    // again keeps its pose with no iteration.
    constexpr bool kOneLane = std::is_same_v<F, float>;
    const auto run = [&](M lanes) {
        if constexpr (kOneLane) {
            // One lane: no masks to keep, stop as soon as it is done.
            forward();
            const float first_sq = miss2();
            if (!(first_sq > tol2)) return;
            float prev_error = lSqrt(first_sq);
            for (int it = 0; it < s.max_iterations; ++it) {
                backward();
                forward();
                const float miss_sq = miss2();
                iterations += 1.0f;
                if (!(miss_sq > tol2)) break;
                const float e = lSqrt(miss_sq);
                const float gain = prev_error - e;
                prev_error = e;
                const float left = float(s.max_iterations - it - 1);
                if (gain >= 0.0f && (gain < min_progress || gain * left < e - s.tolerance_m)) break;
            }
            (void)lanes;
            return;
        }
        V2<F> keep[kMaxLegBones + 1];
        V2<F> keep_dir[kMaxLegBones];
        for (int k = 0; k <= m; ++k) keep[k] = pt[k];
        for (int k = 0; k < m; ++k) keep_dir[k] = dir[k];
        forward();
        const F first_sq = miss2();
        for (int k = 0; k <= m; ++k) pt[k] = sel(lanes, pt[k], keep[k]);
        for (int k = 0; k < m; ++k) dir[k] = sel(lanes, dir[k], keep_dir[k]);
        error = sel(lanes, lSqrt(first_sq), error);
        M active = mAnd(lanes, first_sq > tol2);
        for (int it = 0; it < s.max_iterations && anyOf(active); ++it) {
            for (int k = 0; k <= m; ++k) keep[k] = pt[k];
            for (int k = 0; k < m; ++k) keep_dir[k] = dir[k];
            backward();
            forward();
            const F e_sq = miss2();
            const F e = lSqrt(e_sq);
            for (int k = 0; k <= m; ++k) pt[k] = sel(active, pt[k], keep[k]);
            for (int k = 0; k < m; ++k) dir[k] = sel(active, dir[k], keep_dir[k]);
            iterations = iterations + sel(active, one, zero);
            const F gain = error - e;
            error = sel(active, e, error);
            const F left = splat<F>(float(s.max_iterations - it - 1));
            const M stalled = mAnd(gain >= zero, mOr(gain < min_progress, gain * left < e - tol));
            active = mAnd(active, mAnd(e_sq > tol2, mNot(stalled)));
        }
    };
    run(all);

    // ---- 4. Ball hips: cone and twist, by turning the plane about the hip–target line ----
    M bad = maskFalse(M{});
    if (ball && (has_cone || p.twist_limited)) {
        const V3<F> axis_ls = ld(p.plane_axis_ls);
        const F lo_c = ld(p.twist_lo_c), lo_s = ld(p.twist_lo_s);
        const F hi_c = ld(p.twist_hi_c), hi_s = ld(p.twist_hi_s);
        // The hip's local rotation for the current plane, sign-normalised (w >= 0).
        const auto hipNow = [&]() {
            const V3<F> d0 = e1 * dir[0].x + e2 * dir[0].y;
            Q4<F> q = hipLocal(rotateInv(root, d0), rotateInv(root, nrm), axis_ls);
            const F sg = sel(q.w < zero, -one, one);
            return Q4<F>{q.w * sg, q.x * sg, q.y * sg, q.z * sg};
        };
        // Lanes leave the rounds once their hip is inside its limits (so that a lane's
        // answer never depends on its neighbours).
        M open = all;
        // Lanes whose plane or coxa changed since their twist last passed the strict test
        // (slack 0): only those need the final check, which for the others would repeat
        // the same computation with a looser bound.
        M twist_unsure = maskFalse(M{});
        for (int round = 0;; ++round) {
            if (p.twist_limited) {
                const Q4<F> qa = hipNow();
                const auto in_lo = lo_c * qa.y - lo_s * qa.w >= zero;
                const auto in_hi = qa.w * hi_s - qa.y * hi_c >= zero;
                const M need = mAnd(open, mNot(mAnd(in_lo, in_hi)));
                twist_unsure = mOr(mAnd(twist_unsure, mNot(open)), need);
                if (anyOf(need)) {
                    const V3<F> h_rs = rotateInv(root, e1);
                    const Q4<F> qb = mul(Q4<F>{zero, h_rs.x, h_rs.y, h_rs.z}, qa);
                    const F lc = sel(in_hi, lo_c, hi_c), ls = sel(in_hi, lo_s, hi_s);
                    const F a = qa.y * lc - qa.w * ls, b = qb.y * lc - qb.w * ls;
                    V2<F> cs = normalizeOr(V2<F>{b, -a}, V2<F>{one, zero});
                    cs = sel(cs.x < zero, V2<F>{-cs.x, -cs.y}, cs);
                    const F cpsi = cs.x * cs.x - cs.y * cs.y;
                    const F spsi = splat<F>(2.0f) * cs.x * cs.y;
                    const V3<F> e2n = e2 * cpsi + nrm * spsi;
                    const V3<F> nn = nrm * cpsi - e2 * spsi;
                    e2 = sel(need, e2n, e2);
                    nrm = sel(need, nn, nrm);
                }
            }
            if (!has_cone) break;
            const V3<F> d0 = e1 * dir[0].x + e2 * dir[0].y;
            M out;
            if (p.cone == 1)
                out = dot(d0, ca) < ld(p.cone_cos_h) - splat<F>(1e-6f);
            else
                out = mNot(inEllipticalCone(d0, ca, cr, cb, inv_ha * splat<F>(1.0f - 1e-4f),
                                            inv_hb * splat<F>(1.0f - 1e-4f)));
            bad = mAnd(open, out);
            open = bad;
            if (!anyOf(bad) || round == 3) break;
            // Re-solve those lanes with the coxa held in the cone's arc in this plane.
            if (!wide_ellipse) base = coneArc(e2, bad);
            run(bad);
            twist_unsure = mOr(twist_unsure, bad);
        }
        if (p.twist_limited && anyOf(twist_unsure)) {
            // The turn is exact up to rounding; a degenerate one (hip on the target line)
            // is left to the general path.
            const Q4<F> q = hipNow();
            const F slack = splat<F>(2e-4f);
            const auto in_lo = lo_c * q.y - lo_s * q.w >= -slack;
            const auto in_hi = q.w * hi_s - q.y * hi_c >= -slack;
            bad = mOr(bad, mNot(mAnd(in_lo, in_hi)));
        }
    }

    // ---- 5. Back to 3D ----
    for (int k = 1; k <= m; ++k) io.joints[j0 + k] = origin + e1 * pt[k].x + e2 * pt[k].y;
    const V3<F> off = io.joints[j0 + m] - io.target;
    io.error = lSqrt(dot(off, off));
    io.iterations = iterations;
    io.normal_rs = rotateInv(root, nrm);
    const V3<F> reach_v = io.target - origin;
    const F dist = lSqrt(dot(reach_v, reach_v));
    // Beyond reach, or (hinge hips) off every plane the hip can turn to.
    M beyond = mOr(dist > ld(p.reach_m) - tol, no_exact);
    if (!ball) beyond = mOr(beyond, lAbs(dot(reach_v, nrm)) > tol);
    io.status = sel(io.error <= tol, zero, sel(beyond, one, splat<F>(2.0f)));
    io.fallback = bad;
}

/// v / |v|, or `fallback` where |v|² is not above 1e-18 or not finite (the one-leg
/// frames' rule, chain_internal.h's normalizeOr).
template <class F>
inline V3<F> normalizeFramesOr(const V3<F>& v, const V3<F>& fallback) {
    const F l2 = dot(v, v);
    const auto ok = mAnd(l2 > splat<F>(1e-18f), l2 < splat<F>(3.0e38f));
    const F inv = splat<F>(1.0f) / lSqrt(sel(ok, l2, splat<F>(1.0f)));
    return sel(ok, v * inv, fallback);
}

/// A unit vector normal to the unit `d`: d crossed with the world axis least aligned with
/// it (core's anyPerpendicular).
template <class F>
inline V3<F> anyPerpendicularLanes(const V3<F>& d) {
    const F one = splat<F>(1.0f), zero = splat<F>(0.0f), lim = splat<F>(0.57735f);
    const auto use_x = lAbs(d.x) < lim, use_y = lAbs(d.y) < lim;
    const V3<F> a = sel(use_x, V3<F>{one, zero, zero},
                        sel(use_y, V3<F>{zero, one, zero}, V3<F>{zero, zero, one}));
    const V3<F> c = cross(d, a);
    return c * (one / lSqrt(dot(c, c)));
}

inline Q4<float> ld(const quat& q) { return {q.w, q.x, q.y, q.z}; }
inline Q4<F8> ld(const Q4<F8>& q) { return q; }

/// The frames of `n` bones of one or eight planar legs (legFrames): the hip's frame from the
/// coxa and the bend plane's normal, each knee's as the shortest rotation about its hinge
/// from its rest direction to its bone. `p` is LegPlanarParams or a LegBlock.
template <class F, class P>
void planarFramesLanes(const P& p, int n, const Q4<F>& root, const V3<F>& normal_rs, const V3<F>* j,
                       Q4<F>* frames) {
    const F one = splat<F>(1.0f), zero = splat<F>(0.0f);
    const V3<F> d0 = normalizeFramesOr(j[1] - j[0], rotate(root, ld(p.rest_dir_ps[0])));
    const V3<F> nrm = rotate(root, normal_rs);
    // The coxa may sit off the plane (yaw hips): both pairs orthogonalised alike.
    const V3<F> no = normalizeFramesOr(nrm - d0 * dot(d0, nrm), anyPerpendicularLanes(d0));
    const Q4<F> q = hipLocal(rotateInv(root, d0), rotateInv(root, no), ld(p.plane_axis_o_ls));
    frames[0] = normalize(mul(root, q));
    // Each knee: its bone's direction in the parent frame, made normal to the hinge axis and
    // normalised once (its length does not matter before that), and the shortest arc from
    // the rest direction left unnormalised: the frame is normalised once, at the end.
    for (int i = 1; i < n; ++i) {
        const Q4<F>& parent = frames[i - 1];
        const V3<F> rest_dir = ld(p.rest_dir_ps[i]);
        const V3<F> axis = ld(p.hinge_axis_ps[i]);
        const V3<F> bone = j[i + 1] - j[i];
        const V3<F> dir_ps =
            sel(dot(bone, bone) > splat<F>(1e-18f), rotateInv(parent, bone), rest_dir);
        const V3<F> in_plane = normalizeFramesOr(dir_ps - axis * dot(dir_ps, axis), rest_dir);
        const F c = dot(rest_dir, in_plane);
        const V3<F> x = cross(rest_dir, in_plane);
        const Q4<F> arc = sel(c <= splat<F>(-1.0f + 1e-6f), Q4<F>{zero, axis.x, axis.y, axis.z},
                              Q4<F>{one + c, x.x, x.y, x.z});
        frames[i] = normalize(mul(parent, mul(arc, ld(p.rest_local[i]))));
    }
}

/// solvePlanarLanes with the bone counts of real legs (2 to 5 planar bones) unrolled, and
/// the hip kind known at compile time (the other kinds' set-up is not compiled in).
template <class F, LegShape kShape, class P>
inline void solvePlanarShape(const P& p, const FabrikSettings& s, LegLanes<F>& io) {
    switch (p.planar_bones) {
        case 2: return solvePlanarLanes<F, 2, kShape>(p, s, io);
        case 3: return solvePlanarLanes<F, 3, kShape>(p, s, io);
        case 4: return solvePlanarLanes<F, 4, kShape>(p, s, io);
        case 5: return solvePlanarLanes<F, 5, kShape>(p, s, io);
        default: return solvePlanarLanes<F, 0, kShape>(p, s, io);
    }
}
template <class F, class P>
inline void solvePlanar(const P& p, LegShape shape, const FabrikSettings& s, LegLanes<F>& io) {
    switch (shape) {
        case LegShape::kBallHip: return solvePlanarShape<F, LegShape::kBallHip>(p, s, io);
        case LegShape::kYawHip: return solvePlanarShape<F, LegShape::kYawHip>(p, s, io);
        default: return solvePlanarShape<F, LegShape::kPitchHip>(p, s, io);
    }
}

}  // namespace tarsus::ik::detail
