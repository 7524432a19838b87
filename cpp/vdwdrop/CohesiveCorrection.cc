//! \file CohesiveCorrection.cc
//! \brief Kernel gradient correction of the cohesive force (model.kgc_cohesive; physics.md section 5).
#include "vdwdrop/Integrator.h"
#include "vdwdrop/IntegratorDetail.h"

#include <cmath>

namespace vdwdrop {

using detail::correction_from;

void Integrator::cohesive_correction_matrices()
{
    switch (m_kernel.type()) {
    case KernelType::Hyperbolic: cohesive_correction_matrices_impl<KernelType::Hyperbolic>(); break;
    case KernelType::CubicSpline: cohesive_correction_matrices_impl<KernelType::CubicSpline>(); break;
    case KernelType::WendlandC2: cohesive_correction_matrices_impl<KernelType::WendlandC2>(); break;
    }
}

void Integrator::corrected_cohesive_force()
{
    switch (m_kernel.type()) {
    case KernelType::Hyperbolic: corrected_cohesive_force_impl<KernelType::Hyperbolic>(); break;
    case KernelType::CubicSpline: corrected_cohesive_force_impl<KernelType::CubicSpline>(); break;
    case KernelType::WendlandC2: corrected_cohesive_force_impl<KernelType::WendlandC2>(); break;
    }
}

template <KernelType K> void Integrator::cohesive_correction_matrices_impl()
{
    // A^H_i = sum_j V_j grad_i W^H_ij (x) x_ji over the long list, L^H_i its blended inverse (the
    // short-range KGC's, with the long kernel). An affine, area-keeping shear leaves the continuum's
    // cohesive stress isotropic; the discrete sum's is not (docs/validation.md, "Kernel gradient
    // correction"), and L^H removes its first-order error.
    using Shape = KernelShape<K>;
    const Real* x = m_drop.positions().data();
    const Index n = m_drop.size();
    const Real ihl = m_kernel_long.inv_h(), gsl = m_kernel_long.normalisation() * ihl;
    const Real* V = m_V.data(); // V_j = m_j / rho_j, set by the density rows or density_pass before this
    m_L_long.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        const Real xs = x[2 * i], ys = x[2 * i + 1];
        Real a00 = 0, a01 = 0, a10 = 0, a11 = 0;
        for (Index p = m_long_start[static_cast<std::size_t>(i)]; p < m_long_start[static_cast<std::size_t>(i) + 1]; ++p) {
            const std::int32_t j = m_long_j[static_cast<std::size_t>(p)];
            const Real dx = xs - x[2 * j], dy = ys - x[2 * j + 1];
            const Real r = std::sqrt(dx * dx + dy * dy);
            if (!(r > 0)) continue;
            const Real f = V[j] * gsl * Shape::df(r * ihl) / r; // V_j grad_i W^H_ij = f x_ij
            a00 -= f * dx * dx;
            a01 -= f * dx * dy;
            a10 -= f * dy * dx;
            a11 -= f * dy * dy;
        }
        Mat2 A;
        A << a00, a01, a10, a11;
        m_L_long[static_cast<std::size_t>(i)] = correction_from(A, m_p.kgc_none, m_p.kgc_full);
    }
}

template <KernelType K> void Integrator::corrected_cohesive_force_impl()
{
    // du_i/dt = 2 a sum_j m_j G^H_ij with G^H_ij = (L^H_i + L^H_j)/2 grad_i W^H_ij (antisymmetric:
    // momentum stays exact). Its power, a sum_ij m_i m_j u_ij . G^H_ij, differs from the rate of
    // change of the cohesive energy -a sum_i m_i sum_j m_j W^H_ij, which the plain gradient gives;
    // the difference goes into the thermal energy,
    //     deps_i/dt += -a sum_j m_j u_ij . (G^H_ij - grad_i W^H_ij),
    // so that the total energy stays conserved exactly, as with the short-range KGC's own work term.
    using Shape = KernelShape<K>;
    cohesive_correction_matrices_impl<K>();
    const Real* x = m_drop.positions().data();
    const Real* u = m_drop.velocities().data();
    const Real* m = m_drop.mass().data();
    const Index n = m_drop.size();
    const Real ihl = m_kernel_long.inv_h(), gsl = m_kernel_long.normalisation() * ihl;
    const Real a = m_p.alpha;
    m_cohesive_heat.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        const Real xs = x[2 * i], ys = x[2 * i + 1], uxs = u[2 * i], uys = u[2 * i + 1];
        const Mat2& Li = m_L_long[static_cast<std::size_t>(i)];
        Real ax = 0, ay = 0, heat = 0;
        for (Index p = m_long_start[static_cast<std::size_t>(i)]; p < m_long_start[static_cast<std::size_t>(i) + 1]; ++p) {
            const std::int32_t j = m_long_j[static_cast<std::size_t>(p)];
            const Real dx = xs - x[2 * j], dy = ys - x[2 * j + 1];
            const Real r = std::sqrt(dx * dx + dy * dy);
            if (!(r > 0)) continue;
            const Real f = gsl * Shape::df(r * ihl) / r;
            const Real gx = f * dx, gy = f * dy;
            const Mat2 Lbar = 0.5 * (Li + m_L_long[static_cast<std::size_t>(j)]);
            const Real Gx = Lbar(0, 0) * gx + Lbar(0, 1) * gy, Gy = Lbar(1, 0) * gx + Lbar(1, 1) * gy;
            ax += m[j] * Gx;
            ay += m[j] * Gy;
            heat += m[j] * ((uxs - u[2 * j]) * (Gx - gx) + (uys - u[2 * j + 1]) * (Gy - gy));
        }
        m_acoh(i, 0) = 2 * a * ax;
        m_acoh(i, 1) = 2 * a * ay;
        m_cohesive_heat[static_cast<std::size_t>(i)] = -a * heat;
    }
}

} // namespace vdwdrop
