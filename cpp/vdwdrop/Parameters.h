//! \file Parameters.h
//! \brief Every parameter of the modified SPH model, with its validation.
#pragma once

#include "vdwdrop/Types.h"

#include <algorithm>
#include <optional>
#include <string>

namespace vdwdrop {

//! Model and integration parameters in reduced units (m = 1, k = 1, d0 = 0.75).
//! Defaults are the paper's case (docs/physics.md section 1) with the density treatment and work
//! pairing chosen by measurement (docs/validation.md). This struct is the one table of defaults:
//! the Python binding and vdwdrop.config read theirs from it.
struct Parameters {
    Real dt = 0.005;                   //!< time step
    std::string kernel = "hyperbolic"; //!< kernel family for both h and H
    Real h = 1.35;                     //!< short smoothing length (support 2h)
    Real H = 2.7;                      //!< long (cohesive) smoothing length, H >= h
    Real alpha = 2.0;                  //!< vdW attraction a
    Real beta = 0.5;                   //!< vdW excluded volume b (density < 1/b)
    Real k = 1.0;                      //!< Boltzmann constant per unit mass
    Real xi = 2.0;                     //!< degrees of freedom
    Real kappa = 5.0;                  //!< heat conductivity
    Real eta = 1.0;                    //!< shear viscosity
    Real zeta = 0.1;                   //!< bulk viscosity
    bool kgc = true;                   //!< kernel gradient correction on the short-range terms (the paper's)
    //! KGC is blended out near the surface by the smaller eigenvalue lambda of A_i (1 in the bulk):
    //! L_i = A_i^-1 for lambda >= kgc_full, I for lambda <= kgc_none, linear in between.
    Real kgc_none = 0.5;
    Real kgc_full = 0.75;
    //! How the corrected gradient enters each pair's terms (g = grad_i W_ij, P = S/rho^2):
    //! "variational" (Bonet & Lok 1999): each particle's own L_i g, du_i/dt = sum_j m_j (P_i L_i
    //! + P_j L_j) g, drho_i/dt = sum_j m_j u_ij . L_i g, whose torque vanishes for a fully
    //! corrected particle at uniform density; "mean": G_ij = (L_i + L_j)/2 g in every term, whose
    //! torque does not, so a condensing drop spins up (docs/validation.md). kgc_cohesive's
    //! cohesive term is always of the mean form.
    std::string kgc_form = "variational";
    //! Kernel gradient correction on the cohesive force too: 2 a sum_j m_j (L^H_i + L^H_j)/2
    //! grad_i W^H_ij with L^H_i from the long kernel (same blend), its work beside the plain
    //! gradient's put into the thermal energy so that the total energy stays conserved.
    bool kgc_cohesive = false;
    //! Density treatment: "continuity" (evolved by the continuity equation, with the optional
    //! Shepard filter and density diffusion below), "summation" (rho_i = sum_j m_j W_ij at every
    //! evaluation) or "normalised_summation" (that sum divided by sum_j (m_j / rho_j) W_ij with the
    //! summed rho_j, so that the truncated support at the free surface does not lower it).
    std::string density = "continuity";
    int shepard_every = 0;             //!< Shepard density filter period in steps (0 = off; continuity only)
    //! Shepard filter blend by the kernel's volume sum s_i = sum_j V_j W_ij (1 with full support):
    //! full filter for s_i >= shepard_full, none for s_i <= shepard_none, linear between. Both 0:
    //! every particle filtered.
    Real shepard_none = 0.0;
    Real shepard_full = 0.0;
    //! delta-SPH density diffusion (Molteni & Colagrossi), continuity only: drho_i/dt gains
    //! delta h c0 sum_j 2 (rho_j - rho_i) (x_ji . grad_i W_ij) / (r^2 + eps h^2) V_j (0 = off).
    Real delta = 0.0;
    Real delta_sound_speed = 12.0; //!< c0 of the density diffusion
    //! Interface relaxation of the continuity density (a summed density, the positions' own, has
    //! none): drho_i/dt gains w_i (rho^T_i - rho_i) / tau with
    //! tau = interface_relaxation (0 = off), rho^T the normalised summation density of the
    //! positions rho^N (capped: relaxation_cap) and w_i = min(1, |a^coh_i| / interface_acceleration), a^coh_i the cohesive
    //! acceleration, which vanishes in the bulk by symmetry and points inwards within 2H of the
    //! surface. The interface's density then follows its positions; the bulk keeps the continuity
    //! equation (physics.md section 4).
    Real interface_relaxation = 0.3;
    Real interface_acceleration = 0.04; //!< |a^coh| at which the interface weight reaches 1
    //! Cap the relaxation's target at the densest continuity density around i, self included:
    //! target min(rho^N_i, max_j rho_j) over j within 2h. A sheared arrangement's kernel sums rise
    //! though its areas do not; the cap keeps the relaxation from making a new density maximum,
    //! and it leaves a drop whose density is its positions' normalised sum as it is.
    bool relaxation_cap = true;
    //! Pairing of the thermal energy's work term with the pair force: "own" (particle i's stress
    //! only, the first law with the continuity rate; a particle's pressure work then scales with
    //! its own pressure, so it cannot cool below zero on its neighbours' account) or "symmetric"
    //! (half of the pair's work to each).
    std::string work = "own";
    bool thermostat_on = false;        //!< hold every temperature at `thermostat`
    Real thermostat = 0.2;             //!< thermostat temperature (used when thermostat_on)
    Real damping = 0.0;                //!< velocity damping rate: u <- u exp(-damping dt) each step
    std::string scheme = "leapfrog";   //!< "leapfrog" (kick-drift-kick) or "predictor_corrector"
    Real heat_regulariser = 0.01;      //!< eps in r^2 + eps h^2 of the heat-conduction denominator
    Real skin = 0.4;                   //!< skin of the long (2H) Verlet list: speed, and results at round-off
    //! Skin of the short (2h) Verlet list, rebuilt from the long one; speed only, <= skin.
    //! Unset: min(0.2, skin).
    std::optional<Real> short_skin;
    //! Multiple time stepping: the cohesive force is summed every `cohesive_every` steps and
    //! extrapolated linearly in between (1 = every step, the exact scheme; leapfrog only).
    int cohesive_every = 1;

    //! The repulsive part of the van der Waals pressure, rho k T / (1 - b rho) (physics.md section 3).
    Real repulsive_pressure(Real rho, Real T) const noexcept { return rho * k * T / (1 - beta * rho); }
    //! The full van der Waals pressure p = rho k T / (1 - b rho) - a rho^2.
    Real vdw_pressure(Real rho, Real T) const noexcept { return repulsive_pressure(rho, T) - alpha * rho * rho; }
    //! Heat capacity per unit mass c = xi k / 2, so that eps = c T.
    Real heat_capacity() const noexcept { return 0.5 * xi * k; }
    //! Is the density a function of the positions (a summation treatment)?
    bool summation_density() const noexcept { return density != "continuity"; }
    //! Does the interface relaxation act (on a continuity density)?
    bool relaxes_interface() const noexcept { return interface_relaxation > 0 && !summation_density(); }
    //! Is a summed density normalised? (An unset continuity density starts normalised too.)
    bool normalised_density() const noexcept { return density != "summation"; }
    //! The short list's skin in use.
    Real short_list_skin() const noexcept { return short_skin ? *short_skin : std::min(Real(0.2), skin); }

    //! Throws std::invalid_argument naming the parameter, its value and what is allowed.
    void validate() const;
};

} // namespace vdwdrop
