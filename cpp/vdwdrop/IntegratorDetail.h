//! \file IntegratorDetail.h
//! \brief Helpers shared by the Integrator's source files (not part of the public interface).
#pragma once

#include "vdwdrop/Kernel.h"
#include "vdwdrop/Types.h"

#include <omp.h>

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

} // namespace vdwdrop::detail
