//! \file Types.h
//! \brief Scalar, vector and array aliases shared by the vdwdrop core (no Python here).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace vdwdrop {

using Real = double;
using Vec2 = Eigen::Matrix<Real, 2, 1>;
using Mat2 = Eigen::Matrix<Real, 2, 2>;
//! N x 2 particle arrays, row-major so that a C-ordered numpy (N, 2) array maps without copying.
using RowMatrixX2 = Eigen::Matrix<Real, Eigen::Dynamic, 2, Eigen::RowMajor>;
using VectorX = Eigen::Matrix<Real, Eigen::Dynamic, 1>;
using Index = std::int64_t;

} // namespace vdwdrop
