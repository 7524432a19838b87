//! \file PairPass.cc
//! \brief The pair pass: short-range pair data and the cohesive force (physics.md sections 2 and 5).
#include "vdwdrop/Integrator.h"

#include <algorithm>
#include <cmath>

namespace vdwdrop {

void Integrator::pair_pass(PairPassMode mode)
{
    switch (m_kernel.type()) {
    case KernelType::Hyperbolic: pair_pass_impl<KernelType::Hyperbolic>(mode); break;
    case KernelType::CubicSpline: pair_pass_impl<KernelType::CubicSpline>(mode); break;
    case KernelType::WendlandC2: pair_pass_impl<KernelType::WendlandC2>(mode); break;
    }
}

template <KernelType K> void Integrator::pair_pass_impl(PairPassMode mode)
{
    // The short-range pair data (x_ij, W_ij, grad_i W_ij over r < 2h) on the short Verlet list, and
    // the cohesive acceleration du_i/dt = 2 a sum_j m_j grad_i W^H_ij over r < 2H on the long one
    // (plain gradient, physics.md section 5). Branch-free: candidates beyond a support give exact
    // zeros, so the sums equal those over the exact neighbour sets.
    using Shape = KernelShape<K>;
    const Real* x = m_drop.positions().data();
    const Real* m = m_drop.mass().data();
    const Index n = m_drop.size();
    const Real rs2 = m_kernel.support() * m_kernel.support();
    const Real rl2 = m_kernel_long.support() * m_kernel_long.support();
    const Real ihs = m_kernel.inv_h(), ihl = m_kernel_long.inv_h();
    const Real ws = m_kernel.normalisation(), gs = m_kernel.normalisation() * ihs;
    const Real gl = 2 * m_p.alpha * m_kernel_long.normalisation() * ihl;
    const std::int32_t* vl_j = m_long_j.data();
    const std::int32_t* nb_j = m_short_j.data();
    Real *nb_dx = m_short_dx.data(), *nb_dy = m_short_dy.data(), *nb_w = m_short_w.data();
    Real *nb_gx = m_short_gx.data(), *nb_gy = m_short_gy.data();
    const Real m0 = m[0];
    const bool uniform_mass = masses_uniform();
    const bool cohesive = mode.cohesive;
    if (mode.density) compute_volumes();
    const Index chunks = short_chunks();
    Index short_pairs = 0, long_pairs = 0;
#pragma omp parallel for schedule(static) reduction(+ : short_pairs, long_pairs)
    for (Index c = 0; c < chunks; ++c) {
        const Index i0 = c * kLanes, i1 = std::min(n, i0 + kLanes);
        const std::size_t base = chunk_base(c);
        const Index slots = chunk_slots(c);
        Real xi[kLanes], yi[kLanes];
        Index len[kLanes];
        for (Index k = 0; k < kLanes; ++k) {
            const Index i = lane_particle(c, k);
            xi[k] = x[2 * i];
            yi[k] = x[2 * i + 1];
            len[k] = i0 + k < n ? m_short_len[static_cast<std::size_t>(i)] : 0;
        }
        Index ns = 0;
        // Two written-out loops (with and without W_ij) on purpose, as for the cohesive loops.
        // Each slot's data are a function of the pair alone, so their order does not matter.
        for (Index s = 0; s < slots; ++s) {
            const std::size_t row = base + static_cast<std::size_t>(s * kLanes);
            if (mode.weights) {
#pragma omp simd reduction(+ : ns)
                for (Index k = 0; k < kLanes; ++k) {
                    const std::size_t p = row + static_cast<std::size_t>(k);
                    const std::int32_t j = nb_j[p];
                    const Real dx = xi[k] - x[2 * j], dy = yi[k] - x[2 * j + 1];
                    const Real r2 = dx * dx + dy * dy;
                    const Real r = std::sqrt(r2);
                    // grad_i W_ij = (x_ij / r) dW/dr; coincident particles exert no gradient.
                    const Real inv_r = r > 0 ? 1 / r : Real(0);
                    const Real R = r * ihs;
                    const Real f = gs * Shape::df(R) * inv_r;
                    nb_dx[p] = dx;
                    nb_dy[p] = dy;
                    nb_w[p] = ws * Shape::f(R);
                    nb_gx[p] = f * dx;
                    nb_gy[p] = f * dy;
                    ns += (s < len[k]) & (r2 < rs2);
                }
            } else {
#pragma omp simd reduction(+ : ns)
                for (Index k = 0; k < kLanes; ++k) {
                    const std::size_t p = row + static_cast<std::size_t>(k);
                    const std::int32_t j = nb_j[p];
                    const Real dx = xi[k] - x[2 * j], dy = yi[k] - x[2 * j + 1];
                    const Real r2 = dx * dx + dy * dy;
                    const Real r = std::sqrt(r2);
                    const Real inv_r = r > 0 ? 1 / r : Real(0);
                    const Real R = r * ihs;
                    const Real f = gs * Shape::df(R) * inv_r;
                    nb_dx[p] = dx;
                    nb_dy[p] = dy;
                    nb_gx[p] = f * dx;
                    nb_gy[p] = f * dy;
                    ns += (s < len[k]) & (r2 < rs2);
                }
            }
        }
        // The chunk's pair data are in L1 now: its density terms cost no second sweep from memory.
        if (mode.density) density_rows(c);
        short_pairs += ns;
        if (!cohesive) continue;
        for (Index i = i0; i < i1; ++i) {
            const Real xs = x[2 * i], ys = x[2 * i + 1];
            const Index lb = m_long_start[static_cast<std::size_t>(i)], le = m_long_start[static_cast<std::size_t>(i) + 1];
            Real ax = 0, ay = 0;
            Index nl = 0;
            if (uniform_mass) {
                // The same sums with m_j = m_0 out of the gather (bitwise equal, as m_j == m_0). Two
                // written-out loops on purpose: a shared generic lambda compiled to other roundings.
#pragma omp simd reduction(+ : ax, ay, nl)
                for (Index p = lb; p < le; ++p) {
                    const std::int32_t j = vl_j[p];
                    const Real dx = xs - x[2 * j], dy = ys - x[2 * j + 1];
                    const Real r2 = dx * dx + dy * dy;
                    const Real r = std::sqrt(r2);
                    const Real inv_r = r > 0 ? 1 / r : Real(0);
                    const Real fl = m0 * Shape::df(r * ihl) * inv_r;
                    ax += fl * dx;
                    ay += fl * dy;
                    nl += r2 < rl2;
                }
            } else {
#pragma omp simd reduction(+ : ax, ay, nl)
                for (Index p = lb; p < le; ++p) {
                    const std::int32_t j = vl_j[p];
                    const Real dx = xs - x[2 * j], dy = ys - x[2 * j + 1];
                    const Real r2 = dx * dx + dy * dy;
                    const Real r = std::sqrt(r2);
                    const Real inv_r = r > 0 ? 1 / r : Real(0);
                    const Real fl = m[j] * Shape::df(r * ihl) * inv_r;
                    ax += fl * dx;
                    ay += fl * dy;
                    nl += r2 < rl2;
                }
            }
            m_acoh(i, 0) = gl * ax;
            m_acoh(i, 1) = gl * ay;
            long_pairs += nl;
        }
    }
    m_short_pairs = short_pairs;
    if (cohesive) m_long_pairs = long_pairs;
}

Real Integrator::bare_sweep() const
{
    if (!m_long_valid) return 0;
    switch (m_kernel.type()) {
    case KernelType::Hyperbolic: return bare_sweep_impl<KernelType::Hyperbolic>();
    case KernelType::CubicSpline: return bare_sweep_impl<KernelType::CubicSpline>();
    case KernelType::WendlandC2: return bare_sweep_impl<KernelType::WendlandC2>();
    }
    return 0;
}

template <KernelType K> Real Integrator::bare_sweep_impl() const
{
    using Shape = KernelShape<K>;
    const Real* x = m_drop.positions().data();
    const Index n = m_drop.size();
    const Real ihs = m_kernel.inv_h(), ihl = m_kernel_long.inv_h();
    Real total = 0;
#pragma omp parallel for schedule(static) reduction(+ : total)
    for (Index i = 0; i < n; ++i) {
        const Real xi = x[2 * i], yi = x[2 * i + 1];
        Real s = 0;
        const std::size_t sb = short_first(i), se = short_end(i);
#pragma omp simd reduction(+ : s)
        for (std::size_t p = sb; p < se; p += kLanes) {
            const std::int32_t j = m_short_j[p];
            const Real dx = xi - x[2 * j], dy = yi - x[2 * j + 1];
            s += Shape::df(std::sqrt(dx * dx + dy * dy) * ihs);
        }
        const Index lb = m_long_start[static_cast<std::size_t>(i)], le = m_long_start[static_cast<std::size_t>(i) + 1];
#pragma omp simd reduction(+ : s)
        for (Index p = lb; p < le; ++p) {
            const std::int32_t j = m_long_j[static_cast<std::size_t>(p)];
            const Real dx = xi - x[2 * j], dy = yi - x[2 * j + 1];
            s += Shape::df(std::sqrt(dx * dx + dy * dy) * ihl);
        }
        total += s;
    }
    return total;
}


} // namespace vdwdrop
