//! \file TimeStepping.cc
//! \brief Time stepping: leapfrog and predictor-corrector with rollback, multiple time stepping (physics.md section 6).
#include "vdwdrop/Integrator.h"
#include "vdwdrop/IntegratorDetail.h"

#include <cmath>
#include <sstream>

namespace vdwdrop {

using detail::Clock;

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
    evaluate(m_step + 1, Filter::Off, shepard_due() ? Weights::Keep : Weights::Discard);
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
    evaluate(m_step, shepard_due() ? Filter::Before : Filter::Off);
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
    evaluate(m_step + 1);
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
    // Every step passes: one parallel sweep says so; only a failure looks for the first bad particle.
    const Real* x = d.positions().data();
    const Real* u = d.velocities().data();
    const Real* rho = d.density().data();
    const Real* T = d.temperature().data();
    const Real inv_b = m_inv_b;
    bool sound = true;
#pragma omp parallel for schedule(static) reduction(&& : sound)
    for (Index i = 0; i < d.size(); ++i)
        sound = sound && std::isfinite(x[2 * i]) && std::isfinite(x[2 * i + 1]) && std::isfinite(u[2 * i]) &&
                std::isfinite(u[2 * i + 1]) && rho[i] > 0 && rho[i] < inv_b && T[i] >= 0 && std::isfinite(T[i]);
    if (sound) return;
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
        evaluate(m_step);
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


} // namespace vdwdrop
