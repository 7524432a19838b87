//! \file Parameters.cc
#include "vdwdrop/Parameters.h"

#include "vdwdrop/Kernel.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vdwdrop {

namespace {
[[noreturn]] void reject(const char* name, Real value, const char* allowed)
{
    std::ostringstream msg;
    msg << "parameter '" << name << "' = " << value << " is not allowed; it must be " << allowed;
    throw std::invalid_argument(msg.str());
}
void positive(const char* name, Real v)
{
    if (!(v > 0) || !std::isfinite(v)) reject(name, v, "a finite number > 0");
}
void non_negative(const char* name, Real v)
{
    if (!(v >= 0) || !std::isfinite(v)) reject(name, v, "a finite number >= 0");
}
} // namespace

void Parameters::validate() const
{
    positive("dt", dt);
    Kernel::parse(kernel);
    positive("h", h);
    positive("H", H);
    if (H < h) {
        std::ostringstream msg;
        msg << "parameter 'H' = " << H << " is not allowed; it must be >= h = " << h;
        throw std::invalid_argument(msg.str());
    }
    non_negative("alpha", alpha);
    positive("beta", beta);
    positive("k", k);
    positive("xi", xi);
    non_negative("kappa", kappa);
    non_negative("eta", eta);
    non_negative("zeta", zeta);
    if (!(kgc_none >= 0) || !(kgc_none < kgc_full) || !std::isfinite(kgc_full)) {
        std::ostringstream msg;
        msg << "parameters 'kgc_none' = " << kgc_none << " and 'kgc_full' = " << kgc_full
            << " are not allowed; they must satisfy 0 <= kgc_none < kgc_full";
        throw std::invalid_argument(msg.str());
    }
    if (density != "continuity" && density != "summation" && density != "normalised_summation")
        throw std::invalid_argument("parameter 'density' = '" + density
                                    + "' is not allowed; it must be 'continuity', 'summation' or 'normalised_summation'");
    if (kgc_form != "mean" && kgc_form != "variational")
        throw std::invalid_argument("parameter 'kgc_form' = '" + kgc_form + "' is not allowed; it must be 'mean' or 'variational'");
    if (work != "own" && work != "symmetric")
        throw std::invalid_argument("parameter 'work' = '" + work + "' is not allowed; it must be 'own' or 'symmetric'");
    if (shepard_every < 0) reject("shepard_every", shepard_every, "an integer >= 0 (0 = off)");
    if (!(shepard_none >= 0) || !(shepard_full >= shepard_none) || !std::isfinite(shepard_full)
        || (shepard_full == shepard_none && shepard_full != 0)) {
        std::ostringstream msg;
        msg << "parameters 'shepard_none' = " << shepard_none << " and 'shepard_full' = " << shepard_full
            << " are not allowed; they must satisfy 0 <= shepard_none < shepard_full, or both be 0 (filter everywhere)";
        throw std::invalid_argument(msg.str());
    }
    non_negative("delta", delta);
    positive("delta_sound_speed", delta_sound_speed);
    if (summation_density() && (shepard_every > 0 || delta > 0)) {
        std::ostringstream msg;
        msg << "parameters 'shepard_every' = " << shepard_every << " and 'delta' = " << delta
            << " are not allowed with density '" << density
            << "'; they correct an evolved density and must be 0 unless density is 'continuity'";
        throw std::invalid_argument(msg.str());
    }
    if (!(interface_relaxation == 0 || interface_relaxation >= dt) || !std::isfinite(interface_relaxation)) {
        std::ostringstream msg;
        msg << "parameter 'interface_relaxation' = " << interface_relaxation
            << " is not allowed; it must be 0 (off) or a relaxation time >= dt = " << dt;
        throw std::invalid_argument(msg.str());
    }
    positive("interface_acceleration", interface_acceleration);
    if (thermostat_on) positive("thermostat", thermostat);
    non_negative("damping", damping);
    if (scheme != "leapfrog" && scheme != "predictor_corrector")
        throw std::invalid_argument("parameter 'scheme' = '" + scheme
                                    + "' is not allowed; it must be 'leapfrog' or 'predictor_corrector'");
    positive("heat_regulariser", heat_regulariser);
    non_negative("skin", skin);
    if (short_skin && (!(*short_skin >= 0) || !(*short_skin <= skin))) {
        std::ostringstream msg;
        msg << "parameter 'short_skin' = " << *short_skin << " is not allowed; it must lie in [0, skin = " << skin << "]";
        throw std::invalid_argument(msg.str());
    }
    if (cohesive_every < 1) reject("cohesive_every", cohesive_every, "an integer >= 1 (1 = every step)");
    if (cohesive_every > 1 && kgc_cohesive) {
        std::ostringstream msg;
        msg << "parameter 'cohesive_every' = " << cohesive_every
            << " is not allowed with kgc_cohesive; the corrected cohesive force is summed every step (cohesive_every = 1)";
        throw std::invalid_argument(msg.str());
    }
    if (cohesive_every > 1 && scheme != "leapfrog") {
        std::ostringstream msg;
        msg << "parameter 'cohesive_every' = " << cohesive_every
            << " is not allowed with scheme '" << scheme << "'; it must be 1 unless scheme is 'leapfrog'";
        throw std::invalid_argument(msg.str());
    }
}

} // namespace vdwdrop
