//! \file DensityTreatment.cc
//! \brief The density treatments and the per-row density/correction terms (physics.md section 4).
#include "vdwdrop/Integrator.h"
#include "vdwdrop/IntegratorDetail.h"

#include <algorithm>
#include <cmath>

namespace vdwdrop {

using detail::correction_from;
using detail::mul_add;
void Integrator::shepard_filter()
{
    // rho_i <- sum_j m_j W_ij / s_i with s_i = sum_j (m_j / rho_j) W_ij, self included, blended
    // with the unfiltered rho_i by s_i between shepard_none and shepard_full.
    const Index n = m_drop.size();
    const Real s_none = m_p.shepard_none, s_full = m_p.shepard_full;
    const VectorX& m = m_drop.mass();
    const VectorX rho_old = m_drop.density();
    VectorX& rho = m_drop.density();
    const Real w0 = m_kernel.w(0);
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        Real num = m[i] * w0, den = m[i] / rho_old[i] * w0;
        for (std::size_t q = short_first(i), e = short_end(i); q < e; q += kLanes) {
            const Index j = m_short_j[q];
            const Real w = m_short_w[q];
            num += m[j] * w;
            den += m[j] / rho_old[j] * w;
        }
        const Real w = s_full > 0 ? std::clamp((den - s_none) / (s_full - s_none), Real(0), Real(1)) : Real(1);
        rho[i] = w == 1 ? num / den : w * (num / den) + (1 - w) * rho_old[i];
    }
}

void Integrator::summed_density(VectorX& raw, std::vector<Real>& volume, VectorX* normalised, const VectorX* cap)
{
    // raw_i = sum_j m_j W_ij (self included) and V_i = m_i / raw_i; normalised: raw_i / s_i with
    // s_i = sum_j V_j W_ij over those sums, the kernel's volume sum (1 with full support;
    // physics.md section 4); with cap, min(that, max_j cap_j) over i and its j with W_ij > 0.
    const Index n = m_drop.size();
    const VectorX& m = m_drop.mass();
    const Real w0 = m_kernel.w(0);
    raw.resize(n);
    volume.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        Real s = m[i] * w0;
        for (std::size_t q = short_first(i), e = short_end(i); q < e; q += kLanes) s += m[m_short_j[q]] * m_short_w[q];
        raw[i] = s;
        volume[static_cast<std::size_t>(i)] = m[i] / s;
    }
    if (!normalised) return;
    normalised->resize(n);
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        Real s = volume[static_cast<std::size_t>(i)] * w0;
        if (!cap) {
            for (std::size_t q = short_first(i), e = short_end(i); q < e; q += kLanes)
                s += volume[static_cast<std::size_t>(m_short_j[q])] * m_short_w[q];
            (*normalised)[i] = raw[i] / s;
            continue;
        }
        Real densest = (*cap)[i];
        for (std::size_t q = short_first(i), e = short_end(i); q < e; q += kLanes) {
            const Index j = m_short_j[q];
            const Real w = m_short_w[q];
            s += volume[static_cast<std::size_t>(j)] * w;
            const Real c = (*cap)[j];
            densest = (w > 0 && c > densest) ? c : densest;
        }
        (*normalised)[i] = std::min(raw[i] / s, densest);
    }
}

void Integrator::sum_density(bool normalised)
{
    if (normalised)
        summed_density(m_raw_density, m_V, &m_drop.density());
    else
        summed_density(m_drop.density(), m_V, nullptr);
}

void Integrator::add_interface_relaxation()
{
    // drho_i/dt += w_i (rho^T_i - rho_i) / tau with w_i = min(1, |a^coh_i| / a_full): the
    // interface's continuity density relaxes to the normalised sum of its positions, rho^T = rho^N,
    // or with the cap rho^T = min(rho^N_i, max_j rho_j), j over i and its neighbours within 2h
    // (physics.md section 4). The pair data are those of this evaluation's positions.
    const VectorX& rho = m_drop.density();
    summed_density(m_raw_density, m_relax_volume, &m_relax_target, m_p.relaxation_cap ? &rho : nullptr);
    const Real inv_tau = 1 / m_p.interface_relaxation, inv_a = 1 / m_p.interface_acceleration;
    const Index n = m_drop.size();
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        const Real w = std::min(Real(1), m_acoh.row(i).norm() * inv_a);
        m_d.density_rate[i] += w * (m_relax_target[i] - rho[i]) * inv_tau;
    }
}

void Integrator::compute_volumes()
{
    const Index n = m_drop.size();
    const VectorX& rho = m_drop.density();
    const VectorX& m = m_drop.mass();
    m_V.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) m_V[static_cast<std::size_t>(i)] = m[i] / rho[i];
}

void Integrator::density_pass()
{
    compute_volumes();
    const Index chunks = short_chunks();
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < chunks; ++c) density_rows(c);
}

void Integrator::finish_density_row(Index i, const Mat2& A, const Mat2& B)
{
    const VectorX& rho = m_drop.density();
    const VectorX& T = m_drop.temperature();
    const Real eta = m_p.eta;
    const Real bulk = m_p.zeta - eta; // zeta - (2/d) eta with d = 2
    const Mat2 L = m_p.kgc ? correction_from(A, m_p.kgc_none, m_p.kgc_full) : Mat2::Identity();
    // Corrected velocity gradient (grad u)_i = B_i L_i^T (drho/dt comes in the force pass,
    // with the gradient particle i's stress meets in the momentum equation).
    const Mat2 J = B * L.transpose();
    // tau = eta (J + J^T) + (zeta - eta) tr(J) I;  S = -p I + tau;  P = S / rho^2,
    // with the repulsive pressure p = rho k T / (1 - b rho) (physics.md section 3).
    const Real pr = m_p.repulsive_pressure(rho[i], T[i]);
    Mat2 S = eta * (J + J.transpose());
    const Real iso = bulk * J.trace() - pr;
    S(0, 0) += iso;
    S(1, 1) += iso;
    m_L[static_cast<std::size_t>(i)] = L;
    m_gradu[static_cast<std::size_t>(i)] = J;
    m_stress_rho2[static_cast<std::size_t>(i)] = S / (rho[i] * rho[i]);
}

void Integrator::density_rows(Index c)
{
    const Real* u = m_drop.velocities().data();
    const Real* V = m_V.data();
    const std::int32_t* nb_j = m_short_j.data();
    const Real *nb_dx = m_short_dx.data(), *nb_dy = m_short_dy.data();
    const Real *nb_gx = m_short_gx.data(), *nb_gy = m_short_gy.data();
    const Index n = m_drop.size();
    const Index i0 = c * kLanes;
    const std::size_t base = chunk_base(c);
    const Index slots = chunk_slots(c);
    // A_i = sum_j V_j grad_i W_ij (x) x_ji;  B_i = sum_j V_j u_ji (x) grad_i W_ij: one row per
    // lane, each summed in its own slot order (padding slots add exact zeros).
    Real uix[kLanes], uiy[kLanes];
    for (Index k = 0; k < kLanes; ++k) {
        const Index i = lane_particle(c, k);
        uix[k] = u[2 * i];
        uiy[k] = u[2 * i + 1];
    }
    Real a00[kLanes] = {}, a01[kLanes] = {}, a10[kLanes] = {}, a11[kLanes] = {};
    Real b00[kLanes] = {}, b01[kLanes] = {}, b10[kLanes] = {}, b11[kLanes] = {};
    for (Index s = 0; s < slots; ++s) {
        const std::size_t row = base + static_cast<std::size_t>(s * kLanes);
#pragma omp simd
        for (Index k = 0; k < kLanes; ++k) {
            const std::size_t q = row + static_cast<std::size_t>(k);
            const std::int32_t j = nb_j[q];
            const Real Vj = V[j];
            const Real gx = nb_gx[q], gy = nb_gy[q];
            const Real xjx = -nb_dx[q], xjy = -nb_dy[q];
            a00[k] = mul_add(Vj * gx, xjx, a00[k]);
            a01[k] = mul_add(Vj * gx, xjy, a01[k]);
            a10[k] = mul_add(Vj * gy, xjx, a10[k]);
            a11[k] = mul_add(Vj * gy, xjy, a11[k]);
            const Real ujx = u[2 * j] - uix[k], ujy = u[2 * j + 1] - uiy[k];
            b00[k] = mul_add(Vj * ujx, gx, b00[k]);
            b01[k] = mul_add(Vj * ujx, gy, b01[k]);
            b10[k] = mul_add(Vj * ujy, gx, b10[k]);
            b11[k] = mul_add(Vj * ujy, gy, b11[k]);
        }
    }
    for (Index k = 0; k < kLanes && i0 + k < n; ++k) {
        Mat2 A, B;
        A << a00[k], a01[k], a10[k], a11[k];
        B << b00[k], b01[k], b10[k], b11[k];
        finish_density_row(i0 + k, A, B);
    }
}


} // namespace vdwdrop
