//! \file ForcePass.cc
//! \brief The force pass: momentum, continuity, work and heat terms over the short list (physics.md section 3).
#include "vdwdrop/Integrator.h"
#include "vdwdrop/IntegratorDetail.h"
#include "vdwdrop/PairLanes.h"

#include <algorithm>
#include <cmath>

namespace vdwdrop {

using detail::corrected_gradient;
using detail::heat_flux;
using detail::mul_add;
using detail::stress_times;

void Integrator::force_pass()
{
    const Index chunks = short_chunks();
    const bool uniform_mass = masses_uniform(); // always, in the experiment
    const Index n = m_drop.size();
    const Real* rho = m_drop.density().data();
    m_inv_rho.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) m_inv_rho[static_cast<std::size_t>(i)] = 1 / rho[i];
#ifdef VDWDROP_LANES_AVX2
    // What the force pass reads of each neighbour, as one 64-byte record (ForceRecord).
    const Real* u = m_drop.velocities().data();
    const Real* T = m_drop.temperature().data();
    m_force_record_storage.resize(8 * static_cast<std::size_t>(n) + 8); // room to align to 64 bytes
    Real* records = force_records();
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        const Mat2& P = m_stress_rho2[static_cast<std::size_t>(i)];
        Real* r = records + 8 * i;
        r[ForceRecord::P00] = P(0, 0);
        r[ForceRecord::P10] = P(1, 0);
        r[ForceRecord::P11] = P(1, 1);
        r[ForceRecord::T] = T[i];
        r[ForceRecord::inv_rho] = m_inv_rho[static_cast<std::size_t>(i)];
        r[ForceRecord::ux] = u[2 * i];
        r[ForceRecord::uy] = u[2 * i + 1];
        r[ForceRecord::rho] = rho[i];
    }
#endif
    const GradientForm form = !m_p.kgc ? GradientForm::plain
                              : m_p.kgc_form == "variational" ? GradientForm::variational : GradientForm::mean;
    const bool diffusion = m_p.delta > 0;
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < chunks; ++c) force_rows_dispatch(form, uniform_mass, diffusion, c);
}

void Integrator::force_rows_dispatch(GradientForm form, bool uniform_mass, bool diffusion, Index c)
{
    constexpr GradientForm plain = GradientForm::plain, mean = GradientForm::mean, variational = GradientForm::variational;
    switch (form) {
    case plain:
        if (diffusion) uniform_mass ? force_rows<plain, true, true>(c) : force_rows<plain, false, true>(c);
        else uniform_mass ? force_rows<plain, true, false>(c) : force_rows<plain, false, false>(c);
        break;
    case mean:
        if (diffusion) uniform_mass ? force_rows<mean, true, true>(c) : force_rows<mean, false, true>(c);
        else uniform_mass ? force_rows<mean, true, false>(c) : force_rows<mean, false, false>(c);
        break;
    case variational:
        if (diffusion) uniform_mass ? force_rows<variational, true, true>(c) : force_rows<variational, false, true>(c);
        else uniform_mass ? force_rows<variational, true, false>(c) : force_rows<variational, false, false>(c);
        break;
    }
}

template <Integrator::GradientForm Form, bool UniformMass, bool Diffusion> inline void Integrator::force_rows(Index c)
{
    const Index n = m_drop.size();
    const Real* u = m_drop.velocities().data();
    const Real* rho = m_drop.density().data();
    const Real* T = m_drop.temperature().data();
    const Real* m = m_drop.mass().data();
    // L_j and P_j as four doubles each, column-major (Eigen's Matrix2d layout).
    const Real* Lp = m_L.front().data();
    const Real* Pp = m_stress_rho2.front().data();
    const std::int32_t* nb_j = m_short_j.data();
    const Real *nb_gx = m_short_gx.data(), *nb_gy = m_short_gy.data(), *nb_heat = m_short_heat.data();
    const Real* inv_rho = m_inv_rho.data();
    const Real kappa2 = 2 * m_p.kappa;
    const Real inv_c = 1.0 / m_p.heat_capacity();
    const Real diffusion = 2 * m_p.delta * m_p.h * m_p.delta_sound_speed;
    const bool own_work = m_p.work == "own";
    const Index i0 = c * kLanes;
    const std::size_t base = chunk_base(c);
    const Index slots = chunk_slots(c);
    // One row per lane, each summed in its own slot order (padding slots add exact zeros: their
    // x_ij, grad W, heat factor and u_ij are zero).
    Real li[4][kLanes], pi[4][kLanes], uix[kLanes], uiy[kLanes], Ti[kLanes], rhoi[kLanes], inv_rhoi[kLanes];
    for (Index k = 0; k < kLanes; ++k) {
        const Index i = lane_particle(c, k);
        for (Index e = 0; e < 4; ++e) {
            li[e][k] = Lp[4 * i + e];
            pi[e][k] = Pp[4 * i + e];
        }
        uix[k] = u[2 * i];
        uiy[k] = u[2 * i + 1];
        Ti[k] = T[i];
        rhoi[k] = rho[i];
        inv_rhoi[k] = inv_rho[i];
    }
    Real ax[kLanes] = {}, ay[kLanes] = {}, de[kLanes] = {}, drho[kLanes] = {};
#ifdef VDWDROP_LANES_AVX2
    // GCC leaves the row loop below scalar for AVX2: the same terms, in the same order and with
    // the same fused multiply-adds, eight rows at a time by hand (PairLanes.h).
    {
        using namespace lanes;
        const V l0 = load(li[0]), l1 = load(li[1]), l2 = load(li[2]), l3 = load(li[3]);
        const V p0 = load(pi[0]), p1 = load(pi[1]), p2 = load(pi[2]), p3 = load(pi[3]);
        const V vux = load(uix), vuy = load(uiy), vT = load(Ti), vrho = load(rhoi), vinv_rho = load(inv_rhoi);
        const V half = splat(0.5);
        const Real* record = force_records();
        V vax = zero(), vay = zero(), vde = zero(), vdrho = zero();
        for (Index s = 0; s < slots; ++s) {
            const std::size_t row = base + static_cast<std::size_t>(s * kLanes);
            const Neighbours nb = neighbours(nb_j + row);
            const V gx = load(nb_gx + row), gy = load(nb_gy + row);
            V Gx = gx, Gy = gy; // G_ij, or L_i g in the variational form
            if constexpr (Form == GradientForm::mean) {
                const V l00 = mul(half, add(l0, gather_strided<4>(nb, Lp))), l10 = mul(half, add(l1, gather_strided<4>(nb, Lp + 1)));
                const V l01 = mul(half, add(l2, gather_strided<4>(nb, Lp + 2))), l11 = mul(half, add(l3, gather_strided<4>(nb, Lp + 3)));
                Gx = fmadd(l00, gx, mul(l01, gy));
                Gy = fmadd(l10, gx, mul(l11, gy));
            } else if constexpr (Form == GradientForm::variational) {
                Gx = fmadd(l0, gx, mul(l2, gy));
                Gy = fmadd(l1, gx, mul(l3, gy));
            }
            V rec[8];
            gather_records(nb, record, rec);
            // P_i . G: the own work term's, and the variational pair force's first half
            const V PiGx = fmadd(p0, Gx, mul(p2, Gy)), PiGy = fmadd(p1, Gx, mul(p3, Gy));
            V PGx, PGy;
            if constexpr (Form == GradientForm::variational) {
                // P_j L_j g + P_i L_i g, each product as the row loop's stress_times, so that the
                // pair force is antisymmetric bit for bit
                const V lj00 = gather_strided<4>(nb, Lp), lj10 = gather_strided<4>(nb, Lp + 1);
                const V lj01 = gather_strided<4>(nb, Lp + 2), lj11 = gather_strided<4>(nb, Lp + 3);
                const V Hx = fmadd(lj00, gx, mul(lj01, gy)), Hy = fmadd(lj10, gx, mul(lj11, gy));
                PGx = add(fmadd(rec[ForceRecord::P00], Hx, mul(rec[ForceRecord::P10], Hy)), PiGx);
                PGy = add(fmadd(rec[ForceRecord::P10], Hx, mul(rec[ForceRecord::P11], Hy)), PiGy);
            } else {
                const V p00 = add(p0, rec[ForceRecord::P00]), p10 = add(p1, rec[ForceRecord::P10]);
                const V p11 = add(p3, rec[ForceRecord::P11]);
                PGx = fmadd(p00, Gx, mul(p10, Gy));
                PGy = fmadd(p10, Gx, mul(p11, Gy));
            }
            const V mj = UniformMass ? splat(m[0]) : gather(nb, m);
            const V uxij = sub(vux, rec[ForceRecord::ux]), uyij = sub(vuy, rec[ForceRecord::uy]);
            vax = fmadd(mj, PGx, vax);
            vay = fmadd(mj, PGy, vay);
            vdrho = fmadd(mj, fmadd(uxij, Gx, mul(uyij, Gy)), vdrho);
            const V work = own_work ? fmadd(negate(mj), fmadd(uxij, PiGx, mul(uyij, PiGy)), vde)
                                    : fmadd(negate(mul(half, mj)), fmadd(uxij, PGx, mul(uyij, PGy)), vde);
            // heat_flux(kappa2, mj, heat, Ti, Tj, 1/rho_i, 1/rho_j), its last product fused with the sum.
            const V heat = load(nb_heat + row), inv_rhoj = rec[ForceRecord::inv_rho];
            vde = fmadd(mul(mul(mul(splat(kappa2), mj), negate(heat)), sub(rec[ForceRecord::T], vT)), mul(vinv_rho, inv_rhoj), work);
            if constexpr (Diffusion)
                vdrho = fmadd(mul(mul(mul(splat(diffusion), sub(rec[ForceRecord::rho], vrho)), negate(heat)), mj), inv_rhoj, vdrho);
        }
        store(ax, vax);
        store(ay, vay);
        store(de, vde);
        store(drho, vdrho);
    }
#else
    for (Index s = 0; s < slots; ++s) {
        const std::size_t row = base + static_cast<std::size_t>(s * kLanes);
#pragma omp simd
        for (Index k = 0; k < kLanes; ++k) {
            const std::size_t q = row + static_cast<std::size_t>(k);
            const std::int32_t j = nb_j[q];
            const Real gx = nb_gx[q], gy = nb_gy[q];
            // G_ij = (L_i + L_j)/2 grad_i W_ij keeps the pair force antisymmetric (mean form); the
            // variational form's pair force P_i L_i g + P_j L_j g is antisymmetric as it stands.
            Real Gx = gx, Gy = gy;
            if constexpr (Form == GradientForm::mean) {
                const Real l00 = 0.5 * (li[0][k] + Lp[4 * j]), l10 = 0.5 * (li[1][k] + Lp[4 * j + 1]);
                const Real l01 = 0.5 * (li[2][k] + Lp[4 * j + 2]), l11 = 0.5 * (li[3][k] + Lp[4 * j + 3]);
                corrected_gradient(l00, l10, l01, l11, gx, gy, Gx, Gy);
            } else if constexpr (Form == GradientForm::variational) {
                corrected_gradient(li[0][k], li[1][k], li[2][k], li[3][k], gx, gy, Gx, Gy);
            }
            // S/rho^2 is symmetric bit for bit (tau = eta (J + J^T) + iso I), so P_01 = P_10: one
            // gather fewer per slot.
            // P_i . G: the own work term's, and the variational pair force's first half
            Real PiGx, PiGy;
            stress_times(pi[0][k], pi[1][k], pi[2][k], pi[3][k], Gx, Gy, PiGx, PiGy);
            Real PGx, PGy;
            if constexpr (Form == GradientForm::variational) {
                Real Hx, Hy;
                corrected_gradient(Lp[4 * j], Lp[4 * j + 1], Lp[4 * j + 2], Lp[4 * j + 3], gx, gy, Hx, Hy);
                stress_times(Pp[4 * j], Pp[4 * j + 1], Pp[4 * j + 1], Pp[4 * j + 3], Hx, Hy, PGx, PGy);
                PGx += PiGx;
                PGy += PiGy;
            } else {
                const Real p00 = pi[0][k] + Pp[4 * j], p10 = pi[1][k] + Pp[4 * j + 1];
                const Real p01 = p10, p11 = pi[3][k] + Pp[4 * j + 3];
                stress_times(p00, p10, p01, p11, Gx, Gy, PGx, PGy);
            }
            const Real mj = UniformMass ? m[0] : m[j];
            const Real uxij = uix[k] - u[2 * j], uyij = uiy[k] - u[2 * j + 1];
            // du_i/dt = sum_j m_j (S_i/rho_i^2 + S_j/rho_j^2) . G_ij  (variational: P_i L_i g + P_j L_j g)
            ax[k] = mul_add(mj, PGx, ax[k]);
            ay[k] = mul_add(mj, PGy, ay[k]);
            // drho_i/dt = sum_j m_j u_ij . G_ij  (variational: L_i g)
            drho[k] = mul_add(mj, mul_add(uxij, Gx, uyij * Gy), drho[k]);
            // deps_i/dt (work), own: -sum_j m_j S_i/rho_i^2 : (u_ij (x) G_ij) (= p_i/rho_i^2 drho_i/dt
            // plus the viscous dissipation); symmetric: -1/2 sum_j m_j u_ij . (the momentum pair term).
            // Both conserve the total energy exactly with the momentum equation's pair force.
            const Real work = own_work ? mul_add(-mj, mul_add(uxij, PiGx, uyij * PiGy), de[k])
                                       : mul_add(-(0.5 * mj), mul_add(uxij, PGx, uyij * PGy), de[k]);
            // deps_i/dt (heat) = kappa sum_j 2 m_j (x_j - x_i).grad_i W_ij (T_j - T_i)
            //                    / (rho_i rho_j (r^2 + 0.01 h^2))
            const Real heat = nb_heat[q];
            de[k] = work + heat_flux(kappa2, mj, heat, Ti[k], T[j], inv_rhoi[k], inv_rho[j]);
            // delta-SPH: drho_i/dt += delta h c0 sum_j 2 (rho_j - rho_i) (x_ji . grad_i W_ij) V_j / (r^2 + eps h^2)
            if constexpr (Diffusion) drho[k] += diffusion * (rho[j] - rhoi[k]) * (-heat) * mj * inv_rho[j];
        }
    }
#endif
    for (Index k = 0; k < kLanes && i0 + k < n; ++k) {
        const Index i = i0 + k;
        m_d.acceleration(i, 0) = ax[k] + m_acoh(i, 0);
        m_d.acceleration(i, 1) = ay[k] + m_acoh(i, 1);
        m_d.temperature_rate[i] = (m_p.kgc_cohesive ? de[k] + m_cohesive_heat[static_cast<std::size_t>(i)] : de[k]) * inv_c;
        m_d.density_rate[i] = drho[k];
    }
}

} // namespace vdwdrop
