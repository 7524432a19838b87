//! \file Integrator.cc
#include "vdwdrop/Integrator.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace vdwdrop {

namespace {
Parameters validated(Parameters p)
{
    p.validate();
    return p;
}

// Kernel gradient correction is blended out where the smaller eigenvalue of A_i (1 in the bulk)
// says the support is too one-sided to invert safely: full correction above kgc_full, none below
// kgc_none, linear in between (physics.md section 4).
Mat2 correction_from(const Mat2& A, Real kgc_none, Real kgc_full)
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

// FNV-1a over 64-bit words instead of bytes (eight times fewer multiplies): each step is a
// bijection of h, so a change in any one word changes the hash.
std::uint64_t fnv1a_words(std::uint64_t h, const Real* data, std::size_t count)
{
    for (std::size_t k = 0; k < count; ++k) {
        std::uint64_t word;
        std::memcpy(&word, data + k, sizeof word);
        h = (h ^ word) * 1099511628211ULL;
    }
    return h;
}

// Has some particle moved more than skin/2 from its reference position?
bool moved_beyond_half(const RowMatrixX2& x, const RowMatrixX2& reference, Real skin)
{
    const Real limit = 0.25 * skin * skin;
    for (Index i = 0; i < x.rows(); ++i)
        if ((x.row(i) - reference.row(i)).squaredNorm() > limit) return true;
    return false;
}

// Appends the distinct indices of `row` to `out` in increasing order (the canonical order of a
// Verlet row: sums do not depend on the cell layout). Where the row's index range spans no more
// 64-bit words than it has entries, it marks them in `bits` (all zero, and left so) and scans the
// words, which is cheaper than sorting; otherwise it sorts.
void append_in_index_order(std::vector<std::int32_t>& row, std::vector<std::uint64_t>& bits, std::vector<std::int32_t>& out)
{
    if (row.empty()) return;
    const auto [lo, hi] = std::minmax_element(row.begin(), row.end());
    const std::size_t first = static_cast<std::size_t>(*lo) / 64, last = static_cast<std::size_t>(*hi) / 64;
    if (last - first + 1 > row.size()) {
        std::sort(row.begin(), row.end());
        out.insert(out.end(), row.begin(), row.end());
        return;
    }
    for (const std::int32_t j : row) bits[static_cast<std::size_t>(j) / 64] |= std::uint64_t(1) << (j % 64);
    for (std::size_t w = first; w <= last; ++w) {
        std::uint64_t word = bits[w];
        bits[w] = 0;
        while (word != 0) {
            out.push_back(static_cast<std::int32_t>(64 * w + static_cast<std::size_t>(__builtin_ctzll(word))));
            word &= word - 1;
        }
    }
}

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
} // namespace

Integrator::Integrator(Drop& drop, Parameters params)
    : m_drop(drop), m_p(validated(std::move(params))), m_kernel(m_p.kernel, m_p.h),
      m_kernel_long(m_p.kernel, m_p.H), m_inv_b(1.0 / m_p.beta),
      m_cells(0.5 * (2 * m_p.H + m_p.skin), 2 * m_p.H + m_p.skin)
{
    if (drop.size() == 0) throw std::invalid_argument("drop: an Integrator needs at least one particle");
    drop.validate();
    drop.set_heat_capacity(m_p.heat_capacity());
    const Index n = drop.size();
    m_d.acceleration = RowMatrixX2::Zero(n, 2);
    m_d.density_rate = VectorX::Zero(n);
    m_d.temperature_rate = VectorX::Zero(n);
    m_L.assign(static_cast<std::size_t>(n), Mat2::Identity());
    m_gradu.assign(static_cast<std::size_t>(n), Mat2::Zero());
    m_P.assign(static_cast<std::size_t>(n), Mat2::Zero());

    m_acoh = RowMatrixX2::Zero(n, 2);
    if (m_p.summation_density() || drop.density_unset()) {
        // The density treatment's own density; an unset continuity density starts from the
        // normalised sum, which lifts the plain sum's deficit at the free surface in part
        // (docs/physics.md section 4).
        update_verlet_list();
        pair_pass(PairPassMode());
        sum_density(m_p.normalised_density());
    }
    for (Index i = 0; i < n; ++i) {
        if (drop.density()[i] >= m_inv_b) {
            std::ostringstream msg;
            msg << "density: particle " << i << " has " << drop.density()[i] << " >= 1/beta = " << m_inv_b
                << "; the van der Waals pressure needs density < 1/beta";
            throw std::invalid_argument(msg.str());
        }
    }
}

void Integrator::set_thermostat(bool on, Real temperature)
{
    Parameters p = m_p;
    p.thermostat_on = on;
    if (on) p.thermostat = temperature;
    p.validate();
    m_p = p;
}

void Integrator::set_damping(Real rate)
{
    Parameters p = m_p;
    p.damping = rate;
    p.validate();
    m_p = p;
}

void Integrator::set_clock(Real time, Index step)
{
    if (step < 0 || !std::isfinite(time)) throw std::invalid_argument("clock: step must be >= 0 and time finite");
    m_time = time;
    m_step = step;
}

bool Integrator::shepard_due() const noexcept
{
    return m_p.shepard_every > 0 && (m_step + 1) % m_p.shepard_every == 0;
}

std::uint64_t Integrator::state_hash() const
{
    std::uint64_t h = 1469598103934665603ULL;
    const Index n = m_drop.size();
    h = fnv1a_words(h, m_drop.positions().data(), static_cast<std::size_t>(2 * n));
    h = fnv1a_words(h, m_drop.velocities().data(), static_cast<std::size_t>(2 * n));
    h = fnv1a_words(h, m_drop.density().data(), static_cast<std::size_t>(n));
    h = fnv1a_words(h, m_drop.temperature().data(), static_cast<std::size_t>(n));
    h = fnv1a_words(h, m_drop.mass().data(), static_cast<std::size_t>(n));
    return h;
}

bool Integrator::derivatives_current() const { return m_have_d && m_d_hash == state_hash(); }

void Integrator::set_derivatives(const Derivatives& d)
{
    const Index n = m_drop.size();
    if (d.acceleration.rows() != n || d.density_rate.size() != n || d.temperature_rate.size() != n)
        throw std::invalid_argument("derivatives: arrays must have one row per particle");
    m_d = d;
    m_have_d = true;
    m_d_hash = state_hash();
}

const Derivatives& Integrator::derivatives()
{
    if (!derivatives_current()) {
        check_state("before evaluating derivatives");
        reset_cohesive_history();
        evaluate(false, m_step, false);
        m_d_hash = state_hash();
    }
    return m_d;
}

const std::vector<Mat2>& Integrator::velocity_gradient()
{
    derivatives();
    return m_gradu;
}

const std::vector<Mat2>& Integrator::correction_matrices()
{
    derivatives();
    return m_L;
}

void Integrator::update_verlet_list()
{
    const RowMatrixX2& x = m_drop.positions();
    if (!lists_cover(x)) {
        build_verlet_lists(RowMatrixX2(x));
        return;
    }
    // The short list holds every pair closer than 2h until some particle has moved more than
    // short_skin/2 from where it was built (and the long list, still valid, holds every pair
    // closer than 2h + short_skin <= 2H at those positions).
    if (moved_beyond_half(x, m_nb_x, m_p.short_list_skin())) build_short_list(x);
}

bool Integrator::lists_cover(const RowMatrixX2& x) const
{
    // Until some particle has moved more than skin/2 from where the lists were built, every pair
    // closer than 2H (2h) is in the long (short) list.
    return m_vl_valid && !moved_beyond_half(x, m_vl_x, m_p.skin);
}

RowMatrixX2 Integrator::verlet_reference() const { return m_vl_valid ? m_vl_x : RowMatrixX2(0, 2); }

void Integrator::set_verlet_reference(const RowMatrixX2& reference)
{
    if (reference.rows() == 0) {
        m_vl_valid = false;
        return;
    }
    if (reference.rows() != m_drop.size())
        throw std::invalid_argument("verlet reference: positions must have one row per particle");
    build_verlet_lists(reference);
}

void Integrator::build_verlet_lists(RowMatrixX2 reference)
{
    // The lists are a function of the reference positions alone, so restoring the reference
    // (checkpoints) restores the lists exactly.
    const RowMatrixX2& x = reference;
    const Index n = m_drop.size();
    const Real radius = 2 * m_p.H + m_p.skin;
    m_cells.build(x);
    m_vl_start.assign(static_cast<std::size_t>(n) + 1, 0);
    m_row_buffers.resize(static_cast<std::size_t>(omp_get_max_threads()));
#pragma omp parallel
    {
        // One cell search per row into this thread's buffer (its rows are a contiguous range of
        // i), then one copy into place once the row offsets are known.
        const Index t = omp_get_thread_num(), threads = omp_get_num_threads();
        const Index begin = n * t / threads, end = n * (t + 1) / threads;
        std::vector<std::int32_t>& buffer = m_row_buffers[static_cast<std::size_t>(t)];
        buffer.clear();
        std::vector<std::int32_t> row;
        std::vector<std::uint64_t> bits(static_cast<std::size_t>((n + 63) / 64), 0);
        for (Index i = begin; i < end; ++i) {
            row.clear();
            m_cells.append_neighbours(i, radius, row);
            append_in_index_order(row, bits, buffer);
            m_vl_start[static_cast<std::size_t>(i) + 1] = static_cast<Index>(row.size());
        }
#pragma omp barrier
#pragma omp single
        {
            for (Index i = 0; i < n; ++i) m_vl_start[static_cast<std::size_t>(i) + 1] += m_vl_start[static_cast<std::size_t>(i)];
            m_vl_j.resize(static_cast<std::size_t>(m_vl_start.back()));
        }
        std::copy(buffer.begin(), buffer.end(), m_vl_j.begin() + static_cast<std::ptrdiff_t>(m_vl_start[static_cast<std::size_t>(begin)]));
    }
    m_vl_x = std::move(reference);
    m_vl_valid = true;
    ++m_rebuilds;
    build_short_list(m_vl_x);
}

void Integrator::build_short_list(const RowMatrixX2& positions)
{
    // The long list's entries closer than 2h + short_skin, in its (increasing j) order. The test is
    // evaluated once per entry (flags), so that counting and filling cannot disagree.
    const Real* x = positions.data();
    const Index n = m_drop.size();
    const Real rs = 2 * m_p.h + m_p.short_list_skin(), rs2 = rs * rs;
    m_nb_keep.resize(m_vl_j.size());
    m_nb_len.assign(static_cast<std::size_t>(n), 0);
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        const Real xi = x[2 * i], yi = x[2 * i + 1];
        Index c = 0;
        for (Index p = m_vl_start[static_cast<std::size_t>(i)]; p < m_vl_start[static_cast<std::size_t>(i) + 1]; ++p) {
            const std::int32_t j = m_vl_j[static_cast<std::size_t>(p)];
            const Real dx = xi - x[2 * j], dy = yi - x[2 * j + 1];
            const bool keep = dx * dx + dy * dy < rs2;
            m_nb_keep[static_cast<std::size_t>(p)] = keep;
            c += keep;
        }
        m_nb_len[static_cast<std::size_t>(i)] = c;
    }
    const Index chunks = (n + kLanes - 1) / kLanes;
    m_nb_chunk.assign(static_cast<std::size_t>(chunks) + 1, 0);
    for (Index c = 0; c < chunks; ++c) {
        const auto first = m_nb_len.begin() + c * kLanes;
        const Index longest = *std::max_element(first, first + std::min(kLanes, n - c * kLanes));
        m_nb_chunk[static_cast<std::size_t>(c) + 1] = m_nb_chunk[static_cast<std::size_t>(c)] + longest * kLanes;
    }
    const std::size_t total = static_cast<std::size_t>(m_nb_chunk.back());
    m_nb_j.resize(total);
#pragma omp parallel
    {
        std::vector<std::int32_t> kept;
#pragma omp for schedule(static)
        for (Index c = 0; c < chunks; ++c) {
            const Index slots = chunk_slots(c);
            for (Index k = 0; k < kLanes; ++k) {
                // The row's kept entries, gathered without a branch per entry (the test is a
                // coin flip for a third of them), then its padding (j = i, or 0 in the lanes past
                // the last particle).
                const Index i = c * kLanes + k;
                std::size_t q = chunk_base(c) + static_cast<std::size_t>(k);
                Index len = 0;
                if (i < n) {
                    const Index lb = m_vl_start[static_cast<std::size_t>(i)], le = m_vl_start[static_cast<std::size_t>(i) + 1];
                    kept.resize(static_cast<std::size_t>(le - lb) + 1);
                    for (Index p = lb; p < le; ++p) {
                        kept[static_cast<std::size_t>(len)] = m_vl_j[static_cast<std::size_t>(p)];
                        len += m_nb_keep[static_cast<std::size_t>(p)];
                    }
                    for (Index e = 0; e < len; ++e, q += kLanes) m_nb_j[q] = kept[static_cast<std::size_t>(e)];
                }
                for (Index e = len; e < slots; ++e, q += kLanes) m_nb_j[q] = static_cast<std::int32_t>(lane_particle(c, k));
            }
        }
    }
    m_nb_dx.resize(total);
    m_nb_dy.resize(total);
    m_nb_w.resize(total);
    m_nb_gx.resize(total);
    m_nb_gy.resize(total);
    m_nb_x = positions;
    ++m_short_rebuilds;
}

bool Integrator::masses_uniform() const noexcept
{
    const Real* m = m_drop.mass().data();
    return std::all_of(m, m + m_drop.size(), [m0 = m[0]](Real v) { return v == m0; });
}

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
    const Real ws = m_kernel.alpha(), gs = m_kernel.alpha() * ihs;
    const Real gl = 2 * m_p.alpha * m_kernel_long.alpha() * ihl;
    const std::int32_t* vl_j = m_vl_j.data();
    const std::int32_t* nb_j = m_nb_j.data();
    Real *nb_dx = m_nb_dx.data(), *nb_dy = m_nb_dy.data(), *nb_w = m_nb_w.data();
    Real *nb_gx = m_nb_gx.data(), *nb_gy = m_nb_gy.data();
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
            len[k] = i0 + k < n ? m_nb_len[static_cast<std::size_t>(i)] : 0;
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
            const Index lb = m_vl_start[static_cast<std::size_t>(i)], le = m_vl_start[static_cast<std::size_t>(i) + 1];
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
    if (!m_vl_valid) return 0;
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
            const std::int32_t j = m_nb_j[p];
            const Real dx = xi - x[2 * j], dy = yi - x[2 * j + 1];
            s += Shape::df(std::sqrt(dx * dx + dy * dy) * ihs);
        }
        const Index lb = m_vl_start[static_cast<std::size_t>(i)], le = m_vl_start[static_cast<std::size_t>(i) + 1];
#pragma omp simd reduction(+ : s)
        for (Index p = lb; p < le; ++p) {
            const std::int32_t j = m_vl_j[static_cast<std::size_t>(p)];
            const Real dx = xi - x[2 * j], dy = yi - x[2 * j + 1];
            s += Shape::df(std::sqrt(dx * dx + dy * dy) * ihl);
        }
        total += s;
    }
    return total;
}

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
            const Index j = m_nb_j[q];
            const Real w = m_nb_w[q];
            num += m[j] * w;
            den += m[j] / rho_old[j] * w;
        }
        const Real w = s_full > 0 ? std::clamp((den - s_none) / (s_full - s_none), Real(0), Real(1)) : Real(1);
        rho[i] = w == 1 ? num / den : w * (num / den) + (1 - w) * rho_old[i];
    }
}

void Integrator::sum_density(bool normalised)
{
    // rho_i = sum_j m_j W_ij (self included); normalised: rho_i / s_i with
    // s_i = sum_j (m_j / rho_j) W_ij over those sums, the kernel's volume sum (1 with full support;
    // physics.md section 4).
    const Index n = m_drop.size();
    const VectorX& m = m_drop.mass();
    VectorX& rho = m_drop.density();
    const Real w0 = m_kernel.w(0);
    m_V.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        Real s = m[i] * w0;
        for (std::size_t q = short_first(i), e = short_end(i); q < e; q += kLanes) s += m[m_nb_j[q]] * m_nb_w[q];
        rho[i] = s;
        m_V[static_cast<std::size_t>(i)] = m[i] / s;
    }
    if (!normalised) return;
    // rho_i / s_i, with rho_i = m_i / V_i recomputed rather than kept, would round differently.
    m_raw_density = rho;
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        Real s = m_V[static_cast<std::size_t>(i)] * w0;
        for (std::size_t q = short_first(i), e = short_end(i); q < e; q += kLanes) s += m_V[static_cast<std::size_t>(m_nb_j[q])] * m_nb_w[q];
        rho[i] = m_raw_density[i] / s;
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
    const Real k = m_p.k, b = m_p.beta, eta = m_p.eta;
    const Real bulk = m_p.zeta - eta; // zeta - (2/d) eta with d = 2
    const Mat2 L = m_p.kgc ? correction_from(A, m_p.kgc_none, m_p.kgc_full) : Mat2::Identity();
    // Corrected velocity gradient (grad u)_i = B_i L_i^T (drho/dt comes in the force pass,
    // with the symmetric G_ij of the momentum equation).
    const Mat2 J = B * L.transpose();
    // tau = eta (J + J^T) + (zeta - eta) tr(J) I;  S = -p I + tau;  P = S / rho^2,
    // with the repulsive pressure p = rho k T / (1 - b rho) (physics.md section 3).
    const Real pr = rho[i] * k * T[i] / (1 - b * rho[i]);
    Mat2 S = eta * (J + J.transpose());
    const Real iso = bulk * J.trace() - pr;
    S(0, 0) += iso;
    S(1, 1) += iso;
    m_L[static_cast<std::size_t>(i)] = L;
    m_gradu[static_cast<std::size_t>(i)] = J;
    m_P[static_cast<std::size_t>(i)] = S / (rho[i] * rho[i]);
}

void Integrator::reset_cohesive_history() noexcept { m_coh = CohesiveHistory(); }

void Integrator::set_cohesive_history(const CohesiveHistory& history)
{
    const Index n = m_drop.size();
    const bool last_ok = history.last_step < 0 || history.last.rows() == n;
    const bool prev_ok = history.previous_step < 0 || (history.previous.rows() == n && history.last_step > history.previous_step);
    if (!last_ok || !prev_ok || (history.previous_step >= 0 && history.last_step < 0))
        throw std::invalid_argument("cohesive history: arrays must have one row per particle and the previous "
                                    "sample's step must precede the last one's");
    m_coh = history;
    if (m_coh.last_step < 0) m_coh.last.resize(0, 2);
    if (m_coh.previous_step < 0) m_coh.previous.resize(0, 2);
}

void Integrator::schedule_cohesive(bool sampled, Index at_step)
{
    if (sampled) {
        // m_acoh is the exact sum at at_step: it becomes the last sample.
        if (m_coh.last_step >= 0 && m_coh.last_step < at_step) {
            m_coh.previous_step = m_coh.last_step;
            std::swap(m_coh.previous, m_coh.last);
        }
        m_coh.last_step = at_step;
        m_coh.last = m_acoh;
    } else if (m_coh.previous_step >= 0) {
        // a(s) = a(s1) + (s - s1) (a(s1) - a(s0)) / (s1 - s0)
        const Real c = Real(at_step - m_coh.last_step) / Real(m_coh.last_step - m_coh.previous_step);
        m_acoh = m_coh.last + c * (m_coh.last - m_coh.previous);
    } else {
        m_acoh = m_coh.last;
    }
}

void Integrator::evaluate(bool shepard, Index at_step, bool weights)
{
    Clock clock;
    update_verlet_list();
    m_times.neighbours += clock.lap();
    const int every = m_p.cohesive_every;
    const bool sample = every == 1 || m_coh.last_step < 0 || at_step % every == 0;
    // Without a Shepard filter or a summed density in between, the density rows are fused into
    // the pair pass.
    const bool summed = m_p.summation_density();
    if (!shepard && !summed) check_state("in the derivative evaluation");
    pair_pass({sample, weights || shepard || summed, !shepard && !summed});
    if (every > 1) schedule_cohesive(sample, at_step);
    m_times.pairs += clock.lap();
    if (summed || shepard) {
        if (summed)
            sum_density(m_p.normalised_density());
        else
            shepard_filter();
        check_state("in the derivative evaluation");
        density_pass();
        m_times.density += clock.lap();
    }
    force_pass();
    m_times.force += clock.lap();
    m_have_d = true;
}

void Integrator::apply_controls()
{
    if (m_p.thermostat_on) m_drop.temperature().setConstant(m_p.thermostat);
    if (m_p.damping > 0) m_drop.velocities() *= std::exp(-m_p.damping * m_p.dt);
}

void Integrator::step_leapfrog()
{
    // Kick-drift-kick. The forces depend on u, rho and T as well as x, so they are evaluated at
    // the drifted positions with u, rho, T predicted to the full step (u* = u + dt du/dt, ...):
    // evaluating them at the half-step values instead makes the scheme first order.
    Clock clock;
    const Real half = 0.5 * m_p.dt;
    // A summed density is not integrated: each evaluation sets it from the positions.
    Drop& d = m_drop;
    const bool evolved = !m_p.summation_density();
    d.velocities() += half * m_d.acceleration;
    if (evolved) d.density() += half * m_d.density_rate;
    d.temperature() += half * m_d.temperature_rate;
    d.positions() += m_p.dt * d.velocities();
    m_half_u = d.velocities();
    m_half_rho = d.density();
    m_half_T = d.temperature();
    d.velocities() += half * m_d.acceleration;
    if (evolved) d.density() += half * m_d.density_rate;
    d.temperature() += half * m_d.temperature_rate;
    m_times.integration += clock.lap();
    // W_ij only when the Shepard filter at the end of the step needs them.
    evaluate(false, m_step + 1, shepard_due());
    clock.lap();
    d.velocities() = m_half_u + half * m_d.acceleration;
    if (evolved) d.density() = m_half_rho + half * m_d.density_rate;
    d.temperature() = m_half_T + half * m_d.temperature_rate;
    // The pair data are those of the final positions, so the Shepard filter can use them.
    if (shepard_due()) shepard_filter();
    apply_controls();
    m_times.integration += clock.lap();
}

void Integrator::step_predictor_corrector()
{
    // Heun: y* = y0 + dt f(y0);  y1 = y0 + dt/2 (f(y0) + f(y*)).
    Drop& d = m_drop;
    const bool evolved = !m_p.summation_density();
    evaluate(shepard_due(), m_step, false);
    Clock clock;
    const RowMatrixX2 x0 = d.positions(), u0 = d.velocities();
    const VectorX rho0 = d.density(), T0 = d.temperature();
    const Derivatives d0 = m_d;
    const Real dt = m_p.dt;
    d.positions() = x0 + dt * u0;
    d.velocities() = u0 + dt * d0.acceleration;
    if (evolved) d.density() = rho0 + dt * d0.density_rate;
    d.temperature() = T0 + dt * d0.temperature_rate;
    const RowMatrixX2 u_pred = d.velocities();
    m_times.integration += clock.lap();
    evaluate(false, m_step + 1, false);
    clock.lap();
    d.positions() = x0 + 0.5 * dt * (u0 + u_pred);
    d.velocities() = u0 + 0.5 * dt * (d0.acceleration + m_d.acceleration);
    if (evolved) d.density() = rho0 + 0.5 * dt * (d0.density_rate + m_d.density_rate);
    d.temperature() = T0 + 0.5 * dt * (d0.temperature_rate + m_d.temperature_rate);
    m_have_d = false; // the last evaluation was at the predictor, not at y1
    if (!evolved) {
        // The summed density of the new positions (the next step's evaluation sums it again).
        update_verlet_list();
        pair_pass({false, true, false});
        sum_density(m_p.normalised_density());
    }
    apply_controls();
    m_times.integration += clock.lap();
}

void Integrator::check_state(const char* where) const
{
    const Drop& d = m_drop;
    for (Index i = 0; i < d.size(); ++i) {
        const char* quantity = nullptr;
        Real value = 0;
        std::string limit;
        if (!std::isfinite(d.positions()(i, 0)) || !std::isfinite(d.positions()(i, 1))) {
            quantity = "position";
            value = std::isfinite(d.positions()(i, 0)) ? d.positions()(i, 1) : d.positions()(i, 0);
            limit = "must be finite";
        } else if (!std::isfinite(d.velocities()(i, 0)) || !std::isfinite(d.velocities()(i, 1))) {
            quantity = "velocity";
            value = std::isfinite(d.velocities()(i, 0)) ? d.velocities()(i, 1) : d.velocities()(i, 0);
            limit = "must be finite";
        } else if (!(d.density()[i] > 0) || !(d.density()[i] < m_inv_b)) {
            quantity = "density";
            value = d.density()[i];
            std::ostringstream s;
            s << "must lie in (0, 1/beta = " << m_inv_b << ")";
            limit = s.str();
        } else if (!(d.temperature()[i] >= 0) || !std::isfinite(d.temperature()[i])) {
            quantity = "temperature";
            value = d.temperature()[i];
            limit = "must be finite and >= 0";
        }
        if (quantity) {
            std::ostringstream msg;
            msg << "numerical failure at step " << m_step + 1 << " (t = " << m_time + m_p.dt << ") " << where
                << ": particle " << i << " " << quantity << " = " << value << " " << limit
                << "; the drop is left at step " << m_step << " (try a smaller dt or stronger damping)";
            throw NumericalError(m_step + 1, i, quantity, value, msg.str());
        }
    }
}

void Integrator::run(Index steps)
{
    if (steps < 0) {
        std::ostringstream msg;
        msg << "steps must be >= 0, got " << steps;
        throw std::invalid_argument(msg.str());
    }
    if (steps == 0) return;
    const bool leapfrog = m_p.scheme == "leapfrog";
    if (leapfrog && !derivatives_current()) {
        check_state("before the first step");
        reset_cohesive_history();
        evaluate(false, m_step, false);
    }
    Drop& d = m_drop;
    RowMatrixX2 bx, bu;
    VectorX brho, bT;
    Derivatives bd;
    CohesiveHistory bcoh;
    const bool mts = m_p.cohesive_every > 1;
    for (Index s = 0; s < steps; ++s) {
        bx = d.positions();
        bu = d.velocities();
        brho = d.density();
        bT = d.temperature();
        bd = m_d;
        if (mts) bcoh = m_coh;
        const bool had_d = m_have_d;
        try {
            if (leapfrog)
                step_leapfrog();
            else
                step_predictor_corrector();
            check_state("after the step");
        } catch (const NumericalError&) {
            d.positions() = bx;
            d.velocities() = bu;
            d.density() = brho;
            d.temperature() = bT;
            d.refresh_thermal_energy();
            m_d = bd;
            if (mts) m_coh = bcoh;
            m_have_d = had_d;
            m_d_hash = state_hash();
            throw;
        }
        ++m_step;
        m_time += m_p.dt;
    }
    d.refresh_thermal_energy();
    m_d_hash = state_hash();
}

template <class F> void Integrator::for_each_pair_force(F&& f)
{
    derivatives(); // pair data, L_i and P_i of the current state
    const RowMatrixX2& x = m_drop.positions();
    const VectorX& m = m_drop.mass();
    const Index n = m_drop.size();
    const Real gl = 2 * m_p.alpha;
    std::vector<Real> fx, fy;
    std::vector<std::int32_t> js;
    for (Index i = 0; i < n; ++i) {
        const std::size_t is = static_cast<std::size_t>(i);
        // Long list first (a superset of the short one, both sorted by j): cohesive part.
        const Index lb = m_vl_start[is], le = m_vl_start[is + 1];
        js.assign(m_vl_j.begin() + lb, m_vl_j.begin() + le);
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
            }
        }
        // Short-range part, merged into the long list's slots by j.
        std::size_t q = 0;
        for (std::size_t ps = short_first(i), pe = short_end(i); ps < pe; ps += kLanes) {
            const Index j = m_nb_j[ps];
            while (js[q] != j) ++q;
            Real Gx = m_nb_gx[ps], Gy = m_nb_gy[ps];
            if (m_p.kgc) {
                const Mat2 Lm = 0.5 * (m_L[is] + m_L[static_cast<std::size_t>(j)]);
                const Real gx = Gx, gy = Gy;
                Gx = Lm(0, 0) * gx + Lm(0, 1) * gy;
                Gy = Lm(1, 0) * gx + Lm(1, 1) * gy;
            }
            const Mat2 Pij = m_P[is] + m_P[static_cast<std::size_t>(j)];
            fx[q] += m[i] * m[j] * (Pij(0, 0) * Gx + Pij(0, 1) * Gy);
            fy[q] += m[i] * m[j] * (Pij(1, 0) * Gx + Pij(1, 1) * Gy);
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
        const Real rho = d.density()[i];
        p[i] = rho * m_p.k * d.temperature()[i] / (1 - m_p.beta * rho) - m_p.alpha * rho * rho;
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

} // namespace vdwdrop
