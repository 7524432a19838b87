//! \file arrays.h
//! \brief numpy -> Eigen conversions with shape checks that name the argument.
#pragma once

#include "vdwdrop/Types.h"

#include <pybind11/numpy.h>

#include <sstream>
#include <stdexcept>
#include <string>

namespace vdwdrop::detail {

inline std::string shape_of(const pybind11::array& a)
{
    std::ostringstream s;
    s << "(";
    for (pybind11::ssize_t d = 0; d < a.ndim(); ++d) s << (d ? ", " : "") << a.shape(d);
    s << (a.ndim() == 1 ? ",)" : ")");
    return s.str();
}

//! (N, 2) float array -> RowMatrixX2; n < 0 accepts any N.
inline RowMatrixX2 to_rows2(const pybind11::object& obj, const char* name, Index n)
{
    auto a = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>::ensure(obj);
    if (!a) throw std::invalid_argument(std::string(name) + " must be an array of floats");
    const bool empty_ok = a.ndim() == 1 && a.shape(0) == 0;
    if (!empty_ok && (a.ndim() != 2 || a.shape(1) != 2 || (n >= 0 && a.shape(0) != n))) {
        std::ostringstream msg;
        msg << name << " must have shape (" << (n >= 0 ? std::to_string(n) : std::string("N")) << ", 2), got "
            << shape_of(a);
        throw std::invalid_argument(msg.str());
    }
    const Index rows = empty_ok ? 0 : a.shape(0);
    RowMatrixX2 out(rows, 2);
    if (rows) std::copy(a.data(), a.data() + 2 * rows, out.data());
    return out;
}

//! Scalar or (n,) float array -> VectorX of length n.
inline VectorX to_vector(const pybind11::object& obj, const char* name, Index n)
{
    if (pybind11::isinstance<pybind11::float_>(obj) || pybind11::isinstance<pybind11::int_>(obj))
        return VectorX::Constant(n, obj.cast<double>());
    auto a = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>::ensure(obj);
    if (!a) throw std::invalid_argument(std::string(name) + " must be a float or an array of floats");
    if (a.ndim() == 0) return VectorX::Constant(n, *a.data());
    if (a.ndim() != 1 || a.shape(0) != n) {
        std::ostringstream msg;
        msg << name << " must be a float or have shape (" << n << ",), got " << shape_of(a);
        throw std::invalid_argument(msg.str());
    }
    VectorX out(n);
    std::copy(a.data(), a.data() + n, out.data());
    return out;
}

} // namespace vdwdrop::detail
