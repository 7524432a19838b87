//! \file export_Kernel.cc
//! \brief Python binding of vdwdrop::Kernel.
#include "exports.h"

#include "vdwdrop/Kernel.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

namespace py = pybind11;
using namespace pybind11::literals;

namespace vdwdrop::detail {

void export_Kernel(py::module_& m)
{
    py::class_<Kernel>(m, "Kernel", R"pbdoc(
A 2D SPH smoothing kernel W(r, h) with support 2h.

Parameters
----------
name : str
    ``"hyperbolic"`` (Yang & Liu 2012): W = α(R³ − 6R + 6) for R < 1, α(2 − R)³ for 1 ≤ R < 2,
    α = 1/(3πh²); ``"cubic"`` (Monaghan & Lattanzio): α(1 − 1.5R² + 0.75R³), α/4 (2 − R)³,
    α = 10/(7πh²); ``"wendland_c2"``: α(1 − R/2)⁴(2R + 1), α = 7/(4πh²). R = r/h.
h : float
    Smoothing length (> 0), in reduced length units.
)pbdoc")
        .def(py::init<const std::string&, Real>(), "name"_a, "h"_a)
        .def("w", py::vectorize(&Kernel::w), "r"_a, "Kernel value W(r); r is a float or an array.")
        .def("dwdr", py::vectorize(&Kernel::dwdr), "r"_a,
             "Radial derivative dW/dr; r is a float or an array. grad_i W_ij = (x_ij / r) dW/dr.")
        .def_property_readonly("support", &Kernel::support, "Cut-off radius 2h.")
        .def_property_readonly("h", &Kernel::h, "Smoothing length.")
        .def_property_readonly("name", &Kernel::name, "Canonical kernel name.")
        .def_static("names", &Kernel::names, "Kernel names accepted by the constructor.")
        .def("__repr__", [](const Kernel& k) {
            return "Kernel('" + k.name() + "', h=" + py::repr(py::float_(k.h())).cast<std::string>() + ")";
        });
}

} // namespace vdwdrop::detail
