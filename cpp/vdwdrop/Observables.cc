//! \file Observables.cc
//! \brief Observables: energy, momenta, cohesive density, pressure, pair virial, method of planes (physics.md section 5).
#include "vdwdrop/Integrator.h"
#include "vdwdrop/IntegratorDetail.h"
#include "vdwdrop/PairLanes.h"

#include <cmath>

namespace vdwdrop {

using detail::mul_add;
using detail::corrected_gradient;
using detail::lane_shape;
using detail::stress_times;

template <class F> void Integrator::for_each_pair_force(F&& f)
{
    refresh_pair_state(); // pair data, L_i and P_i of the current state
    const RowMatrixX2& x = m_drop.positions();
    const VectorX& m = m_drop.mass();
    const Index n = m_drop.size();
    const Real gl = 2 * m_p.alpha;
    const bool variational = m_p.kgc && m_p.kgc_form == "variational";
    std::vector<Real> fx, fy;
    std::vector<std::int32_t> js;
    for (Index i = 0; i < n; ++i) {
        const std::size_t is = static_cast<std::size_t>(i);
        // Long list first (a superset of the short one, both sorted by j): cohesive part.
        const Index lb = m_long_start[is], le = m_long_start[is + 1];
        js.assign(m_long_j.begin() + lb, m_long_j.begin() + le);
        fx.assign(js.size(), 0);
        fy.assign(js.size(), 0);
        for (std::size_t q = 0; q < js.size(); ++q) {
            const Index j = js[q];
            const Real dx = x(i, 0) - x(j, 0), dy = x(i, 1) - x(j, 1);
            const Real r = std::sqrt(dx * dx + dy * dy);
            if (r > 0) {
                const Real c = gl * m[i] * m[j] * m_kernel_long.dwdr(r) / r;
                fx[q] = c * dx;
                fy[q] = c * dy;
                if (m_p.kgc_cohesive) {
                    // The corrected cohesive force's (L^H_i + L^H_j)/2 (CohesiveCorrection.cc).
                    const Vec2 corrected = 0.5 * (m_L_long[is] + m_L_long[static_cast<std::size_t>(j)]) * Vec2(fx[q], fy[q]);
                    fx[q] = corrected.x();
                    fy[q] = corrected.y();
                }
            }
        }
        // Short-range part, merged into the long list's slots by j.
        std::size_t q = 0;
        for (std::size_t ps = short_first(i), pe = short_end(i); ps < pe; ps += kLanes) {
            const Index j = m_short_j[ps];
            while (js[q] != j) ++q;
            Real Gx = m_short_gx[ps], Gy = m_short_gy[ps];
            const Mat2& Pi = m_stress_rho2[is];
            const Mat2& Pj = m_stress_rho2[static_cast<std::size_t>(j)];
            Real PGx, PGy;
            if (variational) {
                // The force pass's momentum term, m_i times its m_j (P_j L_j + P_i L_i) grad_i W_ij,
                // in the force pass's arithmetic.
                const Mat2& Li = m_L[is];
                const Mat2& Lj = m_L[static_cast<std::size_t>(j)];
                Real Lx, Ly, Hx, Hy, PiGx, PiGy;
                corrected_gradient(Li(0, 0), Li(1, 0), Li(0, 1), Li(1, 1), Gx, Gy, Lx, Ly);
                corrected_gradient(Lj(0, 0), Lj(1, 0), Lj(0, 1), Lj(1, 1), Gx, Gy, Hx, Hy);
                stress_times(Pi(0, 0), Pi(1, 0), Pi(0, 1), Pi(1, 1), Lx, Ly, PiGx, PiGy);
                stress_times(Pj(0, 0), Pj(1, 0), Pj(0, 1), Pj(1, 1), Hx, Hy, PGx, PGy);
                PGx += PiGx;
                PGy += PiGy;
            } else {
                if (m_p.kgc) {
                    const Mat2& Li = m_L[is];
                    const Mat2& Lj = m_L[static_cast<std::size_t>(j)];
                    const Real gx = Gx, gy = Gy;
                    corrected_gradient(0.5 * (Li(0, 0) + Lj(0, 0)), 0.5 * (Li(1, 0) + Lj(1, 0)), 0.5 * (Li(0, 1) + Lj(0, 1)),
                                       0.5 * (Li(1, 1) + Lj(1, 1)), gx, gy, Gx, Gy);
                }
                // The force pass's momentum term, m_i times its m_j (P_i + P_j) . G_ij.
                stress_times(Pi(0, 0) + Pj(0, 0), Pi(1, 0) + Pj(1, 0), Pi(0, 1) + Pj(0, 1), Pi(1, 1) + Pj(1, 1), Gx, Gy, PGx, PGy);
            }
            fx[q] += m[i] * (m[j] * PGx);
            fy[q] += m[i] * (m[j] * PGy);
        }
        for (std::size_t k = 0; k < js.size(); ++k) {
            if (fx[k] == 0 && fy[k] == 0) continue;
            const Index j = js[k];
            f(i, j, Vec2(x(i, 0) - x(j, 0), x(i, 1) - x(j, 1)), Vec2(fx[k], fy[k]));
        }
    }
}

std::vector<Mat2> Integrator::pair_virial()
{
    std::vector<Mat2> W(static_cast<std::size_t>(m_drop.size()), Mat2::Zero());
    for_each_pair_force([&](Index i, Index, const Vec2& xij, const Vec2& F) {
        W[static_cast<std::size_t>(i)] += 0.5 * xij * F.transpose();
    });
    return W;
}

Vec2 Integrator::pressure_across(const Vec2& point, const Vec2& normal, Real half_length)
{
    const Real len = normal.norm();
    if (!(len > 0) || !std::isfinite(len)) throw std::invalid_argument("normal: must be a nonzero finite vector");
    if (!(half_length > 0) || !std::isfinite(half_length))
        throw std::invalid_argument("half_length: must be > 0 and finite");
    if (!point.allFinite()) throw std::invalid_argument("point: must be finite");
    const Vec2 nrm = normal / len;
    const Vec2 tangent(-nrm.y(), nrm.x());
    const RowMatrixX2& x = m_drop.positions();
    Vec2 total = Vec2::Zero();
    for_each_pair_force([&](Index i, Index j, const Vec2& xij, const Vec2& F) {
        // i on the +n side, j on the -n side; the segment x_j -> x_i crosses the line at
        // s = t . (x_j - point) + (t . x_ij) * a with a = -n.(x_j - point) / n.x_ij.
        const Vec2 xi = x.row(i).transpose(), xj = x.row(j).transpose();
        const Real si = nrm.dot(xi - point), sj = nrm.dot(xj - point);
        if (!(si > 0 && sj <= 0)) return;
        const Real a = -sj / (si - sj);
        const Real s = tangent.dot(xj - point) + a * tangent.dot(xij);
        if (std::abs(s) < half_length) total += F;
    });
    return total / (2 * half_length);
}

VectorX Integrator::cohesive_density() const
{
    const Drop& d = m_drop;
    const Index n = d.size();
    const Real w0 = m_kernel_long.w(0);
    if (lists_cover(d.positions())) {
        // The long Verlet list still holds every pair closer than 2H: no cell list needed.
        VectorX rhoH(n);
        cohesive_density_lanes(rhoH.data());
        return rhoH;
    }
    CellList cells(m_kernel_long.support(), m_kernel_long.support());
    cells.build(d.positions());
    VectorX rhoH(n);
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        Real s = d.mass()[i] * w0;
        cells.for_each_neighbour(d.positions(), i, m_kernel_long.support(),
                                 [&](Index j, Real, Real, Real r2) { s += d.mass()[j] * m_kernel_long.w(std::sqrt(r2)); });
        rhoH[i] = s;
    }
    return rhoH;
}

VectorX Integrator::pressure() const
{
    const Drop& d = m_drop;
    VectorX p(d.size());
    for (Index i = 0; i < d.size(); ++i) {
        p[i] = m_p.vdw_pressure(d.density()[i], d.temperature()[i]);
    }
    return p;
}

Energy Integrator::energy() const
{
    const Drop& d = m_drop;
    const VectorX rhoH = cohesive_density();
    Energy e;
    const Real c = m_p.heat_capacity();
    for (Index i = 0; i < d.size(); ++i) {
        const Real m = d.mass()[i];
        e.kinetic += 0.5 * m * d.velocities().row(i).squaredNorm();
        e.thermal += m * c * d.temperature()[i];
        e.cohesive -= m_p.alpha * m * rhoH[i];
    }
    e.total = e.kinetic + e.thermal + e.cohesive;
    return e;
}

Vec2 Integrator::momentum() const
{
    Vec2 s = Vec2::Zero();
    for (Index i = 0; i < m_drop.size(); ++i) s += m_drop.mass()[i] * m_drop.velocities().row(i).transpose();
    return s;
}

Real Integrator::angular_momentum() const
{
    Real s = 0;
    const auto& x = m_drop.positions();
    const auto& u = m_drop.velocities();
    for (Index i = 0; i < m_drop.size(); ++i) s += m_drop.mass()[i] * (x(i, 0) * u(i, 1) - x(i, 1) * u(i, 0));
    return s;
}

#ifdef VDWDROP_PAIR_LANES
namespace {
//! sum_j m_j f(r_ij / H) over one long-list row, eight slots at a time with a masked tail (dead
//! lanes read particle i itself and are masked out of the sum), the partial sums added in a fixed tree.
template <KernelType K, bool UniformMass>
Real cohesive_shape_sum(const Real* x, const Real* m, const std::int32_t* j_of, Index count, Real xs, Real ys, Real inv_h) noexcept
{
    using namespace lanes;
    const V xi = splat(xs), yi = splat(ys);
    V sum = zero();
    std::int32_t tail[8];
    for (Index p = 0; p < count; p += 8) {
        const RowSlots slots = row_slots(x, j_of, p, count, xi, yi, tail);
        const V R = mul(sqrt(fmadd(slots.dx, slots.dx, mul(slots.dy, slots.dy))), splat(inv_h));
        const V mj = UniformMass ? splat(m[0]) : row_masses(slots, m);
        sum = fmadd_where(slots.live, mj, Shape<K>::f(R), sum);
    }
    return reduce_add(sum);
}
} // namespace
#endif

void Integrator::cohesive_density_lanes(Real* rhoH) const
{
    const bool uniform_mass = masses_uniform();
#ifdef VDWDROP_PAIR_LANES
    // rho^H_i = m_i W^H(0) + alpha_H sum_j m_j f(r_ij / H) over the long list (exact zeros beyond 2H).
    const Real* x = m_drop.positions().data();
    const Real* m = m_drop.mass().data();
    const Real norm = m_kernel_long.normalisation(), inv_h = m_kernel_long.inv_h(), w0 = m_kernel_long.w(0);
    const KernelType type = m_kernel_long.type();
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < m_drop.size(); ++i) {
        const Index lb = m_long_start[static_cast<std::size_t>(i)], le = m_long_start[static_cast<std::size_t>(i) + 1];
        const std::int32_t* j_of = m_long_j.data() + lb;
        const Real xs = x[2 * i], ys = x[2 * i + 1];
        Real s = 0;
        switch (type) {
        case KernelType::Hyperbolic:
            s = uniform_mass ? cohesive_shape_sum<KernelType::Hyperbolic, true>(x, m, j_of, le - lb, xs, ys, inv_h)
                             : cohesive_shape_sum<KernelType::Hyperbolic, false>(x, m, j_of, le - lb, xs, ys, inv_h);
            break;
        case KernelType::CubicSpline:
            s = uniform_mass ? cohesive_shape_sum<KernelType::CubicSpline, true>(x, m, j_of, le - lb, xs, ys, inv_h)
                             : cohesive_shape_sum<KernelType::CubicSpline, false>(x, m, j_of, le - lb, xs, ys, inv_h);
            break;
        case KernelType::WendlandC2:
            s = uniform_mass ? cohesive_shape_sum<KernelType::WendlandC2, true>(x, m, j_of, le - lb, xs, ys, inv_h)
                             : cohesive_shape_sum<KernelType::WendlandC2, false>(x, m, j_of, le - lb, xs, ys, inv_h);
            break;
        }
        rhoH[i] = m[i] * w0 + norm * s;
    }
    return;
#endif
    const Index chunks = (m_drop.size() + kLanes - 1) / kLanes;
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < chunks; ++c) {
        switch (m_kernel_long.type()) {
        case KernelType::Hyperbolic:
            uniform_mass ? cohesive_density_rows<KernelType::Hyperbolic, true>(c, rhoH)
                         : cohesive_density_rows<KernelType::Hyperbolic, false>(c, rhoH);
            break;
        case KernelType::CubicSpline:
            uniform_mass ? cohesive_density_rows<KernelType::CubicSpline, true>(c, rhoH)
                         : cohesive_density_rows<KernelType::CubicSpline, false>(c, rhoH);
            break;
        case KernelType::WendlandC2:
            uniform_mass ? cohesive_density_rows<KernelType::WendlandC2, true>(c, rhoH)
                         : cohesive_density_rows<KernelType::WendlandC2, false>(c, rhoH);
            break;
        }
    }
}

template <KernelType K, bool UniformMass> inline void Integrator::cohesive_density_rows(Index c, Real* rhoH) const
{
    // rho^H_i = m_i W^H(0) + sum_j m_j W^H_ij over the long list (exact zeros beyond 2H): rows
    // kLanes at once, one per lane, each in its own (increasing j) order; a lane past its row's
    // end reads its own particle and adds nothing.
    const Index n = m_drop.size();
    const Real* x = m_drop.positions().data();
    const Real* m = m_drop.mass().data();
    const std::int32_t* vl_j = m_long_j.data();
    const Real norm = m_kernel_long.normalisation(), inv_h = m_kernel_long.inv_h(), w0 = m_kernel_long.w(0);
    Real xi[kLanes], yi[kLanes], sum[kLanes];
    Index first[kLanes], len[kLanes], self[kLanes];
    Index longest = 0;
    for (Index k = 0; k < kLanes; ++k) {
        const bool row = c * kLanes + k < n;
        self[k] = lane_particle(c, k);
        first[k] = m_long_start[static_cast<std::size_t>(self[k])];
        len[k] = row ? m_long_start[static_cast<std::size_t>(self[k]) + 1] - first[k] : 0;
        longest = std::max(longest, len[k]);
        xi[k] = x[2 * self[k]];
        yi[k] = x[2 * self[k] + 1];
        sum[k] = m[self[k]] * w0;
    }
    for (Index s = 0; s < longest; ++s) {
#pragma omp simd
        for (Index k = 0; k < kLanes; ++k) {
            const bool active = s < len[k];
            const Index j = active ? vl_j[first[k] + s] : self[k];
            const Real dx = xi[k] - x[2 * j], dy = yi[k] - x[2 * j + 1];
            const Real w = norm * lane_shape<K>(std::sqrt(mul_add(dx, dx, dy * dy)) * inv_h);
            const Real mj = UniformMass ? m[0] : m[j];
            sum[k] = active ? mul_add(mj, w, sum[k]) : sum[k];
        }
    }
    for (Index k = 0; k < kLanes && c * kLanes + k < n; ++k) rhoH[c * kLanes + k] = sum[k];
}


} // namespace vdwdrop
