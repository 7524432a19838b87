//! \file Integrator.h
//! \brief Time integration of the modified SPH van der Waals model (physics.md sections 3-6).
#pragma once

#include "vdwdrop/CellList.h"
#include "vdwdrop/Drop.h"
#include "vdwdrop/Kernel.h"
#include "vdwdrop/Parameters.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdwdrop {

//! A run that failed numerically (NaN, density >= 1/b, negative temperature). The drop is left as
//! it was after the last good step.
class NumericalError : public std::runtime_error {
public:
    NumericalError(Index step, Index particle, std::string quantity, Real value, const std::string& what)
        : std::runtime_error(what), step(step), particle(particle), quantity(std::move(quantity)), value(value)
    {
    }
    Index step;           //!< the step that failed (1-based count of the step being taken)
    Index particle;       //!< the first failing particle
    std::string quantity; //!< "density", "temperature", "position", "velocity"
    Real value;           //!< its value
};

//! Energy budget, E = sum m (|u|^2 / 2 + eps) - a sum m rho^H (physics.md section 5).
struct Energy {
    Real kinetic = 0, thermal = 0, cohesive = 0, total = 0;
};

//! Time derivatives of the evolved fields at one state.
struct Derivatives {
    RowMatrixX2 acceleration; //!< du/dt (N x 2)
    VectorX density_rate;     //!< drho/dt
    VectorX temperature_rate; //!< dT/dt = (deps/dt) / c
};

//! Exact cohesive accelerations of the last two samples of a trajectory under multiple time
//! stepping (cohesive_every > 1); step < 0 marks an empty slot. Part of the integrator state for
//! bitwise restarts.
struct CohesiveHistory {
    Index last_step = -1;
    RowMatrixX2 last;
    Index previous_step = -1;
    RowMatrixX2 previous;
};

//! Wall-clock seconds spent in each phase since construction (or the last reset).
//! neighbours: Verlet-list rebuilds; pairs: the fused pass over the Verlet lists (short-range pair
//! data, each row's density/correction terms, cohesive force); density: the separate
//! density/correction pass after a Shepard filter inside an evaluation (predictor-corrector only);
//! force: short-range force pass.
struct PhaseTimes {
    double neighbours = 0, pairs = 0, density = 0, force = 0, integration = 0;
};

//! Advances a Drop in time. Holds a reference to the drop, which must outlive it.
/*! One evaluation of the derivatives, in this order:
    1. Verlet lists, each particle's neighbours sorted by index: the long one (r < 2H + skin)
       rebuilt from the cell list when some particle has moved more than skin/2 since its build,
       the short one (r < 2h + short_skin) from the long one when some particle has moved more
       than short_skin/2 since its build;
    2. pair pass over the Verlet lists: the short-range pair data (x_ij, grad_i W_ij, and W_ij
       when a Shepard filter needs them) and the cohesive acceleration 2 a sum_j m_j grad_i W^H_ij
       (r < 2H); in the same pass, chunk by chunk, the density/correction terms of 4. unless a
       Shepard filter comes in between;
    3. Shepard filter if due (predictor-corrector; the leapfrog filters at the end of the step):
       rho_i <- sum_j m_j W_ij / sum_j V_j W_ij;
    4. density/correction terms: A_i, L_i, (grad u)_i, stress S_i, P_i = S_i / rho_i^2;
    4b. with kgc_cohesive, the cohesive acceleration here instead of in 2., from the final
       densities: L^H_i, then 2 a sum_j m_j (L^H_i + L^H_j)/2 grad_i W^H_ij and its thermal-energy
       term (CohesiveCorrection.cc, scalar loops in slot order);
    5. force pass: short-range momentum, continuity, work and heat terms with G_ij = grad_i W_ij,
       or with KGC L_i grad_i W_ij (variational; pair force P_i L_i + P_j L_j) or
       (L_i + L_j)/2 grad_i W_ij (mean).
    With cohesive_every = k > 1 (multiple time stepping, leapfrog only), step 2 sums the cohesive
    force only at steps that are multiples of k and at the first evaluation of a trajectory; in
    between it is extrapolated linearly in the step number from the last two such samples,
    a(s) = a(s1) + (s - s1) (a(s1) - a(s0)) / (s1 - s0) (held at a(s1) while there is one sample).
    Each particle gathers over its neighbours in increasing index; no atomics. Results therefore do
    not depend on the thread count. The short list's skin and rebuilds do not change them either
    (its out-of-range slots add exact zeros to sums taken in slot order); the long list's change
    them at round-off, as its cohesive sums are vectorised over the slots.
*/
class Integrator {
public:
    Integrator(Drop& drop, Parameters params);

    //! Advance `steps` steps. On a numerical failure throws NumericalError with the drop restored
    //! to the last good step.
    void run(Index steps);

    const Parameters& parameters() const noexcept { return m_p; }
    const Kernel& kernel() const noexcept { return m_kernel; }
    const Kernel& cohesive_kernel() const noexcept { return m_kernel_long; }
    Drop& drop() noexcept { return m_drop; }

    //! Hold T at `temperature` (> 0) after every step, or switch the thermostat off.
    void set_thermostat(bool on, Real temperature);
    //! Velocity damping rate (>= 0).
    void set_damping(Real rate);

    Real time() const noexcept { return m_time; }
    Index step_count() const noexcept { return m_step; }
    //! Restore the clock (checkpoints). Invalidates cached derivatives.
    void set_clock(Real time, Index step);

    Energy energy() const;
    Vec2 momentum() const;
    //! Total angular momentum about the origin, sum m (x u_y - y u_x).
    Real angular_momentum() const;
    //! rho^H_i = sum_j m_j W^H_ij (self included), the density the cohesive energy uses.
    VectorX cohesive_density() const;
    //! Full vdW pressure p_i = rho k T / (1 - b rho) - a rho^2 with the evolved density.
    VectorX pressure() const;

    //! Pair virial of each particle, W_i = 1/2 sum_j x_ij (x) F_ij, with F_ij the force on i from j
    //! (short-range stress term m_i m_j (S_i/rho_i^2 + S_j/rho_j^2) G_ij, with variational KGC
    //! m_i m_j (S_i/rho_i^2 L_i + S_j/rho_j^2 L_j) grad_i W_ij, plus cohesive term
    //! 2 a m_i m_j grad_i W^H_ij, or with kgc_cohesive 2 a m_i m_j (L^H_i + L^H_j)/2 grad_i W^H_ij).
    //! The potential part of the virial stress: for a region of area A,
    //! P = (1/A) sum_i (m_i u_i (x) u_i + W_i); sum_i W_i = sum_i x_i (x) F_i. Evaluated at the
    //! current state.
    std::vector<Mat2> pair_virial();
    //! Method of planes: the force per unit length that the particles on the -n side of the line
    //! through `point` with unit normal `normal` exert on those on the +n side, through pairs whose
    //! connecting segment crosses the line within `half_length` of `point`. Equals P n for the
    //! potential part of the pressure tensor P (the kinetic flux, zero at rest, is not included);
    //! n . (P n) is the normal pressure there. Evaluated at the current state.
    Vec2 pressure_across(const Vec2& point, const Vec2& normal, Real half_length);

    //! Derivatives at the current state (evaluated on demand, or as restored by set_derivatives).
    const Derivatives& derivatives();
    //! The corrected velocity gradients (grad u)_i and correction matrices L_i at the current
    //! state. Diagnostic access for tests and analysis.
    const std::vector<Mat2>& velocity_gradient();
    const std::vector<Mat2>& correction_matrices();

    //! Cached derivatives valid for the current drop state? (False after the drop was changed.)
    bool derivatives_current() const;
    //! Install derivatives (checkpoint restore) as valid for the current drop state.
    void set_derivatives(const Derivatives& d);

    const PhaseTimes& phase_times() const noexcept { return m_times; }
    void reset_phase_times() noexcept { m_times = PhaseTimes(); }
    //! Pairs (i, j), counted once per direction, within 2h and 2H in the Verlet lists at the
    //! current positions (0 before the first evaluation); a sweep over the lists per call.
    Index short_pairs() const;
    Index long_pairs() const;
    //! Positions the Verlet lists were built at (empty before the first build); part of the
    //! integrator state for bitwise restarts.
    RowMatrixX2 verlet_reference() const;
    //! Rebuild the Verlet lists at these reference positions (empty: rebuild at the next step).
    void set_verlet_reference(const RowMatrixX2& reference);
    //! The floor any implementation of the model pays: one sweep over the current Verlet lists
    //! computing only distances and dW/dr (short and long), summed. Returns the sum (for the bench).
    Real bare_sweep() const;
    //! Multiple-time-stepping state (empty slots with cohesive_every = 1).
    const CohesiveHistory& cohesive_history() const noexcept { return m_coh; }
    //! Restore it (checkpoints); arrays must have one row per particle, steps be ordered.
    void set_cohesive_history(const CohesiveHistory& history);
    //! Verlet-list rebuilds since construction (long list; the short one with it and in between).
    Index list_rebuilds() const noexcept { return m_rebuilds; }
    Index short_list_rebuilds() const noexcept { return m_short_rebuilds; }

private:
    //! A Shepard filter inside an evaluation (predictor-corrector), and whether the pair pass
    //! keeps W_ij for a filter after it (leapfrog).
    enum class Filter : bool { Off, Before };
    enum class Weights : bool { Discard, Keep };
    //! Derivatives of the current state, which is the state after step `at_step` of a continuous
    //! trajectory (the cohesive schedule of multiple time stepping depends on it).
    void evaluate(Index at_step, Filter filter = Filter::Off, Weights weights = Weights::Discard);
    //! Short-range pair data and the density/correction terms (L_i, grad u_i, S_i/rho_i^2) of the
    //! current state, for the diagnostics: a step's evaluation leaves those of its predicted
    //! fields, and a restored integrator has none. Leaves the derivatives, the cohesive force and
    //! its history as they are, and the Verlet lists too while they cover the positions.
    void refresh_pair_state();
    //! Start a new trajectory: the next evaluation samples the cohesive force exactly.
    void reset_cohesive_history() noexcept;
    //! Multiple time stepping: record the exact m_acoh of a sampled step, or set m_acoh to the
    //! extrapolation from the last two samples.
    void schedule_cohesive(bool sampled, Index at_step);
    //! Calls f(i, j, x_ij, F_ij) for every ordered pair of the current lists with a nonzero force
    //! (F_ij: force on i from j, short-range and cohesive parts summed), serially.
    template <class F> void for_each_pair_force(F&& f);
    void update_verlet_list();
    //! Do the current lists still hold every pair within the supports at positions x?
    bool lists_cover(const RowMatrixX2& x) const;
    void build_verlet_lists(RowMatrixX2 reference);
    //! The short list from the long one, at positions x.
    void build_short_list(const RowMatrixX2& x);
    //! What a pair pass computes besides the short-range pair data x_ij and grad_i W_ij.
    struct PairPassMode {
        bool cohesive = true; //!< the cohesive acceleration (otherwise m_acoh is left as it is)
        bool weights = true;  //!< W_ij (the Shepard filter and the summation density use them)
        bool density = false; //!< each row's density/correction terms too (density_rows)
    };
    void pair_pass(PairPassMode mode);
    template <KernelType K> void pair_pass_impl(PairPassMode mode);
    template <KernelType K> Real bare_sweep_impl() const;
    void shepard_filter();
    //! The summation density rho_i = sum_j m_j W_ij from the pair data (normalised: divided by
    //! the kernel's volume sum over those densities).
    void sum_density(bool normalised);
    //! raw_i = sum_j m_j W_ij and V_i = m_i / raw_i from the pair data, and where asked their
    //! normalised density raw_i / sum_j V_j W_ij, capped where asked at max_j cap_j over i and its
    //! neighbours with W_ij > 0.
    void summed_density(VectorX& raw, std::vector<Real>& volume, VectorX* normalised, const VectorX* cap = nullptr);
    //! The interface relaxation's term of drho/dt (Parameters::interface_relaxation), after the
    //! force pass.
    void add_interface_relaxation();
    void density_pass();
    //! V_j = m_j / rho_j, once per particle for the density rows.
    void compute_volumes();
    //! A_i, L_i, (grad u)_i, S_i and P_i of the rows of short-list chunk c from their pair data
    //! (physics.md section 4).
    void density_rows(Index c);
    //! L_i, (grad u)_i and P_i of row i from its sums A_i and B_i.
    void finish_density_row(Index i, const Mat2& A, const Mat2& B);
    void force_pass();
    void cohesive_correction_matrices();
    void corrected_cohesive_force();
    template <KernelType K> void cohesive_correction_matrices_impl();
    template <KernelType K> void corrected_cohesive_force_impl();
    //! Are all masses equal? Then the passes use m_j = m_0 without a gather (bitwise the same).
    bool masses_uniform() const noexcept;
    //! rho^H of every particle from the long list (valid at the current positions), summed in
    //! SIMD lanes of kLanes rows, each row in its own order.
    void cohesive_density_lanes(Real* rhoH) const;
    template <KernelType K, bool UniformMass> void cohesive_density_rows(Index c, Real* rhoH) const;
    //! How the force pass applies L to grad_i W_ij: not at all, (L_i + L_j)/2, or each particle's own.
    enum class GradientForm { plain, mean, variational };
    //! The force-pass sums of the rows of short-list chunk c.
    template <GradientForm Form, bool UniformMass, bool Diffusion> void force_rows(Index c);
    void force_rows_dispatch(GradientForm form, bool uniform_mass, bool diffusion, Index c);
    void step_leapfrog();
    void step_predictor_corrector();
    void apply_controls();
    void check_state(const char* where) const;
    std::uint64_t state_hash() const;
    bool shepard_due() const noexcept;

    Drop& m_drop;
    Parameters m_p;
    Kernel m_kernel, m_kernel_long;
    Real m_time = 0;
    Index m_step = 0;
    Real m_inv_b;

    CellList m_cells;
    // Verlet lists (sorted by j): long r < 2H + skin (CSR), short r < 2h + short_skin, and the
    // positions each was built at. The short list is sliced ELLPACK: rows in chunks of kLanes,
    // slot s of row i at m_short_chunk[i / kLanes] + s kLanes + i % kLanes, a chunk as long as its
    // longest row (padding slots hold j = i: x_ii = 0 and grad W = 0, so they add exact zeros to
    // the lane sums; row-by-row loops visit only the row's m_short_len[i] slots). The passes over it
    // sum kLanes rows at once in SIMD lanes, each row's terms in its own slot order.
    static constexpr Index kLanes = 8;
    //! Slot 0 of short-list row i (slot s is kLanes * s further) and one past its last slot.
    std::size_t short_first(Index i) const noexcept
    {
        return static_cast<std::size_t>(m_short_chunk[static_cast<std::size_t>(i / kLanes)] + i % kLanes);
    }
    std::size_t short_end(Index i) const noexcept
    {
        return short_first(i) + static_cast<std::size_t>(kLanes * m_short_len[static_cast<std::size_t>(i)]);
    }
    Index short_chunks() const noexcept { return static_cast<Index>(m_short_chunk.size()) - 1; }
    //! Slot 0 of chunk c, and its length in slots per row (its longest row's).
    std::size_t chunk_base(Index c) const noexcept { return static_cast<std::size_t>(m_short_chunk[static_cast<std::size_t>(c)]); }
    Index chunk_slots(Index c) const noexcept
    {
        return (m_short_chunk[static_cast<std::size_t>(c) + 1] - m_short_chunk[static_cast<std::size_t>(c)]) / kLanes;
    }
    //! The particle of lane k of chunk c; lanes past the last particle read particle 0 (their
    //! slots hold j = 0 and they have no row).
    Index lane_particle(Index c, Index k) const noexcept
    {
        return c * kLanes + k < m_drop.size() ? c * kLanes + k : 0;
    }
    std::vector<Index> m_long_start, m_short_chunk, m_short_len;
    std::vector<std::int32_t> m_long_j, m_short_j;
    RowMatrixX2 m_long_x, m_short_x;
    std::vector<unsigned char> m_short_keep; //!< scratch of the short-list build
    std::vector<std::vector<std::int32_t>> m_row_buffers; //!< per-thread scratch of the long-list build
    Index m_short_rebuilds = 0;
    bool m_long_valid = false;
    Index m_rebuilds = 0;
    // Short-range pair data on the short Verlet list's slots: x_ij, W_ij, grad_i W_ij and the heat
    // term's factor (x_ij . grad_i W_ij) / (r^2 + eps h^2), all exactly zero for candidates at
    // r >= 2h, so the passes over them need no branch. With the pair lanes, a pass that fuses the
    // density rows leaves x_ij as it was: only density_pass reads it, after a pass that does not.
    std::vector<Real> m_short_dx, m_short_dy, m_short_w, m_short_gx, m_short_gy, m_short_heat;
    RowMatrixX2 m_acoh; //!< cohesive acceleration of the last evaluation (summed or extrapolated)
    CohesiveHistory m_coh;

    // Per-particle scratch of one evaluation.
    std::vector<Mat2> m_L, m_gradu;
    std::vector<Mat2> m_L_long;         //!< L^H_i of the corrected cohesive force (kgc_cohesive)
    std::vector<Real> m_cohesive_heat;  //!< its thermal-energy term deps_i/dt (kgc_cohesive)
    std::vector<Mat2> m_stress_rho2; //!< S_i / rho_i^2, the stress term of the momentum equation
    std::vector<Real> m_V;
    std::vector<Real> m_inv_rho; //!< 1 / rho_i for the force pass's heat term
    //! With the AVX2 lanes, the force pass reads its neighbours' data from one 64-byte record per
    //! particle, aligned to a cache line (force_records(), these fields), which it fills first.
    struct ForceRecord {
        static constexpr int P00 = 0, P10 = 1, P11 = 2, T = 3, inv_rho = 4, ux = 5, uy = 6, rho = 7;
    };
    std::vector<Real> m_force_record_storage;
    Real* force_records() noexcept
    {
        const auto address = reinterpret_cast<std::uintptr_t>(m_force_record_storage.data());
        return m_force_record_storage.data() + (64 - address % 64) % 64 / sizeof(Real);
    }
    VectorX m_raw_density; //!< plain sums of the normalised summation density (scratch)
    VectorX m_relax_target;            //!< rho^T of the interface relaxation (scratch)
    std::vector<Real> m_relax_volume;  //!< its m_i / raw_i (scratch)
    Derivatives m_d;
    RowMatrixX2 m_half_u; //!< leapfrog half-step fields
    VectorX m_half_rho, m_half_T;
    bool m_have_d = false;
    std::uint64_t m_d_hash = 0;

    PhaseTimes m_times;
};

} // namespace vdwdrop
