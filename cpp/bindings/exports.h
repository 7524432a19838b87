//! \file exports.h
//! \brief One export function per bound class, collected by module.cc.
#pragma once

#include <pybind11/pybind11.h>

namespace vdwdrop::detail {
void export_Kernel(pybind11::module_& m);
void export_Drop(pybind11::module_& m);
void export_Integrator(pybind11::module_& m);
void export_Neighbours(pybind11::module_& m);
} // namespace vdwdrop::detail
