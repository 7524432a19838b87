//! \file PairLanes.h
//! \brief The pair pass's per-pair arithmetic on eight pairs at once with AVX-512 (PairPass.cc).
/*! The pair pass needs r and 1/r for every pair. Where the target has AVX-512 (VDWDROP_PAIR_LANES),
    1/r comes from the hardware's 14-bit reciprocal square root and two Newton steps, and
    r = r^2 (1/r): multiply-adds in place of a square root and a division, which are the pass's
    bottleneck otherwise (bench/README.md); the heat term's 1/(r^2 + eps h^2) likewise comes from the
    14-bit reciprocal and two Newton steps. The result is within 2 ulp of 1 / std::sqrt(r^2)
    (tests/cpp/test_kernel.cc), so the pass's results differ from the portable loops'
    at round-off only; each pair's values are a function of the pair alone, so they do not depend
    on the thread count. Elsewhere, or when built with VDWDROP_PAIR_LANES=OFF (CMake), the portable
    loops run. */
#pragma once

#include "vdwdrop/Kernel.h"

#if defined(__AVX512F__) && defined(__AVX512VL__) && !defined(VDWDROP_PORTABLE_PAIRS)
#define VDWDROP_PAIR_LANES 1
#include <immintrin.h>

namespace vdwdrop::lanes {

using V = __m512d;
using Mask = __mmask8;

inline V splat(Real a) noexcept { return _mm512_set1_pd(a); }

//! 1/sqrt(s) for s > 0, 0 for s = 0: y0 = rsqrt14(s) (relative error < 2^-14), one Newton step
//! y <- y (3/2 - s y^2 / 2) (error < 6e-9), and a last step y <- y + y (1/2 - s y^2 / 2) that adds
//! its small correction with one rounding.
inline V inverse_sqrt(V s) noexcept
{
    const V half_s = _mm512_mul_pd(splat(0.5), s);
    V y = _mm512_rsqrt14_pd(s);
    y = _mm512_mul_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(half_s, y), y, splat(1.5)));
    y = _mm512_fmadd_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(half_s, y), y, splat(0.5)), y);
    return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(s, _mm512_setzero_pd(), _CMP_GT_OQ), y);
}

//! 1/d for d > 0: y0 = rcp14(d) (relative error < 2^-14) and two Newton steps y <- y + y (1 - d y),
//! each adding its correction with one rounding.
inline V reciprocal(V d) noexcept
{
    V y = _mm512_rcp14_pd(d);
    y = _mm512_fmadd_pd(y, _mm512_fnmadd_pd(d, y, splat(1)), y);
    return _mm512_fmadd_pd(y, _mm512_fnmadd_pd(d, y, splat(1)), y);
}

//! Eight slots p, ..., p + 7 of a long-list row of `count` slots: the live lanes (a masked tail),
//! their neighbours j and x_ij. Dead lanes read particle i itself, so their x_ij is exactly zero.
struct RowSlots {
    Mask live;
    __m256i j;
    V dx, dy;
};
inline RowSlots row_slots(const Real* x, const std::int32_t* j_of, Index p, Index count, V xi, V yi) noexcept
{
    const Mask live = count - p >= 8 ? Mask(0xFF) : Mask((1u << (count - p)) - 1);
    const __m256i j = _mm256_maskz_loadu_epi32(live, j_of + p);
    const __m256i j2 = _mm256_slli_epi32(j, 1);
    return {live, j, _mm512_sub_pd(xi, _mm512_mask_i32gather_pd(xi, live, j2, x, 8)),
            _mm512_sub_pd(yi, _mm512_mask_i32gather_pd(yi, live, j2, x + 1, 8))};
}

//! The kernel shapes f(R) and f'(R) of KernelShape<K> (Kernel.h), zero for R >= 2, and f'(R)/r
//! from r^2 and 1/r (R = r/h, ih = 1/h): the gradient's factor, grad_i W_ij = x_ij f'(R)/r (times
//! the normalisation over h).
template <KernelType K> struct Shape;

//! f'(R)/r through R = r^2 (1/r) / h, for the shapes that need R itself.
template <class S> inline V df_over_r_through_R(V r2, V inv_r, Real ih) noexcept
{
    return _mm512_mul_pd(S::df(_mm512_mul_pd(_mm512_mul_pd(r2, inv_r), splat(ih))), inv_r);
}

//! inner for t = R^2 < 1, outer for 1 <= t < 4, 0 beyond.
inline V select_by_square(V t, V inner, V outer) noexcept
{
    const V v = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(t, splat(1), _CMP_LT_OQ), outer, inner);
    return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(t, splat(4), _CMP_LT_OQ), v);
}

template <> struct Shape<KernelType::Hyperbolic> {
    static V f(V R) noexcept
    {
        const V s = _mm512_sub_pd(splat(2), R);
        const V inner = _mm512_fmadd_pd(_mm512_fmsub_pd(R, R, splat(6)), R, splat(6)); // (R^2 - 6) R + 6
        const V outer = _mm512_mul_pd(_mm512_mul_pd(s, s), s);                          // (2 - R)^3
        return select(R, inner, outer);
    }
    static V df(V R) noexcept
    {
        const V s = _mm512_sub_pd(splat(2), R);
        const V inner = _mm512_fmsub_pd(_mm512_mul_pd(splat(3), R), R, splat(6)); // 3R^2 - 6
        const V outer = _mm512_mul_pd(_mm512_mul_pd(splat(-3), s), s);           // -3 (2 - R)^2
        return select(R, inner, outer);
    }
    //! f'(R)/r without R: with t = R^2, (3t - 6)/r for R < 1 and -3 (2 - R)^2 / r = -(12 + 3t)/r + 12/h
    //! for 1 <= R < 2 (R/r = 1/h). The outer form cancels towards R = 2, where f' -> 0: its error is a
    //! few ulp of 12/h, the size of the terms it is summed with.
    static V df_over_r(V r2, V inv_r, Real ih) noexcept
    {
        const V t = _mm512_mul_pd(r2, splat(ih * ih));
        const V inner = _mm512_mul_pd(_mm512_fmsub_pd(splat(3), t, splat(6)), inv_r);
        const V outer = _mm512_fmadd_pd(_mm512_fnmsub_pd(splat(3), t, splat(12)), inv_r, splat(12 * ih));
        return select_by_square(t, inner, outer);
    }
    //! inner for R < 1, outer for 1 <= R < 2, 0 beyond.
    static V select(V R, V inner, V outer) noexcept
    {
        const V v = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(R, splat(1), _CMP_LT_OQ), outer, inner);
        return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(R, splat(2), _CMP_LT_OQ), v);
    }
};

template <> struct Shape<KernelType::CubicSpline> {
    static V f(V R) noexcept
    {
        const V s = _mm512_sub_pd(splat(2), R);
        const V inner = _mm512_fmadd_pd(_mm512_mul_pd(R, R), _mm512_fmsub_pd(splat(0.75), R, splat(1.5)), splat(1)); // 1 + R^2 (0.75R - 1.5)
        const V outer = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(splat(0.25), s), s), s);                           // 0.25 (2 - R)^3
        return Shape<KernelType::Hyperbolic>::select(R, inner, outer);
    }
    static V df(V R) noexcept
    {
        const V s = _mm512_sub_pd(splat(2), R);
        const V inner = _mm512_mul_pd(R, _mm512_fmsub_pd(splat(2.25), R, splat(3))); // R (2.25R - 3)
        const V outer = _mm512_mul_pd(_mm512_mul_pd(splat(-0.75), s), s);            // -0.75 (2 - R)^2
        return Shape<KernelType::Hyperbolic>::select(R, inner, outer);
    }
    //! f'(R)/r without R: (2.25t - 3R)/r = 2.25t/r - 3/h for R < 1 and -0.75 (2 - R)^2 / r =
    //! -(3 + 0.75t)/r + 3/h for 1 <= R < 2, with t = R^2.
    static V df_over_r(V r2, V inv_r, Real ih) noexcept
    {
        const V t = _mm512_mul_pd(r2, splat(ih * ih));
        const V inner = _mm512_fmsub_pd(_mm512_mul_pd(splat(2.25), t), inv_r, splat(3 * ih));
        const V outer = _mm512_fmadd_pd(_mm512_fnmsub_pd(splat(0.75), t, splat(3)), inv_r, splat(3 * ih));
        return select_by_square(t, inner, outer);
    }
};

template <> struct Shape<KernelType::WendlandC2> {
    static V f(V R) noexcept
    {
        const V t = _mm512_fnmadd_pd(splat(0.5), R, splat(1)); // 1 - R/2
        const V t2 = _mm512_mul_pd(t, t);
        const V v = _mm512_mul_pd(_mm512_mul_pd(t2, t2), _mm512_fmadd_pd(splat(2), R, splat(1)));
        return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(R, splat(2), _CMP_LT_OQ), v);
    }
    static V df(V R) noexcept
    {
        const V t = _mm512_fnmadd_pd(splat(0.5), R, splat(1));
        const V v = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(splat(-5), R), t), _mm512_mul_pd(t, t)); // -5R (1 - R/2)^3
        return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(R, splat(2), _CMP_LT_OQ), v);
    }
    static V df_over_r(V r2, V inv_r, Real ih) noexcept { return df_over_r_through_R<Shape>(r2, inv_r, ih); }
};

} // namespace vdwdrop::lanes
#endif
