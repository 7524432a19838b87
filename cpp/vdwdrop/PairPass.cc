//! \file PairPass.cc
//! \brief The pair pass: short-range pair data and the cohesive force (physics.md sections 2 and 5).
#include "vdwdrop/Integrator.h"
#include "vdwdrop/PairLanes.h"

#include <algorithm>
#include <cmath>

namespace vdwdrop {

namespace {
#ifdef VDWDROP_PAIR_LANES
//! The density/correction sums of a chunk's eight rows (DensityTreatment.cc, density_rows):
//! A_i = sum_j V_j grad_i W_ij (x) x_ji and B_i = sum_j V_j u_ji (x) grad_i W_ij.
struct RowSums {
    lanes::V a00, a01, a10, a11, b00, b01, b10, b11;
};

//! Short-range pair data of one slot of a short-list chunk (its 8 rows in the 8 lanes):
//! grad_i W_ij = (x_ij / r) dW/dr, the heat factor x_ij.grad_i W_ij / (r^2 + reg), with Weights
//! W_ij, and x_ij where no Density. With Density, adds the slot to the rows' A_i and B_i with the
//! operations of density_rows, in its slot order (the same bits), and stores no x_ij, which only
//! the separate density pass reads.
template <KernelType K, bool Weights, bool Density>
inline void short_slot_lanes(const Real* x, const std::int32_t* j_of, lanes::V xi, lanes::V yi, Real ws, Real gs,
                             Real ihs, Real reg, Real* dx_out, Real* dy_out, Real* w_out, Real* gx_out, Real* gy_out,
                             Real* heat_out, const Real* V_of, const Real* u, lanes::V uix, lanes::V uiy,
                             RowSums& sums) noexcept
{
    using namespace lanes;
    const Neighbours nb = neighbours(j_of);
    V xj, yj;
    gather_xy(nb, x, xj, yj);
    const V dx = sub(xi, xj), dy = sub(yi, yj);
    const V r2 = fmadd(dx, dx, mul(dy, dy));
    const V inv_r = inverse_sqrt(r2); // coincident particles exert no gradient
    const V f = mul(splat(gs), Shape<K>::df_over_r(r2, inv_r, ihs));
    const V gx = mul(f, dx), gy = mul(f, dy);
    if constexpr (!Density) { // only a separate density pass (density_rows) reads x_ij back
        store(dx_out, dx);
        store(dy_out, dy);
    }
    if constexpr (Weights) {
        const V R = mul(mul(r2, inv_r), splat(ihs));
        store(w_out, mul(splat(ws), Shape<K>::f(R)));
    }
    store(gx_out, gx);
    store(gy_out, gy);
    store(heat_out, mul(fmadd(dx, gx, mul(dy, gy)), reciprocal(add(r2, splat(reg)))));
    if constexpr (Density) {
        const V Vj = gather(nb, V_of);
        const V xjx = negate(dx), xjy = negate(dy);
        const V Vgx = mul(Vj, gx), Vgy = mul(Vj, gy);
        sums.a00 = fmadd(Vgx, xjx, sums.a00);
        sums.a01 = fmadd(Vgx, xjy, sums.a01);
        sums.a10 = fmadd(Vgy, xjx, sums.a10);
        sums.a11 = fmadd(Vgy, xjy, sums.a11);
        V ujx, ujy;
        gather_xy(nb, u, ujx, ujy);
        ujx = sub(ujx, uix);
        ujy = sub(ujy, uiy);
        const V Vux = mul(Vj, ujx), Vuy = mul(Vj, ujy);
        sums.b00 = fmadd(Vux, gx, sums.b00);
        sums.b01 = fmadd(Vux, gy, sums.b01);
        sums.b10 = fmadd(Vuy, gx, sums.b10);
        sums.b11 = fmadd(Vuy, gy, sums.b11);
    }
}

//! Cohesive sum of one long-list row, sum_j f'(R^H)/r x_ij (UniformMass: m_0 is the caller's)
//! or sum_j m_j f'(R^H)/r x_ij, eight slots at a time (a masked tail), the lanes' partial sums
//! added in a fixed tree.
template <KernelType K, bool UniformMass>
inline Vec2 cohesive_row_lanes(const Real* x, const Real* m, const std::int32_t* j_of, Index count, Real xs, Real ys,
                               Real ihl) noexcept
{
    using namespace lanes;
    const V xi = splat(xs), yi = splat(ys);
    V ax = zero(), ay = zero();
    std::int32_t tail[8];
    for (Index p = 0; p < count; p += 8) {
        // Dead lanes have dx = dy = 0, so they add exact zeros.
        const RowSlots slots = row_slots(x, j_of, p, count, xi, yi, tail);
        const V dx = slots.dx, dy = slots.dy;
        const V r2 = fmadd(dx, dx, mul(dy, dy));
        V fl = Shape<K>::df_over_r(r2, inverse_sqrt(r2), ihl);
        if constexpr (!UniformMass) fl = mul(row_masses(slots, m), fl);
        ax = fmadd(fl, dx, ax);
        ay = fmadd(fl, dy, ay);
    }
    return Vec2(reduce_add(ax), reduce_add(ay));
}
#endif
} // namespace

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
    [[maybe_unused]] typedef KernelShape<K> Shape;
    const Real* x = m_drop.positions().data();
    const Real* m = m_drop.mass().data();
    const Index n = m_drop.size();
    const Real ihs = m_kernel.inv_h(), ihl = m_kernel_long.inv_h();
    const Real ws = m_kernel.normalisation(), gs = m_kernel.normalisation() * ihs;
    const Real gl = 2 * m_p.alpha * m_kernel_long.normalisation() * ihl;
    const std::int32_t* vl_j = m_long_j.data();
    const std::int32_t* nb_j = m_short_j.data();
    Real *nb_dx = m_short_dx.data(), *nb_dy = m_short_dy.data(), *nb_w = m_short_w.data();
    Real *nb_gx = m_short_gx.data(), *nb_gy = m_short_gy.data(), *nb_heat = m_short_heat.data();
    const Real reg = m_p.heat_regulariser * m_p.h * m_p.h;
    [[maybe_unused]] const Real m0 = m[0];
    const bool uniform_mass = masses_uniform();
    const bool cohesive = mode.cohesive;
    if (mode.density) compute_volumes();
    const Index chunks = short_chunks();
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < chunks; ++c) {
        const Index i0 = c * kLanes, i1 = std::min(n, i0 + kLanes);
        const std::size_t base = chunk_base(c);
        const Index slots = chunk_slots(c);
        Real xi[kLanes], yi[kLanes];
        for (Index k = 0; k < kLanes; ++k) {
            const Index i = lane_particle(c, k);
            xi[k] = x[2 * i];
            yi[k] = x[2 * i + 1];
        }
#ifdef VDWDROP_PAIR_LANES
        const lanes::V xv = lanes::load(xi), yv = lanes::load(yi);
        const Real* u = m_drop.velocities().data();
        const Real* V_of = m_V.data();
        lanes::V uix = lanes::zero(), uiy = uix;
        if (mode.density) {
            Real ux[kLanes], uy[kLanes];
            for (Index k = 0; k < kLanes; ++k) {
                const Index i = lane_particle(c, k);
                ux[k] = u[2 * i];
                uy[k] = u[2 * i + 1];
            }
            uix = lanes::load(ux);
            uiy = lanes::load(uy);
        }
        const lanes::V zero = lanes::zero();
        RowSums sums{zero, zero, zero, zero, zero, zero, zero, zero};
        for (Index s = 0; s < slots; ++s) {
            const std::size_t row = base + static_cast<std::size_t>(s * kLanes);
            Real *dxo = nb_dx + row, *dyo = nb_dy + row, *wo = nb_w + row, *gxo = nb_gx + row, *gyo = nb_gy + row;
            Real* heo = nb_heat + row;
            const std::int32_t* js = nb_j + row;
            if (mode.density)
                mode.weights ? short_slot_lanes<K, true, true>(x, js, xv, yv, ws, gs, ihs, reg, dxo, dyo, wo, gxo, gyo, heo, V_of, u, uix, uiy, sums)
                             : short_slot_lanes<K, false, true>(x, js, xv, yv, ws, gs, ihs, reg, dxo, dyo, wo, gxo, gyo, heo, V_of, u, uix, uiy, sums);
            else
                mode.weights ? short_slot_lanes<K, true, false>(x, js, xv, yv, ws, gs, ihs, reg, dxo, dyo, wo, gxo, gyo, heo, V_of, u, uix, uiy, sums)
                             : short_slot_lanes<K, false, false>(x, js, xv, yv, ws, gs, ihs, reg, dxo, dyo, wo, gxo, gyo, heo, V_of, u, uix, uiy, sums);
        }
        if (mode.density) {
            alignas(64) Real a[4][kLanes], b[4][kLanes];
            lanes::store_aligned(a[0], sums.a00);
            lanes::store_aligned(a[1], sums.a01);
            lanes::store_aligned(a[2], sums.a10);
            lanes::store_aligned(a[3], sums.a11);
            lanes::store_aligned(b[0], sums.b00);
            lanes::store_aligned(b[1], sums.b01);
            lanes::store_aligned(b[2], sums.b10);
            lanes::store_aligned(b[3], sums.b11);
            for (Index k = 0; k < kLanes && i0 + k < n; ++k) {
                Mat2 A, B;
                A << a[0][k], a[1][k], a[2][k], a[3][k];
                B << b[0][k], b[1][k], b[2][k], b[3][k];
                finish_density_row(i0 + k, A, B);
            }
        }
#else
        // Two written-out loops (with and without W_ij) on purpose, as for the cohesive loops.
        // Each slot's data are a function of the pair alone, so their order does not matter.
        for (Index s = 0; s < slots; ++s) {
            const std::size_t row = base + static_cast<std::size_t>(s * kLanes);
            if (mode.weights) {
#pragma omp simd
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
                    nb_heat[p] = (dx * (f * dx) + dy * (f * dy)) / (r2 + reg);
                }
            } else {
#pragma omp simd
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
                    nb_heat[p] = (dx * (f * dx) + dy * (f * dy)) / (r2 + reg);
                }
            }
        }
#endif
#ifndef VDWDROP_PAIR_LANES
        // The chunk's pair data are in L1 now: its density terms cost no second sweep from memory.
        if (mode.density) density_rows(c);
#endif
        if (!cohesive) continue;
        for (Index i = i0; i < i1; ++i) {
            const Real xs = x[2 * i], ys = x[2 * i + 1];
            const Index lb = m_long_start[static_cast<std::size_t>(i)], le = m_long_start[static_cast<std::size_t>(i) + 1];
#ifdef VDWDROP_PAIR_LANES
            const Vec2 a = uniform_mass ? cohesive_row_lanes<K, true>(x, m, vl_j + lb, le - lb, xs, ys, ihl)
                                        : cohesive_row_lanes<K, false>(x, m, vl_j + lb, le - lb, xs, ys, ihl);
            const Real ax = a.x(), ay = a.y();
#else
            Real ax = 0, ay = 0;
            if (uniform_mass) {
                // The same sums with m_j = m_0 out of the gather (bitwise equal, as m_j == m_0). Two
                // written-out loops on purpose: a shared generic lambda compiled to other roundings.
#pragma omp simd reduction(+ : ax, ay)
                for (Index p = lb; p < le; ++p) {
                    const std::int32_t j = vl_j[p];
                    const Real dx = xs - x[2 * j], dy = ys - x[2 * j + 1];
                    const Real r2 = dx * dx + dy * dy;
                    const Real r = std::sqrt(r2);
                    const Real inv_r = r > 0 ? 1 / r : Real(0);
                    const Real fl = m0 * Shape::df(r * ihl) * inv_r;
                    ax += fl * dx;
                    ay += fl * dy;
                }
            } else {
#pragma omp simd reduction(+ : ax, ay)
                for (Index p = lb; p < le; ++p) {
                    const std::int32_t j = vl_j[p];
                    const Real dx = xs - x[2 * j], dy = ys - x[2 * j + 1];
                    const Real r2 = dx * dx + dy * dy;
                    const Real r = std::sqrt(r2);
                    const Real inv_r = r > 0 ? 1 / r : Real(0);
                    const Real fl = m[j] * Shape::df(r * ihl) * inv_r;
                    ax += fl * dx;
                    ay += fl * dy;
                }
            }
#endif
#ifdef VDWDROP_PAIR_LANES
            const Real scale = uniform_mass ? gl * m0 : gl;
#else
            const Real scale = gl;
#endif
            m_acoh(i, 0) = scale * ax;
            m_acoh(i, 1) = scale * ay;
        }
    }
}

Index Integrator::short_pairs() const
{
    // Pairs within 2h over the short list's real slots, at the current positions.
    if (m_short_chunk.empty()) return 0;
    const Real* x = m_drop.positions().data();
    const Real rs2 = m_kernel.support() * m_kernel.support();
    Index count = 0;
#pragma omp parallel for schedule(static) reduction(+ : count)
    for (Index i = 0; i < m_drop.size(); ++i)
        for (std::size_t p = short_first(i), pe = short_end(i); p < pe; p += kLanes) {
            const std::int32_t j = m_short_j[p];
            const Real dx = x[2 * i] - x[2 * j], dy = x[2 * i + 1] - x[2 * j + 1];
            count += dx * dx + dy * dy < rs2;
        }
    return count;
}

Index Integrator::long_pairs() const
{
    // Pairs within 2H over the long list, at the current positions.
    if (!m_long_valid) return 0;
    const Real* x = m_drop.positions().data();
    const Real rl2 = m_kernel_long.support() * m_kernel_long.support();
    Index count = 0;
#pragma omp parallel for schedule(static) reduction(+ : count)
    for (Index i = 0; i < m_drop.size(); ++i)
        for (Index p = m_long_start[static_cast<std::size_t>(i)]; p < m_long_start[static_cast<std::size_t>(i) + 1]; ++p) {
            const std::int32_t j = m_long_j[static_cast<std::size_t>(p)];
            const Real dx = x[2 * i] - x[2 * j], dy = x[2 * i + 1] - x[2 * j + 1];
            count += dx * dx + dy * dy < rl2;
        }
    return count;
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
