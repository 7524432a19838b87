//! \file Integrator.cc
//! \brief Construction, controls, the derivative cache and the order of one evaluation.
#include "vdwdrop/Integrator.h"
#include "vdwdrop/IntegratorDetail.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace vdwdrop {

using detail::Clock;

namespace {
Parameters validated(Parameters p)
{
    p.validate();
    return p;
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
    m_stress_rho2.assign(static_cast<std::size_t>(n), Mat2::Zero());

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
        evaluate(m_step);
        m_d_hash = state_hash();
    }
    return m_d;
}

const std::vector<Mat2>& Integrator::velocity_gradient()
{
    refresh_pair_state();
    return m_gradu;
}

const std::vector<Mat2>& Integrator::correction_matrices()
{
    refresh_pair_state();
    return m_L;
}

void Integrator::refresh_pair_state()
{
    check_state("before the pair diagnostics");
    if (!lists_cover(m_drop.positions())) update_verlet_list();
    const bool summed = m_p.summation_density();
    // The pair data are a function of the positions, so they come out as the step's evaluation
    // left them; a summed density likewise.
    pair_pass({false, summed, !summed});
    if (summed) {
        sum_density(m_p.normalised_density());
        density_pass();
    }
    if (m_p.kgc_cohesive) cohesive_correction_matrices();
}

bool Integrator::masses_uniform() const noexcept
{
    const Real* m = m_drop.mass().data();
    return std::all_of(m, m + m_drop.size(), [m0 = m[0]](Real v) { return v == m0; });
}

void Integrator::evaluate(Index at_step, Filter filter, Weights keep)
{
    const bool shepard = filter == Filter::Before, weights = keep == Weights::Keep;
    Clock clock;
    update_verlet_list();
    m_times.neighbours += clock.lap();
    const int every = m_p.cohesive_every;
    const bool sample = every == 1 || m_coh.last_step < 0 || at_step % every == 0;
    // Without a Shepard filter or a summed density in between, the density rows are fused into
    // the pair pass.
    const bool summed = m_p.summation_density();
    const bool relax = m_p.relaxes_interface();
    if (!shepard && !summed) check_state("in the derivative evaluation");
    // The corrected cohesive force (kgc_cohesive) needs the final densities: it comes after them.
    pair_pass({sample && !m_p.kgc_cohesive, weights || shepard || summed || relax, !shepard && !summed});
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
    if (m_p.kgc_cohesive) {
        corrected_cohesive_force();
        m_times.pairs += clock.lap();
    }
    force_pass();
    if (relax) add_interface_relaxation();
    m_times.force += clock.lap();
    m_have_d = true;
}


} // namespace vdwdrop
