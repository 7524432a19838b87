//! \file PairLanes.h
//! \brief The pair pass's per-pair arithmetic on eight pairs at once, with AVX-512 or AVX2 (PairPass.cc).
/*! The pair pass needs r and 1/r for every pair. Where the target has AVX-512 or AVX2 with FMA
    (VDWDROP_PAIR_LANES), 1/r comes from the hardware's approximate reciprocal square root and
    Newton steps, and r = r^2 (1/r): multiply-adds in place of a square root and a division, which
    are the pass's bottleneck otherwise (bench/README.md); the heat term's 1/(r^2 + eps h^2)
    likewise comes from the approximate reciprocal and Newton steps. With AVX-512 both are within
    2 ulp of the correctly rounded values; with AVX2 the estimate and its first Newton step are
    taken in single precision, eight lanes in one register, and one step in double, to relative
    errors below 3e-13 and 1e-13 (tests/cpp/test_kernel.cc). So the pass's results differ from the
    portable loops' at round-off only; each pair's values are a function of the pair alone, so they
    do not depend on the thread count.

    Eight lanes are one __m512d with AVX-512 and two __m256d with AVX2; the arithmetic below is
    written once over the small set of lane operations each instruction set defines. Elsewhere, or
    when built with VDWDROP_PAIR_LANES=OFF (CMake), the portable loops run. */
#pragma once

#include "vdwdrop/Kernel.h"

#if !defined(VDWDROP_PORTABLE_PAIRS) && defined(__AVX512F__) && defined(__AVX512VL__)
#define VDWDROP_PAIR_LANES 1
#define VDWDROP_LANES_AVX512 1
#elif !defined(VDWDROP_PORTABLE_PAIRS) && defined(__AVX2__) && defined(__FMA__)
#define VDWDROP_PAIR_LANES 1
#define VDWDROP_LANES_AVX2 1
#endif

#ifdef VDWDROP_PAIR_LANES
#include <immintrin.h>

#include <cstdint>

namespace vdwdrop::lanes {

#ifdef VDWDROP_LANES_AVX512
inline constexpr const char* kInstructionSet = "AVX-512";
using V = __m512d;     //!< eight doubles
using Mask = __mmask8; //!< one bit per lane
using Index8 = __m256i; //!< eight 32-bit particle indices

inline V splat(Real a) noexcept { return _mm512_set1_pd(a); }
inline V zero() noexcept { return _mm512_setzero_pd(); }
inline V load(const Real* p) noexcept { return _mm512_loadu_pd(p); }
inline void store(Real* p, V a) noexcept { _mm512_storeu_pd(p, a); }
inline void store_aligned(Real* p, V a) noexcept { _mm512_store_pd(p, a); }
inline V add(V a, V b) noexcept { return _mm512_add_pd(a, b); }
inline V sub(V a, V b) noexcept { return _mm512_sub_pd(a, b); }
inline V mul(V a, V b) noexcept { return _mm512_mul_pd(a, b); }
inline V fmadd(V a, V b, V c) noexcept { return _mm512_fmadd_pd(a, b, c); }   //!< a b + c
inline V fmsub(V a, V b, V c) noexcept { return _mm512_fmsub_pd(a, b, c); }   //!< a b - c
inline V fnmadd(V a, V b, V c) noexcept { return _mm512_fnmadd_pd(a, b, c); } //!< -a b + c
inline V fnmsub(V a, V b, V c) noexcept { return _mm512_fnmsub_pd(a, b, c); } //!< -a b - c
inline V negate(V a) noexcept { return _mm512_xor_pd(a, splat(-0.0)); }
inline V sqrt(V a) noexcept { return _mm512_sqrt_pd(a); }
inline Mask less(V a, V b) noexcept { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
inline Mask greater(V a, V b) noexcept { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
//! where m: if_set, else if_clear.
inline V blend(Mask m, V if_clear, V if_set) noexcept { return _mm512_mask_blend_pd(m, if_clear, if_set); }
//! where m: a, else 0.
inline V keep(Mask m, V a) noexcept { return _mm512_maskz_mov_pd(m, a); }
//! where m: a b + c, else c.
inline V fmadd_where(Mask m, V a, V b, V c) noexcept { return _mm512_mask3_fmadd_pd(a, b, c, m); }
inline Real reduce_add(V a) noexcept { return _mm512_reduce_add_pd(a); }

inline Index8 load_index(const std::int32_t* p) noexcept { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
inline Index8 doubled(Index8 j) noexcept { return _mm256_slli_epi32(j, 1); }
//! base[j] in every lane.
inline V gather(Index8 j, const Real* base) noexcept { return _mm512_mask_i32gather_pd(zero(), Mask(0xFF), j, base, 8); }

//! Eight neighbours j (one slot of a short-list chunk): base[j], and the pairs (xy[2j], xy[2j + 1]).
struct Neighbours {
    Index8 j, j2;
};
inline Neighbours neighbours(const std::int32_t* j_of) noexcept
{
    const Index8 j = load_index(j_of);
    return {j, doubled(j)};
}
inline V gather(const Neighbours& n, const Real* base) noexcept { return gather(n.j, base); }
inline void gather_xy(const Neighbours& n, const Real* xy, V& x, V& y) noexcept
{
    x = gather(n.j2, xy);
    y = gather(n.j2, xy + 1);
}
//! base[j] where live, else src.
inline V gather_where(V src, Mask live, Index8 j, const Real* base) noexcept
{
    return _mm512_mask_i32gather_pd(src, live, j, base, 8);
}
//! The first `live` of eight indices at p (1 <= live; the rest read as 0) and their lanes.
inline Mask first_lanes(Index live) noexcept { return live >= 8 ? Mask(0xFF) : Mask((1u << live) - 1); }
inline Index8 load_index_where(Mask live, const std::int32_t* p) noexcept { return _mm256_maskz_loadu_epi32(live, p); }

//! 1/sqrt(s) for s > 0, 0 for s = 0: y0 = rsqrt14(s) (relative error < 2^-14), one Newton step
//! y <- y (3/2 - s y^2 / 2) (error < 6e-9), and a last step y <- y + y (1/2 - s y^2 / 2) that adds
//! its small correction with one rounding.
inline V inverse_sqrt(V s) noexcept
{
    const V half_s = mul(splat(0.5), s);
    V y = _mm512_rsqrt14_pd(s);
    y = mul(y, fnmadd(mul(half_s, y), y, splat(1.5)));
    y = fmadd(y, fnmadd(mul(half_s, y), y, splat(0.5)), y);
    return keep(greater(s, zero()), y);
}

//! 1/d for d > 0: y0 = rcp14(d) (relative error < 2^-14) and two Newton steps y <- y + y (1 - d y),
//! each adding its correction with one rounding.
inline V reciprocal(V d) noexcept
{
    V y = _mm512_rcp14_pd(d);
    y = fmadd(y, fnmadd(d, y, splat(1)), y);
    return fmadd(y, fnmadd(d, y, splat(1)), y);
}
#endif // VDWDROP_LANES_AVX512

#ifdef VDWDROP_LANES_AVX2
inline constexpr const char* kInstructionSet = "AVX2";
//! Eight doubles as two halves of four.
struct V {
    __m256d lo, hi;
};
//! One all-ones or all-zeros double per lane.
struct Mask {
    __m256d lo, hi;
};

inline V splat(Real a) noexcept { return {_mm256_set1_pd(a), _mm256_set1_pd(a)}; }
inline V zero() noexcept { return {_mm256_setzero_pd(), _mm256_setzero_pd()}; }
inline V load(const Real* p) noexcept { return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)}; }
inline void store(Real* p, V a) noexcept
{
    _mm256_storeu_pd(p, a.lo);
    _mm256_storeu_pd(p + 4, a.hi);
}
inline void store_aligned(Real* p, V a) noexcept
{
    _mm256_store_pd(p, a.lo);
    _mm256_store_pd(p + 4, a.hi);
}
inline V add(V a, V b) noexcept { return {_mm256_add_pd(a.lo, b.lo), _mm256_add_pd(a.hi, b.hi)}; }
inline V sub(V a, V b) noexcept { return {_mm256_sub_pd(a.lo, b.lo), _mm256_sub_pd(a.hi, b.hi)}; }
inline V mul(V a, V b) noexcept { return {_mm256_mul_pd(a.lo, b.lo), _mm256_mul_pd(a.hi, b.hi)}; }
inline V fmadd(V a, V b, V c) noexcept { return {_mm256_fmadd_pd(a.lo, b.lo, c.lo), _mm256_fmadd_pd(a.hi, b.hi, c.hi)}; }
inline V fmsub(V a, V b, V c) noexcept { return {_mm256_fmsub_pd(a.lo, b.lo, c.lo), _mm256_fmsub_pd(a.hi, b.hi, c.hi)}; }
inline V fnmadd(V a, V b, V c) noexcept { return {_mm256_fnmadd_pd(a.lo, b.lo, c.lo), _mm256_fnmadd_pd(a.hi, b.hi, c.hi)}; }
inline V fnmsub(V a, V b, V c) noexcept { return {_mm256_fnmsub_pd(a.lo, b.lo, c.lo), _mm256_fnmsub_pd(a.hi, b.hi, c.hi)}; }
inline V negate(V a) noexcept
{
    const __m256d s = _mm256_set1_pd(-0.0);
    return {_mm256_xor_pd(a.lo, s), _mm256_xor_pd(a.hi, s)};
}
inline V sqrt(V a) noexcept { return {_mm256_sqrt_pd(a.lo), _mm256_sqrt_pd(a.hi)}; }
inline Mask less(V a, V b) noexcept { return {_mm256_cmp_pd(a.lo, b.lo, _CMP_LT_OQ), _mm256_cmp_pd(a.hi, b.hi, _CMP_LT_OQ)}; }
inline V blend(Mask m, V if_clear, V if_set) noexcept
{
    return {_mm256_blendv_pd(if_clear.lo, if_set.lo, m.lo), _mm256_blendv_pd(if_clear.hi, if_set.hi, m.hi)};
}
inline V keep(Mask m, V a) noexcept { return {_mm256_and_pd(m.lo, a.lo), _mm256_and_pd(m.hi, a.hi)}; }
inline V fmadd_where(Mask m, V a, V b, V c) noexcept { return blend(m, c, fmadd(a, b, c)); }
//! The lanes' sum in a fixed tree: (0 + 4) + (2 + 6) + ((1 + 5) + (3 + 7)).
inline Real reduce_add(V a) noexcept
{
    const __m256d s = _mm256_add_pd(a.lo, a.hi);
    const __m128d t = _mm_add_pd(_mm256_castpd256_pd128(s), _mm256_extractf128_pd(s, 1));
    return _mm_cvtsd_f64(_mm_add_sd(t, _mm_unpackhi_pd(t, t)));
}

//! The eight lanes in single precision, in one register, and back.
inline __m256 to_single(V a) noexcept
{
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(a.lo)), _mm256_cvtpd_ps(a.hi), 1);
}
inline V to_double(__m256 a) noexcept { return {_mm256_cvtps_pd(_mm256_castps256_ps128(a)), _mm256_cvtps_pd(_mm256_extractf128_ps(a, 1))}; }

//! Eight neighbours j, read with plain loads rather than AVX2's gathers (several micro-operations
//! per element): base[j] is four scalar loads per half, and a pair (xy[2j], xy[2j + 1]) one 16-byte
//! load, transposed in registers.
struct Neighbours {
    const std::int32_t* j;
};
inline Neighbours neighbours(const std::int32_t* j_of) noexcept { return {j_of}; }
//! base[Stride j] in every lane (an entry of a per-particle record of Stride doubles).
template <int Stride> inline V gather_strided(const Neighbours& n, const Real* base) noexcept
{
    const std::int32_t* j = n.j;
    return {_mm256_set_pd(base[Stride * j[3]], base[Stride * j[2]], base[Stride * j[1]], base[Stride * j[0]]),
            _mm256_set_pd(base[Stride * j[7]], base[Stride * j[6]], base[Stride * j[5]], base[Stride * j[4]])};
}
inline V gather(const Neighbours& n, const Real* base) noexcept { return gather_strided<1>(n, base); }
//! (x, y) of four neighbours: rows (x0 y0 | x2 y2) and (x1 y1 | x3 y3), unpacked to (x0 x1 | x2 x3)
//! and (y0 y1 | y2 y3).
inline void gather_xy4(const std::int32_t* j, const Real* xy, __m256d& x, __m256d& y) noexcept
{
    const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(xy + 2 * j[0])), _mm_loadu_pd(xy + 2 * j[2]), 1);
    const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(xy + 2 * j[1])), _mm_loadu_pd(xy + 2 * j[3]), 1);
    x = _mm256_unpacklo_pd(a, b);
    y = _mm256_unpackhi_pd(a, b);
}
inline void gather_xy(const Neighbours& n, const Real* xy, V& x, V& y) noexcept
{
    gather_xy4(n.j, xy, x.lo, y.lo);
    gather_xy4(n.j + 4, xy, x.hi, y.hi);
}

//! The eight doubles of a per-particle record rec[8 j, ..., 8 j + 7] of eight neighbours j, one
//! field per V: each half of four records (two 32-byte loads each) transposed in registers.
inline void gather_records(const Neighbours& n, const Real* rec, V (&field)[8]) noexcept
{
    const auto transpose4 = [](const Real* r0, const Real* r1, const Real* r2, const Real* r3, __m256d* out) {
        const __m256d a0 = _mm256_loadu_pd(r0), a1 = _mm256_loadu_pd(r1), a2 = _mm256_loadu_pd(r2), a3 = _mm256_loadu_pd(r3);
        const __m256d t0 = _mm256_unpacklo_pd(a0, a1), t1 = _mm256_unpackhi_pd(a0, a1); // (f0 f0 | f2 f2), (f1 f1 | f3 f3)
        const __m256d t2 = _mm256_unpacklo_pd(a2, a3), t3 = _mm256_unpackhi_pd(a2, a3);
        out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
        out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
        out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
        out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
    };
    const std::int32_t* j = n.j;
    for (int half = 0; half < 2; ++half) {
        const Real* r[4];
        for (int k = 0; k < 4; ++k) r[k] = rec + 8 * static_cast<std::ptrdiff_t>(j[4 * half + k]);
        __m256d lo[4], hi[4];
        transpose4(r[0], r[1], r[2], r[3], lo);
        transpose4(r[0] + 4, r[1] + 4, r[2] + 4, r[3] + 4, hi);
        for (int f = 0; f < 4; ++f) {
            (half == 0 ? field[f].lo : field[f].hi) = lo[f];
            (half == 0 ? field[4 + f].lo : field[4 + f].hi) = hi[f];
        }
    }
}

//! The lanes k < live (a tail: 1 <= live < 8) as 32-bit masks.
inline __m256i first_lanes_32(Index live) noexcept
{
    return _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(live)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}
//! 1/sqrt(s) to a relative error below 3e-13 (tests/cpp/test_kernel.cc): rsqrt of max(s, FLT_MIN)
//! in single precision (relative error e0 < 1.5 2^-12) and one Newton step y <- y (3/2 - s y^2 / 2)
//! there, eight lanes in one register (e1 ~ 1.5 e0^2 plus rounding, < 4.5e-7), then one step
//! y <- y + y (1/2 - s y^2 / 2) in double (1.5 e1^2). Below FLT_MIN (coincident particles,
//! padding slots with x_ij = 0) the result is finite, so a gradient factor times x_ij = 0 is
//! exactly 0. (Above FLT_MAX it is NaN: no pair of the lists is that far apart.)
inline V inverse_sqrt(V s) noexcept
{
    const __m256 sf = _mm256_max_ps(to_single(s), _mm256_set1_ps(1.17549435e-38f));
    const __m256 yf = _mm256_rsqrt_ps(sf);
    const __m256 half_sf = _mm256_mul_ps(_mm256_set1_ps(0.5f), sf);
    const V y = to_double(_mm256_mul_ps(yf, _mm256_fnmadd_ps(_mm256_mul_ps(half_sf, yf), yf, _mm256_set1_ps(1.5f))));
    return fmadd(y, fnmadd(mul(mul(splat(0.5), s), y), y, splat(0.5)), y);
}

//! 1/d for d in [FLT_MIN, FLT_MAX] to a relative error below 1e-13: rcp in single precision
//! (relative error < 1.5 2^-12) and one Newton step y <- y + y (1 - d y) there, then one in double.
inline V reciprocal(V d) noexcept
{
    const __m256 df = to_single(d);
    const __m256 e = _mm256_rcp_ps(df);
    const V y = to_double(_mm256_fmadd_ps(e, _mm256_fnmadd_ps(df, e, _mm256_set1_ps(1.f)), e));
    return fmadd(y, fnmadd(d, y, splat(1)), y);
}
#endif // VDWDROP_LANES_AVX2

//! Eight slots p, ..., p + 7 of a long-list row of `count` slots: the live lanes (a masked tail),
//! their neighbours and x_ij. Dead lanes have x_ij exactly zero, so they add exact zeros to a sum
//! of x_ij f(r); `tail` (eight indices) holds a tail's neighbours where a backend needs it.
#ifdef VDWDROP_LANES_AVX512
struct RowSlots {
    Mask live;
    Index8 j;
    V dx, dy;
};
inline RowSlots row_slots(const Real* x, const std::int32_t* j_of, Index p, Index count, V xi, V yi, std::int32_t*) noexcept
{
    // Dead lanes read particle i itself.
    const Mask live = first_lanes(count - p);
    const Index8 j = load_index_where(live, j_of + p);
    const Index8 j2 = doubled(j);
    return {live, j, sub(xi, gather_where(xi, live, j2, x)), sub(yi, gather_where(yi, live, j2, x + 1))};
}
//! m_j in the live lanes, 0 in the dead.
inline V row_masses(const RowSlots& s, const Real* m) noexcept { return gather_where(splat(0), s.live, s.j, m); }
#else
struct RowSlots {
    Mask live;
    Neighbours j;
    V dx, dy;
};
inline RowSlots row_slots(const Real* x, const std::int32_t* j_of, Index p, Index count, V xi, V yi, std::int32_t* tail) noexcept
{
    V xj, yj;
    if (count - p >= 8) { // all but a row's last eight slots: no masks
        const Neighbours n = neighbours(j_of + p);
        gather_xy(n, x, xj, yj);
        const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        return {{all, all}, n, sub(xi, xj), sub(yi, yj)};
    }
    // Dead lanes read the row's first neighbour, their x_ij set to zero.
    const Index live_count = count - p;
    for (Index k = 0; k < 8; ++k) tail[k] = j_of[p + (k < live_count ? k : 0)];
    const __m256i live32 = first_lanes_32(live_count);
    const Mask live{_mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(live32))),
                    _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_extracti128_si256(live32, 1)))};
    const Neighbours n = neighbours(tail);
    gather_xy(n, x, xj, yj);
    return {live, n, keep(live, sub(xi, xj)), keep(live, sub(yi, yj))};
}
//! m_j in the live lanes (a dead lane's m_j multiplies a zero x_ij).
inline V row_masses(const RowSlots& s, const Real* m) noexcept { return keep(s.live, gather(s.j, m)); }
#endif

//! The kernel shapes f(R) and f'(R) of KernelShape<K> (Kernel.h), zero for R >= 2, and f'(R)/r
//! from r^2 and 1/r (R = r/h, ih = 1/h): the gradient's factor, grad_i W_ij = x_ij f'(R)/r (times
//! the normalisation over h).
template <KernelType K> struct Shape;

//! f'(R)/r through R = r^2 (1/r) / h, for the shapes that need R itself.
template <class S> inline V df_over_r_through_R(V r2, V inv_r, Real ih) noexcept
{
    return mul(S::df(mul(mul(r2, inv_r), splat(ih))), inv_r);
}

//! inner for t = R^2 < 1, outer for 1 <= t < 4, 0 beyond.
inline V select_by_square(V t, V inner, V outer) noexcept
{
    return keep(less(t, splat(4)), blend(less(t, splat(1)), outer, inner));
}

template <> struct Shape<KernelType::Hyperbolic> {
    static V f(V R) noexcept
    {
        const V s = sub(splat(2), R);
        const V inner = fmadd(fmsub(R, R, splat(6)), R, splat(6)); // (R^2 - 6) R + 6
        const V outer = mul(mul(s, s), s);                          // (2 - R)^3
        return select(R, inner, outer);
    }
    static V df(V R) noexcept
    {
        const V s = sub(splat(2), R);
        const V inner = fmsub(mul(splat(3), R), R, splat(6)); // 3R^2 - 6
        const V outer = mul(mul(splat(-3), s), s);           // -3 (2 - R)^2
        return select(R, inner, outer);
    }
    //! f'(R)/r without R: with t = R^2, (3t - 6)/r for R < 1 and -3 (2 - R)^2 / r = -(12 + 3t)/r + 12/h
    //! for 1 <= R < 2 (R/r = 1/h). The outer form cancels towards R = 2, where f' -> 0: its error is a
    //! few ulp of 12/h, the size of the terms it is summed with.
    static V df_over_r(V r2, V inv_r, Real ih) noexcept
    {
        const V t = mul(r2, splat(ih * ih));
        const V inner = mul(fmsub(splat(3), t, splat(6)), inv_r);
        const V outer = fmadd(fnmsub(splat(3), t, splat(12)), inv_r, splat(12 * ih));
        return select_by_square(t, inner, outer);
    }
    //! inner for R < 1, outer for 1 <= R < 2, 0 beyond.
    static V select(V R, V inner, V outer) noexcept
    {
        return keep(less(R, splat(2)), blend(less(R, splat(1)), outer, inner));
    }
};

template <> struct Shape<KernelType::CubicSpline> {
    static V f(V R) noexcept
    {
        const V s = sub(splat(2), R);
        const V inner = fmadd(mul(R, R), fmsub(splat(0.75), R, splat(1.5)), splat(1)); // 1 + R^2 (0.75R - 1.5)
        const V outer = mul(mul(mul(splat(0.25), s), s), s);                           // 0.25 (2 - R)^3
        return Shape<KernelType::Hyperbolic>::select(R, inner, outer);
    }
    static V df(V R) noexcept
    {
        const V s = sub(splat(2), R);
        const V inner = mul(R, fmsub(splat(2.25), R, splat(3))); // R (2.25R - 3)
        const V outer = mul(mul(splat(-0.75), s), s);            // -0.75 (2 - R)^2
        return Shape<KernelType::Hyperbolic>::select(R, inner, outer);
    }
    //! f'(R)/r without R: (2.25t - 3R)/r = 2.25t/r - 3/h for R < 1 and -0.75 (2 - R)^2 / r =
    //! -(3 + 0.75t)/r + 3/h for 1 <= R < 2, with t = R^2.
    static V df_over_r(V r2, V inv_r, Real ih) noexcept
    {
        const V t = mul(r2, splat(ih * ih));
        const V inner = fmsub(mul(splat(2.25), t), inv_r, splat(3 * ih));
        const V outer = fmadd(fnmsub(splat(0.75), t, splat(3)), inv_r, splat(3 * ih));
        return select_by_square(t, inner, outer);
    }
};

template <> struct Shape<KernelType::WendlandC2> {
    static V f(V R) noexcept
    {
        const V t = fnmadd(splat(0.5), R, splat(1)); // 1 - R/2
        const V t2 = mul(t, t);
        return keep(less(R, splat(2)), mul(mul(t2, t2), fmadd(splat(2), R, splat(1))));
    }
    static V df(V R) noexcept
    {
        const V t = fnmadd(splat(0.5), R, splat(1));
        return keep(less(R, splat(2)), mul(mul(mul(splat(-5), R), t), mul(t, t))); // -5R (1 - R/2)^3
    }
    static V df_over_r(V r2, V inv_r, Real ih) noexcept { return df_over_r_through_R<Shape>(r2, inv_r, ih); }
};

} // namespace vdwdrop::lanes
#endif
