//! \file Drop.cc
#include "vdwdrop/Drop.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace vdwdrop {

namespace {
[[noreturn]] void bad(const std::string& what, Index i, Real value, const std::string& allowed)
{
    std::ostringstream msg;
    msg << what << ": particle " << i << " has " << value << "; " << allowed;
    throw std::invalid_argument(msg.str());
}
} // namespace

Drop::Drop(RowMatrixX2 positions, RowMatrixX2 velocities, VectorX temperature, VectorX mass,
           VectorX density)
    : m_x(std::move(positions)), m_u(std::move(velocities)), m_rho(std::move(density)),
      m_T(std::move(temperature)), m_m(std::move(mass))
{
    const Index n = m_x.rows();
    auto check_len = [n](const char* name, Index len) {
        if (len != n) {
            std::ostringstream msg;
            msg << name << " has " << len << " rows but positions has " << n;
            throw std::invalid_argument(msg.str());
        }
    };
    check_len("velocities", m_u.rows());
    check_len("temperature", m_T.size());
    check_len("mass", m_m.size());
    if (m_rho.size() == 0) m_rho = VectorX::Constant(n, std::numeric_limits<Real>::quiet_NaN());
    check_len("density", m_rho.size());
    validate();
    refresh_thermal_energy();
}

Drop Drop::lattice(Index nx, Index ny, Real spacing, Real temperature, Real mass)
{
    if (nx <= 0 || ny <= 0) throw std::invalid_argument("lattice: nx and ny must be >= 1");
    if (!(spacing > 0) || !std::isfinite(spacing))
        throw std::invalid_argument("lattice: spacing must be a finite number > 0");
    if (!(temperature >= 0) || !std::isfinite(temperature))
        throw std::invalid_argument("lattice: temperature must be a finite number >= 0");
    if (!(mass > 0) || !std::isfinite(mass))
        throw std::invalid_argument("lattice: mass must be a finite number > 0");
    const Index n = nx * ny;
    RowMatrixX2 x(n, 2);
    for (Index iy = 0; iy < ny; ++iy)
        for (Index ix = 0; ix < nx; ++ix) {
            const Index i = iy * nx + ix;
            x(i, 0) = (static_cast<Real>(ix) - 0.5 * static_cast<Real>(nx - 1)) * spacing;
            x(i, 1) = (static_cast<Real>(iy) - 0.5 * static_cast<Real>(ny - 1)) * spacing;
        }
    return Drop(std::move(x), RowMatrixX2::Zero(n, 2), VectorX::Constant(n, temperature),
                VectorX::Constant(n, mass), VectorX());
}

void Drop::set_heat_capacity(Real c)
{
    if (!(c > 0) || !std::isfinite(c))
        throw std::invalid_argument("heat capacity xi*k/2 must be a finite number > 0");
    m_heat_capacity = c;
    refresh_thermal_energy();
}

void Drop::refresh_thermal_energy() { m_eps = m_heat_capacity * m_T; }

bool Drop::density_unset() const
{
    for (Index i = 0; i < m_rho.size(); ++i)
        if (!std::isnan(m_rho[i])) return false;
    return true;
}

void Drop::validate() const
{
    const bool unset = density_unset();
    for (Index i = 0; i < size(); ++i) {
        if (!std::isfinite(m_x(i, 0)) || !std::isfinite(m_x(i, 1)))
            bad("positions", i, std::isfinite(m_x(i, 0)) ? m_x(i, 1) : m_x(i, 0), "positions must be finite");
        if (!std::isfinite(m_u(i, 0)) || !std::isfinite(m_u(i, 1)))
            bad("velocities", i, std::isfinite(m_u(i, 0)) ? m_u(i, 1) : m_u(i, 0), "velocities must be finite");
        if (!(m_T[i] >= 0) || !std::isfinite(m_T[i]))
            bad("temperature", i, m_T[i], "temperature must be finite and >= 0");
        if (!(m_m[i] > 0) || !std::isfinite(m_m[i])) bad("mass", i, m_m[i], "mass must be finite and > 0");
        if (!unset && (!(m_rho[i] > 0) || !std::isfinite(m_rho[i])))
            bad("density", i, m_rho[i], "density must be finite and > 0 (or NaN everywhere for 'not set')");
    }
}

Vec2 Drop::centre_of_mass() const
{
    Vec2 s = Vec2::Zero();
    Real mt = 0;
    for (Index i = 0; i < size(); ++i) {
        s += m_m[i] * m_x.row(i).transpose();
        mt += m_m[i];
    }
    return mt > 0 ? Vec2(s / mt) : Vec2::Zero();
}

void Drop::deform(Real aspect_ratio)
{
    if (!(aspect_ratio > 0) || !std::isfinite(aspect_ratio)) {
        std::ostringstream msg;
        msg << "aspect_ratio must be a finite number > 0, got " << aspect_ratio;
        throw std::invalid_argument(msg.str());
    }
    const Real stretch = std::sqrt(aspect_ratio); // 1 + e
    const Vec2 c = centre_of_mass();
    for (Index i = 0; i < size(); ++i) {
        m_x(i, 0) = c[0] + (m_x(i, 0) - c[0]) / stretch;
        m_x(i, 1) = c[1] + (m_x(i, 1) - c[1]) * stretch;
    }
    m_u.setZero();
}

} // namespace vdwdrop
