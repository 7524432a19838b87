//! \file module.cc
//! \brief The vdwdrop._core extension: collects the per-class exports.
#include "exports.h"

#include "vdwdrop/BuildInfo.h"

#include <pybind11/stl.h>

#ifndef VDWDROP_VERSION
#define VDWDROP_VERSION "0.0.0"
#endif

PYBIND11_MODULE(_core, m)
{
    m.doc() = "vdwdrop C++ core: kernels, neighbour search, particle state and the SPH integrator.";
    vdwdrop::detail::export_Kernel(m);
    vdwdrop::detail::export_Drop(m);
    vdwdrop::detail::export_Integrator(m);
    vdwdrop::detail::export_Neighbours(m);
    m.attr("__version__") = VDWDROP_VERSION;
    m.def("build_info", []() {
        const vdwdrop::BuildInfo b = vdwdrop::build_info();
        pybind11::dict d;
        d["version"] = b.version;
        d["compiler"] = b.compiler;
        d["flags"] = b.flags;
        d["pair_lanes"] = b.pair_lanes;
        return d;
    }, "Version, compiler, flags and pair arithmetic (\"AVX-512\", \"AVX2\" or \"portable\") the C++ core was built with.");
}
