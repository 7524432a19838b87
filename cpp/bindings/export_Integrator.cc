//! \file export_Integrator.cc
//! \brief Python binding of vdwdrop::Integrator and NumericalError.
#include "exports.h"

#include "arrays.h"
#include "vdwdrop/Integrator.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>

namespace py = pybind11;
using namespace pybind11::literals;

namespace vdwdrop::detail {

namespace {
py::array_t<double> matrices(const std::vector<Mat2>& mats)
{
    py::array_t<double> out({static_cast<py::ssize_t>(mats.size()), py::ssize_t(2), py::ssize_t(2)});
    auto v = out.mutable_unchecked<3>();
    for (std::size_t i = 0; i < mats.size(); ++i)
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) v(static_cast<py::ssize_t>(i), a, b) = mats[i](a, b);
    return out;
}

py::dict parameters_dict(const Parameters& p)
{
    py::dict d;
    d["dt"] = p.dt;
    d["kernel"] = p.kernel;
    d["h"] = p.h;
    d["H"] = p.H;
    d["alpha"] = p.alpha;
    d["beta"] = p.beta;
    d["k"] = p.k;
    d["xi"] = p.xi;
    d["kappa"] = p.kappa;
    d["eta"] = p.eta;
    d["zeta"] = p.zeta;
    d["kgc"] = p.kgc;
    d["kgc_none"] = p.kgc_none;
    d["kgc_full"] = p.kgc_full;
    d["kgc_cohesive"] = p.kgc_cohesive;
    d["kgc_form"] = p.kgc_form;
    d["skin"] = p.skin;
    d["density"] = p.density;
    d["work"] = p.work;
    d["shepard_every"] = p.shepard_every;
    d["shepard_none"] = p.shepard_none;
    d["shepard_full"] = p.shepard_full;
    d["delta"] = p.delta;
    d["delta_sound_speed"] = p.delta_sound_speed;
    d["interface_relaxation"] = p.interface_relaxation;
    d["interface_acceleration"] = p.interface_acceleration;
    d["relaxation_cap"] = p.relaxation_cap;
    d["thermostat"] = p.thermostat_on ? py::object(py::float_(p.thermostat)) : py::object(py::none());
    d["damping"] = p.damping;
    d["scheme"] = p.scheme;
    d["heat_regulariser"] = p.heat_regulariser;
    d["cohesive_every"] = p.cohesive_every;
    d["short_skin"] = p.short_list_skin();
    return d;
}
} // namespace

void export_Integrator(py::module_& m)
{
    PYBIND11_CONSTINIT static py::gil_safe_call_once_and_store<py::object> numerical_error;
    numerical_error.call_once_and_store_result([&]() {
        return py::object(py::exception<NumericalError>(m, "NumericalError", PyExc_RuntimeError));
    });
    m.attr("NumericalError").attr("__doc__") =
        "A run failed numerically (NaN, density >= 1/beta, negative temperature). Attributes step, "
        "particle, quantity, value; the drop is left at the last good step.";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const NumericalError& e) {
            py::object type = numerical_error.get_stored();
            py::object inst = type(e.what());
            inst.attr("step") = e.step;
            inst.attr("particle") = e.particle;
            inst.attr("quantity") = e.quantity;
            inst.attr("value") = e.value;
            PyErr_SetObject(type.ptr(), inst.ptr());
        }
    });

    const Parameters defaults;
    m.def("default_parameters", [defaults]() { return parameters_dict(defaults); },
          "The model's defaults (Parameters), as a dict of the Integrator's keyword names.");

    py::class_<Integrator>(m, "Integrator", R"pbdoc(
Advances a Drop with the modified SPH van der Waals model (physics.md sections 3-6).

Parameters (reduced units; every default is Parameters' own, the same as `vdwdrop run`'s)
----------
drop : Drop
dt : float > 0, time step (0.005)
kernel : "hyperbolic" | "cubic" | "wendland_c2"
h : float > 0, short smoothing length (1.35, support 2h)
H : float >= h, cohesive smoothing length (2.7, support 2H)
alpha, beta : vdW attraction ā >= 0 and excluded volume b̄ > 0 (2, 0.5)
k, xi : Boltzmann constant per mass and degrees of freedom (1, 2)
kappa, eta, zeta : heat conductivity, shear and bulk viscosity (5, 1, 0.1), >= 0
kgc : kernel gradient correction on the short-range terms (True, the paper's scheme; False: the
    plain sums, whose shear rigidity raises small oscillations' damping; docs/validation.md)
density : "continuity" (evolved by the continuity equation, the default), "summation"
    (ρ_i = Σ_j m_j W_ij at every evaluation) or "normalised_summation" (that sum divided by
    Σ_j (m_j/ρ_j) W_ij over those sums). An unset continuity density starts normalised.
work : "own" (dε_i/dt work term with particle i's own stress, the default) or "symmetric"
    (half of each pair's work to each particle); both conserve energy exactly
shepard_every : Shepard density filter period in steps, 0 = off (0; continuity only)
shepard_none, shepard_full : Shepard blend by the kernel's volume sum s_i: none for
    s_i <= shepard_none, full for s_i >= shepard_full (both 0: filter everywhere)
delta, delta_sound_speed : δ-SPH density diffusion δ h c0 (δ = 0: off; c0 = 12; continuity only)
interface_relaxation : relaxation time τ >= dt, or 0 (off; a summed density has none): dρ_i/dt gains
    w_i (ρ^T_i − ρ_i)/τ, ρ^T the normalised summation density of the positions ρ^N (capped:
    relaxation_cap), w_i = min(1, |a^coh_i| / interface_acceleration) with a^coh_i the cohesive
    acceleration (zero in the bulk, inwards within 2H of the surface) (0.3; with KGC and the
    continuity density it stops a motion that otherwise grows beneath the surface: docs/validation.md)
interface_acceleration : |a^coh| > 0 at which that weight reaches 1 (0.04)
relaxation_cap : cap that target at the densest continuity density within 2h of i, self
    included, ρ^T_i = min(ρ^N_i, max_j ρ_j): the relaxation makes no new density maximum (True)
thermostat : None or a temperature > 0 held after every step (equilibration)
damping : velocity damping rate >= 0, u ← u exp(−damping dt) each step (equilibration)
scheme : "leapfrog" (kick-drift-kick) or "predictor_corrector" (Heun, two evaluations a step)
heat_regulariser : ε in the heat-conduction denominator r² + ε h² (0.01)
kgc_cohesive : kernel gradient correction on the cohesive force too, with L^H from the long
    kernel and the same blend; its work beside the plain gradient's goes into the thermal energy,
    so the total energy stays conserved (False; requires cohesive_every = 1)
kgc_form : "variational" (Bonet & Lok, the default: each particle's own L_i ∇_iW_ij; pair
    force m_j (P_i L_i + P_j L_j) ∇_iW_ij, dρ_i/dt = Σ_j m_j u_ij · L_i ∇_iW_ij; no torque where
    fully corrected) or "mean" (G_ij = (L_i + L_j)/2 ∇_iW_ij in every pair term); kgc_cohesive's
    term is of the mean form with either
kgc_none, kgc_full : KGC blend by the smaller eigenvalue λ of A_i: none for λ <= kgc_none, full
    for λ >= kgc_full, linear between (0.5, 0.75)
skin : skin of the long (2H) Verlet list (0.4); speed, and results at round-off (its cohesive sums are vectorised over the slots)
short_skin : None or the skin of the short (2h) Verlet list, in [0, skin] (None: min(0.2, skin));
    speed only, results do not depend on it
cohesive_every : int >= 1, multiple time stepping (1, exact): the cohesive force is summed every
    this many steps and extrapolated linearly in between (leapfrog only)
)pbdoc")
        .def(py::init([](Drop& drop, Real dt, const std::string& kernel, Real h, Real H, Real alpha, Real beta,
                         Real k, Real xi, Real kappa, Real eta, Real zeta, bool kgc, int shepard_every,
                         std::optional<Real> thermostat, Real damping, const std::string& scheme,
                         Real heat_regulariser, Real kgc_none, Real kgc_full, Real skin, int cohesive_every, std::optional<Real> short_skin,
                         const std::string& density, const std::string& work, Real shepard_none, Real shepard_full, Real delta, Real delta_sound_speed,
                         bool kgc_cohesive, const std::string& kgc_form, Real interface_relaxation,
                         Real interface_acceleration, bool relaxation_cap) {
                 Parameters p;
                 p.dt = dt;
                 p.kernel = kernel;
                 p.h = h;
                 p.H = H;
                 p.alpha = alpha;
                 p.beta = beta;
                 p.k = k;
                 p.xi = xi;
                 p.kappa = kappa;
                 p.eta = eta;
                 p.zeta = zeta;
                 p.kgc = kgc;
                 p.shepard_every = shepard_every;
                 p.thermostat_on = thermostat.has_value();
                 if (thermostat) p.thermostat = *thermostat;
                 p.damping = damping;
                 p.scheme = scheme;
                 p.heat_regulariser = heat_regulariser;
                 p.kgc_none = kgc_none;
                 p.kgc_full = kgc_full;
                 p.skin = skin;
                 p.cohesive_every = cohesive_every;
                 p.short_skin = short_skin;
                 p.density = density;
                 p.work = work;
                 p.shepard_none = shepard_none;
                 p.shepard_full = shepard_full;
                 p.delta = delta;
                 p.delta_sound_speed = delta_sound_speed;
                 p.kgc_cohesive = kgc_cohesive;
                 p.kgc_form = kgc_form;
                 p.interface_relaxation = interface_relaxation;
                 p.interface_acceleration = interface_acceleration;
                 p.relaxation_cap = relaxation_cap;
                 return new Integrator(drop, p);
             }),
             // Every default is Parameters' own (one table: config.py reads them from default_parameters()).
             "drop"_a, py::kw_only(), "dt"_a = defaults.dt, "kernel"_a = defaults.kernel, "h"_a = defaults.h,
             "H"_a = defaults.H, "alpha"_a = defaults.alpha, "beta"_a = defaults.beta, "k"_a = defaults.k,
             "xi"_a = defaults.xi, "kappa"_a = defaults.kappa, "eta"_a = defaults.eta, "zeta"_a = defaults.zeta,
             "kgc"_a = defaults.kgc, "shepard_every"_a = defaults.shepard_every, "thermostat"_a = py::none(),
             "damping"_a = defaults.damping, "scheme"_a = defaults.scheme, "heat_regulariser"_a = defaults.heat_regulariser,
             "kgc_none"_a = defaults.kgc_none, "kgc_full"_a = defaults.kgc_full, "skin"_a = defaults.skin,
             "cohesive_every"_a = defaults.cohesive_every, "short_skin"_a = py::none(), "density"_a = defaults.density, "work"_a = defaults.work,
             "shepard_none"_a = defaults.shepard_none, "shepard_full"_a = defaults.shepard_full,
             "delta"_a = defaults.delta, "delta_sound_speed"_a = defaults.delta_sound_speed,
             "kgc_cohesive"_a = defaults.kgc_cohesive, "kgc_form"_a = defaults.kgc_form,
             "interface_relaxation"_a = defaults.interface_relaxation,
             "interface_acceleration"_a = defaults.interface_acceleration,
             "relaxation_cap"_a = defaults.relaxation_cap, py::keep_alive<1, 2>())
        .def("run", &Integrator::run, "steps"_a, py::call_guard<py::gil_scoped_release>(), R"pbdoc(
Advance ``steps`` steps (releases the GIL). On a numerical failure raises NumericalError naming
the step, the particle and the quantity; the drop is left at the last good step.
)pbdoc")
        .def_property_readonly("drop", &Integrator::drop, py::return_value_policy::reference_internal)
        .def_property_readonly("time", &Integrator::time, "Simulated time.")
        .def_property_readonly("step_count", &Integrator::step_count, "Steps taken.")
        .def_property_readonly("dt", [](const Integrator& i) { return i.parameters().dt; })
        .def_property_readonly("parameters", [](const Integrator& i) { return parameters_dict(i.parameters()); },
                               "Every model parameter, as a dict of the constructor's keyword names.")
        .def_property_readonly("kernel", &Integrator::kernel, py::return_value_policy::copy)
        .def_property_readonly("cohesive_kernel", &Integrator::cohesive_kernel, py::return_value_policy::copy)
        .def_property(
            "thermostat",
            [](const Integrator& i) -> std::optional<Real> {
                return i.parameters().thermostat_on ? std::optional<Real>(i.parameters().thermostat) : std::nullopt;
            },
            [](Integrator& i, std::optional<Real> t) { i.set_thermostat(t.has_value(), t.value_or(0.0)); },
            "None, or the temperature held after every step.")
        .def_property(
            "damping", [](const Integrator& i) { return i.parameters().damping; }, &Integrator::set_damping,
            "Velocity damping rate.")
        .def("set_clock", &Integrator::set_clock, "time"_a, "step"_a, "Set the time and step count (restarts).")
        .def(
            "energy",
            [](const Integrator& i) {
                const Energy e = i.energy();
                py::dict d;
                d["kinetic"] = e.kinetic;
                d["thermal"] = e.thermal;
                d["cohesive"] = e.cohesive;
                d["total"] = e.total;
                return d;
            },
            R"pbdoc(Energy budget: kinetic Σ m|u|²/2, thermal Σ m ε, cohesive −ā Σ m ρᴴ, and their total.)pbdoc")
        .def("momentum", &Integrator::momentum, "Total linear momentum Σ m u, shape (2,).")
        .def("angular_momentum", &Integrator::angular_momentum, "Σ m (x u_y − y u_x) about the origin.")
        .def("cohesive_density", &Integrator::cohesive_density, "ρᴴ_i = Σ_j m_j Wᴴ_ij (self included), (N,).")
        .def("pressure", &Integrator::pressure, "Full vdW pressure ρkT/(1 − b̄ρ) − āρ², (N,).")
        .def("velocity_gradient", [](Integrator& i) { return matrices(i.velocity_gradient()); },
             "Corrected velocity gradients (∇u)_i[k, l] = ∂u_k/∂x_l, (N, 2, 2).")
        .def("correction_matrices", [](Integrator& i) { return matrices(i.correction_matrices()); },
             "Kernel gradient correction matrices L_i (identity where blended out), (N, 2, 2).")
        .def("pair_virial", [](Integrator& i) { return matrices(i.pair_virial()); },
             R"pbdoc(Pair virial W_i = ½ Σ_j x_ij ⊗ F_ij of each particle, (N, 2, 2).

F_ij is the force on i from j (short-range stress plus cohesive term). Over a region of area A the
pressure tensor is P = (Σ_i m_i u_i ⊗ u_i + W_i) / A; Σ_i W_i = Σ_i x_i ⊗ F_i.)pbdoc")
        .def(
            "pressure_across",
            [](Integrator& i, const Vec2& point, const Vec2& normal, Real half_length) {
                return Vec2(i.pressure_across(point, normal, half_length));
            },
            "point"_a, "normal"_a, "half_length"_a, R"pbdoc(Method of planes: P·n across a segment, shape (2,).

The force per unit length that the particles on the −n side of the line through ``point`` (normal
``normal``) exert on those on the +n side through the pairs crossing it within ``half_length`` of
``point``. n·(P·n) is the normal pressure there (potential part; the kinetic flux vanishes at rest).)pbdoc")
        .def(
            "derivatives",
            [](Integrator& i) {
                const Derivatives& d = i.derivatives();
                return py::make_tuple(RowMatrixX2(d.acceleration), VectorX(d.density_rate), VectorX(d.temperature_rate));
            },
            "(du/dt, drho/dt, dT/dt) at the current state (copies).")
        .def(
            "set_derivatives",
            [](Integrator& i, py::object acc, py::object drho, py::object dT) {
                const Index n = i.drop().size();
                Derivatives d;
                d.acceleration = to_rows2(acc, "acceleration", n);
                d.density_rate = to_vector(drho, "density_rate", n);
                d.temperature_rate = to_vector(dT, "temperature_rate", n);
                i.set_derivatives(d);
            },
            "acceleration"_a, "density_rate"_a, "temperature_rate"_a,
            "Install derivatives as current for the present state (checkpoint restore).")
        .def_property_readonly("derivatives_current", &Integrator::derivatives_current)
        .def_property(
            "verlet_reference", &Integrator::verlet_reference,
            [](Integrator& i, py::object x) {
                const bool none = x.is_none() || py::len(x) == 0;
                i.set_verlet_reference(none ? RowMatrixX2(0, 2) : to_rows2(x, "verlet_reference", i.drop().size()));
            },
            "(N, 2) positions the Verlet lists were built at ((0, 2) before the first build); with the "
            "drop, the clock and the derivatives it restores a run bitwise.")
        .def_property(
            "cohesive_history",
            [](const Integrator& i) {
                const CohesiveHistory& h = i.cohesive_history();
                return py::make_tuple(h.last_step, RowMatrixX2(h.last), h.previous_step, RowMatrixX2(h.previous));
            },
            [](Integrator& i, py::tuple t) {
                if (py::len(t) != 4)
                    throw std::invalid_argument("cohesive_history: a tuple (last_step, last, previous_step, previous)");
                CohesiveHistory h;
                const Index n = i.drop().size();
                h.last_step = t[0].cast<Index>();
                h.previous_step = t[2].cast<Index>();
                if (h.last_step >= 0) h.last = to_rows2(t[1], "cohesive_history last", n);
                if (h.previous_step >= 0) h.previous = to_rows2(t[3], "cohesive_history previous", n);
                i.set_cohesive_history(h);
            },
            "Multiple time stepping state (last_step, last, previous_step, previous): the exact cohesive "
            "accelerations (N, 2) of the last two samples, step -1 for an empty slot. Part of the state "
            "that restores a run with cohesive_every > 1 bitwise.")
        .def_property_readonly("list_rebuilds", &Integrator::list_rebuilds)
        .def_property_readonly("short_list_rebuilds", &Integrator::short_list_rebuilds)
        .def_property_readonly("short_pairs", &Integrator::short_pairs)
        .def_property_readonly("long_pairs", &Integrator::long_pairs)
        .def("phase_times", [](const Integrator& i) {
            const PhaseTimes& t = i.phase_times();
            py::dict d;
            d["neighbours"] = t.neighbours;
            d["density"] = t.density;
            d["force"] = t.force;
            d["pairs"] = t.pairs;
            d["integration"] = t.integration;
            return d;
        }, "Wall seconds spent in each phase.");
}

} // namespace vdwdrop::detail
