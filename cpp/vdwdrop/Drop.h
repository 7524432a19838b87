//! \file Drop.h
//! \brief The particle state of a 2D drop: positions, velocities, density, temperature, mass.
#pragma once

#include "vdwdrop/Types.h"

namespace vdwdrop {

//! Particle state. N is fixed after construction (numpy views into these arrays stay valid).
/*! Arrays: positions x (N x 2), velocities u (N x 2), density rho (N), temperature T (N),
    thermal energy per unit mass eps (N), mass m (N).
    Temperature is the thermal state variable; eps = c T with c = xi k / 2 (the heat capacity per
    unit mass, 1 for the paper's xi = 2, k = 1) is derived from it and refreshed by the Integrator.
    A density of NaN everywhere means "not set": the Integrator then initialises it by summation.
*/
class Drop {
public:
    Drop() = default;
    //! \param density empty or all-NaN for "not set"
    Drop(RowMatrixX2 positions, RowMatrixX2 velocities, VectorX temperature, VectorX mass,
         VectorX density);

    //! An nx x ny square block of spacing d centred at the origin, at rest.
    static Drop lattice(Index nx, Index ny, Real spacing, Real temperature, Real mass);

    Index size() const noexcept { return m_x.rows(); }

    RowMatrixX2& positions() noexcept { return m_x; }
    const RowMatrixX2& positions() const noexcept { return m_x; }
    RowMatrixX2& velocities() noexcept { return m_u; }
    const RowMatrixX2& velocities() const noexcept { return m_u; }
    VectorX& density() noexcept { return m_rho; }
    const VectorX& density() const noexcept { return m_rho; }
    VectorX& temperature() noexcept { return m_T; }
    const VectorX& temperature() const noexcept { return m_T; }
    VectorX& mass() noexcept { return m_m; }
    const VectorX& mass() const noexcept { return m_m; }
    //! eps = c T, refreshed by refresh_thermal_energy().
    const VectorX& thermal_energy() const noexcept { return m_eps; }

    Real heat_capacity() const noexcept { return m_heat_capacity; }
    //! Set c = xi k / 2 and refresh eps = c T.
    void set_heat_capacity(Real c);
    void refresh_thermal_energy();

    //! True when no density is set (all NaN).
    bool density_unset() const;

    //! Throws std::invalid_argument naming the array, the particle and the value when the state is
    //! not physical: non-finite positions/velocities/temperatures, temperature < 0, mass <= 0,
    //! density <= 0 or non-finite (unless unset everywhere).
    void validate() const;

    //! Mass-weighted centre of mass.
    Vec2 centre_of_mass() const;

    //! Pure shear about the centre of mass, x' = x / (1 + e), y' = (1 + e) y, with
    //! aspect ratio lambda = (1 + e)^2; velocities are set to zero. lambda > 0.
    void deform(Real aspect_ratio);

private:
    RowMatrixX2 m_x, m_u;
    VectorX m_rho, m_T, m_eps, m_m;
    Real m_heat_capacity = 1.0;
};

} // namespace vdwdrop
