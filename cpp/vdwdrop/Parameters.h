//! \file Parameters.h
//! \brief Every parameter of the modified SPH model, with its validation.
#pragma once

#include "vdwdrop/Types.h"

#include <algorithm>
#include <optional>
#include <string>

namespace vdwdrop {

//! Model and integration parameters in reduced units (m = 1, k = 1, d0 = 0.75).
//! Defaults are the paper's case (physics.md section 1).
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
    bool kgc = true;                   //!< kernel gradient correction on the short-range terms
    //! KGC is blended out near the surface by the smaller eigenvalue lambda of A_i (1 in the bulk):
    //! L_i = A_i^-1 for lambda >= kgc_full, I for lambda <= kgc_none, linear in between.
    Real kgc_none = 0.5;
    Real kgc_full = 0.75;
    int shepard_every = 20;            //!< Shepard density filter period in steps (0 = off)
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

    //! Heat capacity per unit mass c = xi k / 2, so that eps = c T.
    Real heat_capacity() const noexcept { return 0.5 * xi * k; }
    //! The short list's skin in use.
    Real short_list_skin() const noexcept { return short_skin ? *short_skin : std::min(Real(0.2), skin); }

    //! Throws std::invalid_argument naming the parameter, its value and what is allowed.
    void validate() const;
};

} // namespace vdwdrop
