//! \file IntegratorDetail.h
//! \brief Helpers shared by the Integrator's source files (not part of the public interface).
#pragma once

#include "vdwdrop/Kernel.h"
#include "vdwdrop/Types.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace vdwdrop::detail {

//! Wall-clock laps for the phase times.
struct Clock {
    double start = omp_get_wtime();
    double lap()
    {
        const double t = omp_get_wtime();
        const double d = t - start;
        start = t;
        return d;
    }
};

// a b + c, rounded once where the target has a fused multiply-add: the lane loops spell out the
// contractions GCC makes in the equivalent row-by-row code (the first product of a b + c d fused),
// so that they round as the row-by-row loops did.
inline Real mul_add(Real a, Real b, Real c) noexcept
{
#ifdef FP_FAST_FMA
    return std::fma(a, b, c);
#else
    return a * b + c;
#endif
}

// f(R) of KernelShape<K> with the fused multiply-adds GCC makes of its expressions written out,
// so that the lanes round as the scalar Kernel::w does.
template <KernelType K> inline Real lane_shape(Real R) noexcept
{
    if constexpr (K == KernelType::Hyperbolic) {
        const Real s = 2 - R;
        const Real v = R < 1 ? mul_add(mul_add(R, R, -6), R, 6) : s * s * s;
        return R < 2 ? v : Real(0);
    } else if constexpr (K == KernelType::CubicSpline) {
        const Real s = 2 - R;
        const Real v = R < 1 ? mul_add(R * R, mul_add(0.75, R, -1.5), 1) : 0.25 * s * s * s;
        return R < 2 ? v : Real(0);
    } else {
        const Real t = mul_add(-0.5, R, 1);
        const Real t2 = t * t;
        return R < 2 ? t2 * t2 * mul_add(2, R, 1) : Real(0);
    }
}

//! Kernel gradient correction L = A^-1, blended out where the smaller eigenvalue of A (1 in the
//! bulk) says the support is too one-sided to invert safely: full correction above kgc_full, none
//! below kgc_none, linear in between (physics.md section 4).
inline Mat2 correction_from(const Mat2& A, Real kgc_none, Real kgc_full)
{
    const Real a = A(0, 0), d = A(1, 1), b = 0.5 * (A(0, 1) + A(1, 0));
    const Real mean = 0.5 * (a + d);
    const Real half_gap = std::sqrt(0.25 * (a - d) * (a - d) + b * b);
    const Real lambda_min = mean - half_gap;
    const Real w = std::clamp((lambda_min - kgc_none) / (kgc_full - kgc_none), Real(0), Real(1));
    if (w == 0) return Mat2::Identity();
    const Real det = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
    Mat2 inv;
    inv << A(1, 1) / det, -A(0, 1) / det, -A(1, 0) / det, A(0, 0) / det;
    if (w == 1) return inv;
    return w * inv + (1 - w) * Mat2::Identity();
}

//! The fluid's pair terms (physics.md section 3), shared by the force pass and the pair virial so
//! that both evaluate one expression. G = G_ij (grad_i W_ij, or KGC's L_i g or (L_i + L_j)/2 g);
//! P = S/rho^2 summed over the pair for the momentum term, particle i's own for the "own" work term.

//! G = L g with L given by its entries (column-major): L_i, L_j or (L_i + L_j)/2.
inline void corrected_gradient(Real l00, Real l10, Real l01, Real l11, Real gx, Real gy, Real& Gx, Real& Gy) noexcept
{
    Gx = mul_add(l00, gx, l01 * gy);
    Gy = mul_add(l10, gx, l11 * gy);
}

//! P . G for a 2 x 2 P: the momentum pair term (P_i + P_j) . G_ij (variational: P_i L_i g and
//! P_j L_j g), and the work term's P_i . G_ij.
inline void stress_times(Real p00, Real p10, Real p01, Real p11, Real Gx, Real Gy, Real& x, Real& y) noexcept
{
    x = mul_add(p00, Gx, p01 * Gy);
    y = mul_add(p10, Gx, p11 * Gy);
}

//! Heat-conduction pair term of deps_i/dt: kappa 2 m_j (x_j - x_i).grad_i W_ij (T_j - T_i)
//! / (rho_i rho_j (r^2 + eps h^2)), with heat = x_ij.grad_i W_ij / (r^2 + eps h^2) (the pair pass's)
//! and the particles' 1/rho.
inline Real heat_flux(Real kappa2, Real mj, Real heat, Real Ti, Real Tj, Real inv_rhoi, Real inv_rhoj) noexcept
{
    return kappa2 * mj * (-heat) * (Tj - Ti) * (inv_rhoi * inv_rhoj);
}

} // namespace vdwdrop::detail
