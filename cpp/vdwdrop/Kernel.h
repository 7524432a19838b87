//! \file Kernel.h
//! \brief 2D SPH smoothing kernels W(r, h) with support 2h.
#pragma once

#include "vdwdrop/Types.h"

#include <string>
#include <vector>

namespace vdwdrop {

//! The kernel families vdwdrop offers. All have support radius 2h in 2D.
enum class KernelType { Hyperbolic, CubicSpline, WendlandC2 };

//! Dimensionless kernel shapes f(R) and f'(R) with W = alpha f(r/h), dW/dr = (alpha/h) f'(r/h).
//! Branch-free (selects, no jumps) and templated so that pair loops inline them with no dispatch.
template <KernelType K> struct KernelShape;

template <> struct KernelShape<KernelType::Hyperbolic> {
    //! f = R^3 - 6R + 6 (R < 1), (2 - R)^3 (1 <= R < 2)
    static Real f(Real R) noexcept
    {
        const Real s = 2 - R;
        const Real v = R < 1 ? (R * R - 6) * R + 6 : s * s * s;
        return R < 2 ? v : Real(0);
    }
    //! f' = 3R^2 - 6 (R < 1), -3 (2 - R)^2 (1 <= R < 2)
    static Real df(Real R) noexcept
    {
        const Real s = 2 - R;
        const Real v = R < 1 ? 3 * R * R - 6 : -3 * s * s;
        return R < 2 ? v : Real(0);
    }
};

template <> struct KernelShape<KernelType::CubicSpline> {
    //! f = 1 - 1.5R^2 + 0.75R^3 (R < 1), 0.25 (2 - R)^3 (1 <= R < 2)
    static Real f(Real R) noexcept
    {
        const Real s = 2 - R;
        const Real v = R < 1 ? 1 + R * R * (0.75 * R - 1.5) : 0.25 * s * s * s;
        return R < 2 ? v : Real(0);
    }
    //! f' = -3R + 2.25R^2 (R < 1), -0.75 (2 - R)^2 (1 <= R < 2)
    static Real df(Real R) noexcept
    {
        const Real s = 2 - R;
        const Real v = R < 1 ? R * (2.25 * R - 3) : -0.75 * s * s;
        return R < 2 ? v : Real(0);
    }
};

template <> struct KernelShape<KernelType::WendlandC2> {
    //! f = (1 - R/2)^4 (2R + 1) (R < 2)
    static Real f(Real R) noexcept
    {
        const Real t = 1 - 0.5 * R;
        const Real t2 = t * t;
        return R < 2 ? t2 * t2 * (2 * R + 1) : Real(0);
    }
    //! f' = -5R (1 - R/2)^3 (R < 2)
    static Real df(Real R) noexcept
    {
        const Real t = 1 - 0.5 * R;
        return R < 2 ? -5 * R * t * t * t : Real(0);
    }
};

//! A smoothing kernel W(r, h), its radial derivative dW/dr and its support radius.
/*! With R = r / h:
    - hyperbolic (Yang & Liu 2012), alpha = 1 / (3 pi h^2):
        W = alpha (R^3 - 6R + 6) for R < 1,  alpha (2 - R)^3 for 1 <= R < 2;
        dW/dr = (alpha / h)(3R^2 - 6) and -(3 alpha / h)(2 - R)^2. d2W/dr2 >= 0 everywhere.
    - cubic spline (Monaghan & Lattanzio), alpha = 10 / (7 pi h^2):
        W = alpha (1 - 1.5R^2 + 0.75R^3) for R < 1,  alpha 0.25 (2 - R)^3 for 1 <= R < 2.
    - Wendland C2, alpha = 7 / (4 pi h^2):  W = alpha (1 - R/2)^4 (2R + 1) for R < 2.
    The gradient is grad_i W_ij = (x_ij / r) dW/dr with x_ij = x_i - x_j.
*/
class Kernel {
public:
    //! \param type kernel family  \param h smoothing length (> 0)
    Kernel(KernelType type, Real h);
    //! Construct from a name: "hyperbolic", "cubic" (alias "cubic_spline") or "wendland_c2".
    Kernel(const std::string& name, Real h);

    //! Kernel value W(r).
    Real w(Real r) const noexcept
    {
        const Real R = r * m_inv_h;
        switch (m_type) {
        case KernelType::Hyperbolic: return m_alpha * KernelShape<KernelType::Hyperbolic>::f(R);
        case KernelType::CubicSpline: return m_alpha * KernelShape<KernelType::CubicSpline>::f(R);
        case KernelType::WendlandC2: return m_alpha * KernelShape<KernelType::WendlandC2>::f(R);
        }
        return 0;
    }

    //! Radial derivative dW/dr (not divided by r).
    Real dwdr(Real r) const noexcept
    {
        const Real R = r * m_inv_h;
        switch (m_type) {
        case KernelType::Hyperbolic: return m_alpha * m_inv_h * KernelShape<KernelType::Hyperbolic>::df(R);
        case KernelType::CubicSpline: return m_alpha * m_inv_h * KernelShape<KernelType::CubicSpline>::df(R);
        case KernelType::WendlandC2: return m_alpha * m_inv_h * KernelShape<KernelType::WendlandC2>::df(R);
        }
        return 0;
    }

    //! W = alpha f(r / h): the normalisation alpha and 1/h for templated pair loops.
    Real normalisation() const noexcept { return m_alpha; }
    Real inv_h() const noexcept { return m_inv_h; }

    //! Cut-off radius (2h): W and dW/dr vanish beyond it.
    Real support() const noexcept { return 2 * m_h; }
    Real h() const noexcept { return m_h; }
    KernelType type() const noexcept { return m_type; }
    //! Canonical name: "hyperbolic", "cubic" or "wendland_c2".
    std::string name() const;

    //! Names accepted by the string constructor.
    static std::vector<std::string> names();
    //! Parse a kernel name; throws std::invalid_argument listing the allowed names.
    static KernelType parse(const std::string& name);

private:
    KernelType m_type;
    Real m_h;
    Real m_inv_h;
    Real m_alpha;
};

} // namespace vdwdrop
