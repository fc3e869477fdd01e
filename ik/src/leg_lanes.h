#pragma once
// Lane types for the leg solve: the same code runs on `float` (one leg) and on `F8`
// (eight legs in one GCC/Clang vector-extension value, which the compiler maps to SSE or
// AVX registers). Per-lane decisions are selects, never branches; masks are `bool` for
// one lane and `M8` (all bits set = true) for eight.

#include <cmath>
#include <cstdint>
#include <cstring>

namespace tarsus::ik::detail {

typedef float F8 __attribute__((vector_size(32)));
typedef int32_t M8 __attribute__((vector_size(32)));

template <class F>
using MaskOf = decltype(F{} < F{});

template <class F>
inline F splat(float x);
template <>
inline float splat<float>(float x) {
    return x;
}
template <>
inline F8 splat<F8>(float x) {
    return F8{x, x, x, x, x, x, x, x};
}

inline float sel(bool m, float a, float b) { return m ? a : b; }
inline F8 sel(M8 m, F8 a, F8 b) { return (F8)(((M8)a & m) | ((M8)b & ~m)); }
inline bool mAnd(bool a, bool b) { return a && b; }
inline M8 mAnd(M8 a, M8 b) { return a & b; }
inline bool mOr(bool a, bool b) { return a || b; }
inline M8 mOr(M8 a, M8 b) { return a | b; }
inline bool mNot(bool a) { return !a; }
inline M8 mNot(M8 a) { return ~a; }
inline bool anyOf(bool m) { return m; }
inline bool anyOf(M8 m) {
    int32_t r = 0;
    for (int i = 0; i < 8; ++i) r |= m[i];
    return r != 0;
}
inline bool maskFalse(bool) { return false; }
inline M8 maskFalse(M8) { return M8{0, 0, 0, 0, 0, 0, 0, 0}; }

inline float lSqrt(float x) { return __builtin_sqrtf(x); }
inline F8 lSqrt(F8 x) {
    F8 r;
    for (int i = 0; i < 8; ++i) r[i] = __builtin_sqrtf(x[i]);
    return r;
}
inline float lMax(float a, float b) { return a > b ? a : b; }
inline F8 lMax(F8 a, F8 b) { return sel(a > b, a, b); }
inline float lMin(float a, float b) { return a < b ? a : b; }
inline F8 lMin(F8 a, F8 b) { return sel(a < b, a, b); }
inline float lAbs(float a) { return std::fabs(a); }
inline F8 lAbs(F8 a) { return sel(a < splat<F8>(0.0f), -a, a); }
template <class F>
inline F lClamp(F x, F lo, F hi) {
    return lMin(lMax(x, lo), hi);
}

template <class F>
struct V2 {
    F x, y;
};
template <class F>
struct V3 {
    F x, y, z;
};
template <class F>
struct Q4 {
    F w, x, y, z;
};

template <class F>
inline V2<F> operator+(const V2<F>& a, const V2<F>& b) {
    return {a.x + b.x, a.y + b.y};
}
template <class F>
inline V2<F> operator-(const V2<F>& a, const V2<F>& b) {
    return {a.x - b.x, a.y - b.y};
}
template <class F>
inline V2<F> operator*(const V2<F>& a, F s) {
    return {a.x * s, a.y * s};
}
template <class F>
inline F dot(const V2<F>& a, const V2<F>& b) {
    return a.x * b.x + a.y * b.y;
}
template <class F>
inline F cross(const V2<F>& a, const V2<F>& b) {
    return a.x * b.y - a.y * b.x;
}
template <class F, class M>
inline V2<F> sel(M m, const V2<F>& a, const V2<F>& b) {
    return {sel(m, a.x, b.x), sel(m, a.y, b.y)};
}

template <class F>
inline V3<F> operator+(const V3<F>& a, const V3<F>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class F>
inline V3<F> operator-(const V3<F>& a, const V3<F>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class F>
inline V3<F> operator-(const V3<F>& a) {
    return {-a.x, -a.y, -a.z};
}
template <class F>
inline V3<F> operator*(const V3<F>& a, F s) {
    return {a.x * s, a.y * s, a.z * s};
}
template <class F>
inline F dot(const V3<F>& a, const V3<F>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class F>
inline V3<F> cross(const V3<F>& a, const V3<F>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class F, class M>
inline V3<F> sel(M m, const V3<F>& a, const V3<F>& b) {
    return {sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)};
}
template <class F, class M>
inline Q4<F> sel(M m, const Q4<F>& a, const Q4<F>& b) {
    return {sel(m, a.w, b.w), sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)};
}

/// v / |v|, or `fallback` where |v| is tiny.
template <class F>
inline V3<F> normalizeOr(const V3<F>& v, const V3<F>& fallback) {
    const F l2 = dot(v, v);
    const auto ok = l2 > splat<F>(1e-24f);
    const F inv = splat<F>(1.0f) / lSqrt(sel(ok, l2, splat<F>(1.0f)));
    return sel(ok, v * inv, fallback);
}
/// (The square root is taken of l2 as it is: a lane whose l2 is tiny or NaN gets an
/// infinite or NaN quotient, which the select replaces, so no select waits before it.)
template <class F>
inline V2<F> normalizeOr(const V2<F>& v, const V2<F>& fallback) {
    const F l2 = dot(v, v);
    const auto ok = l2 > splat<F>(1e-24f);
    const F inv = splat<F>(1.0f) / lSqrt(l2);
    return sel(ok, v * inv, fallback);
}

template <class F>
inline Q4<F> mul(const Q4<F>& a, const Q4<F>& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
/// q v q*, for a unit q.
template <class F>
inline V3<F> rotate(const Q4<F>& q, const V3<F>& v) {
    const V3<F> u{q.x, q.y, q.z};
    const V3<F> t = cross(u, v) * splat<F>(2.0f);
    return v + t * q.w + cross(u, t);
}
/// q* v q, for a unit q.
template <class F>
inline V3<F> rotateInv(const Q4<F>& q, const V3<F>& v) {
    return rotate(Q4<F>{q.w, -q.x, -q.y, -q.z}, v);
}
template <class F>
inline Q4<F> normalize(const Q4<F>& q) {
    const F inv = splat<F>(1.0f) / lSqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    return {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
}

/// atan2 by Abramowitz & Stegun 4.4.49 (|error| <= 1e-5 rad); (0, 0) gives 0.
template <class F>
inline F fastAtan2(F y, F x) {
    const F ax = lAbs(x), ay = lAbs(y);
    const F hi = lMax(ax, ay), lo = lMin(ax, ay);
    const F t = lo / lMax(hi, splat<F>(1e-30f)), t2 = t * t;
    F a = t * (splat<F>(0.9998660f) +
               t2 * (splat<F>(-0.3302995f) +
                     t2 * (splat<F>(0.1801410f) +
                           t2 * (splat<F>(-0.0851330f) + t2 * splat<F>(0.0208351f)))));
    a = sel(ay > ax, splat<F>(1.57079632679f) - a, a);
    a = sel(x < splat<F>(0.0f), splat<F>(3.14159265359f) - a, a);
    return sel(y < splat<F>(0.0f), -a, a);
}

inline F8 load8(const float* p) {
    F8 r;
    std::memcpy(&r, p, sizeof(r));
    return r;
}

}  // namespace tarsus::ik::detail
