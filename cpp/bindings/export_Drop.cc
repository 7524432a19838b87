//! \file export_Drop.cc
//! \brief Python binding of vdwdrop::Drop; arrays are zero-copy numpy views.
#include "exports.h"

#include "arrays.h"
#include "vdwdrop/Drop.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

namespace py = pybind11;
using namespace pybind11::literals;

namespace vdwdrop::detail {

namespace {
template <class Get> auto rows2_property(Get get, const char* name)
{
    return [get, name](Drop& d, py::object value) { get(d) = to_rows2(value, name, d.size()); };
}
template <class Get> auto vector_property(Get get, const char* name)
{
    return [get, name](Drop& d, py::object value) { get(d) = to_vector(value, name, d.size()); };
}
} // namespace

void export_Drop(py::module_& m)
{
    py::class_<Drop>(m, "Drop", R"pbdoc(
The particle state of a 2D drop, in reduced units (m = 1, k = 1, lattice spacing 0.75).

Parameters
----------
positions : (N, 2) array_like of float
velocities : (N, 2) array_like of float, optional (default zero)
temperature : float or (N,) array_like, >= 0 (default 0.2)
mass : float or (N,) array_like, > 0 (default 1)
density : float or (N,) array_like, > 0, optional. When omitted the Integrator initialises it by
    summation, rho_i = sum_j m_j W_ij.

Attributes ``positions``, ``velocities`` (N, 2) and ``density``, ``temperature``, ``mass`` (N,)
are writable zero-copy views of the C++ state; ``thermal_energy`` (N,), eps = (xi k / 2) T, is a
read-only view refreshed by the Integrator. N is fixed once the drop exists.
)pbdoc")
        .def(py::init([](py::object positions, py::object velocities, py::object temperature,
                         py::object mass, py::object density) {
                 RowMatrixX2 x = to_rows2(positions, "positions", -1);
                 const Index n = x.rows();
                 RowMatrixX2 u = velocities.is_none() ? RowMatrixX2(RowMatrixX2::Zero(n, 2))
                                                      : to_rows2(velocities, "velocities", n);
                 VectorX rho = density.is_none() ? VectorX() : to_vector(density, "density", n);
                 return Drop(std::move(x), std::move(u), to_vector(temperature, "temperature", n),
                             to_vector(mass, "mass", n), std::move(rho));
             }),
             "positions"_a, "velocities"_a = py::none(), "temperature"_a = 0.2, "mass"_a = 1.0,
             "density"_a = py::none())
        .def_static("lattice", &Drop::lattice, "nx"_a, "ny"_a, "spacing"_a = 0.75, "temperature"_a = 0.2,
                    "mass"_a = 1.0, "An nx × ny square block of the given spacing centred at the origin, at rest.")
        .def("__len__", &Drop::size)
        .def("copy", [](const Drop& d) { return Drop(d); }, "An independent copy of the state.")
        .def("__copy__", [](const Drop& d) { return Drop(d); })
        .def("__deepcopy__", [](const Drop& d, py::dict) { return Drop(d); }, "memo"_a)
        .def_property("positions", py::cpp_function([](Drop& d) -> RowMatrixX2& { return d.positions(); },
                                                    py::return_value_policy::reference_internal),
                      rows2_property([](Drop& d) -> RowMatrixX2& { return d.positions(); }, "positions"),
                      "(N, 2) positions, a writable view.")
        .def_property("velocities", py::cpp_function([](Drop& d) -> RowMatrixX2& { return d.velocities(); },
                                                     py::return_value_policy::reference_internal),
                      rows2_property([](Drop& d) -> RowMatrixX2& { return d.velocities(); }, "velocities"),
                      "(N, 2) velocities, a writable view.")
        .def_property("density", py::cpp_function([](Drop& d) -> VectorX& { return d.density(); },
                                                  py::return_value_policy::reference_internal),
                      vector_property([](Drop& d) -> VectorX& { return d.density(); }, "density"),
                      "(N,) evolved (continuity) density, a writable view; NaN everywhere = not set.")
        .def_property("temperature", py::cpp_function([](Drop& d) -> VectorX& { return d.temperature(); },
                                                      py::return_value_policy::reference_internal),
                      vector_property([](Drop& d) -> VectorX& { return d.temperature(); }, "temperature"),
                      "(N,) temperatures T, a writable view.")
        .def_property("mass", py::cpp_function([](Drop& d) -> VectorX& { return d.mass(); },
                                               py::return_value_policy::reference_internal),
                      vector_property([](Drop& d) -> VectorX& { return d.mass(); }, "mass"),
                      "(N,) particle masses, a writable view.")
        .def_property_readonly("thermal_energy",
                               py::cpp_function([](const Drop& d) -> const VectorX& { return d.thermal_energy(); },
                                                py::return_value_policy::reference_internal),
                               "(N,) thermal energy per unit mass eps = (xi k / 2) T, a read-only view.")
        .def_property_readonly("heat_capacity", &Drop::heat_capacity, "c = xi k / 2 with eps = c T.")
        .def("validate", &Drop::validate, "Raise ValueError if any array holds an unphysical value.")
        .def("centre_of_mass", &Drop::centre_of_mass, "Mass-weighted centre of mass, shape (2,).")
        .def("deform", &Drop::deform, "aspect_ratio"_a, R"pbdoc(
Pure shear about the centre of mass (paper section 3.1): x' = x/(1+ε), y' = (1+ε) y, with
aspect ratio λ = a/b = (1+ε)² along y. Velocities are set to zero.
)pbdoc")
        .def("__repr__", [](const Drop& d) { return "<vdwdrop.Drop with " + std::to_string(d.size()) + " particles>"; });
}

} // namespace vdwdrop::detail
