"""Closed-form and near-closed-form results the simulations are compared with.

All in reduced units (m = 1, k = 1). The van der Waals fluid per unit mass (physics.md section 3):

    p(rho, T) = rho k T / (1 - b rho) - a rho^2
    psi(rho, T) = k T ln(rho / (1 - b rho)) - a rho          (Helmholtz free energy per mass, + c(T))
    mu(rho, T) = psi + p / rho = k T [ln(rho / (1 - b rho)) + 1 / (1 - b rho)] - 2 a rho
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import optimize, special

__all__ = [
    "vdw_pressure",
    "chemical_potential",
    "critical_point",
    "coexistence",
    "rayleigh_frequency",
    "viscous_damping",
    "linear_period",
    "viscous_normal_mode",
    "stability_limits",
]


def vdw_pressure(rho, T, alpha=2.0, beta=0.5, k=1.0):
    """Full vdW pressure p = rho k T / (1 - b rho) - a rho^2."""
    rho = np.asarray(rho, dtype=float)
    return rho * k * T / (1.0 - beta * rho) - alpha * rho**2


def chemical_potential(rho, T, alpha=2.0, beta=0.5, k=1.0):
    """mu = k T [ln(rho / (1 - b rho)) + 1 / (1 - b rho)] - 2 a rho (per unit mass)."""
    rho = np.asarray(rho, dtype=float)
    return k * T * (np.log(rho / (1.0 - beta * rho)) + 1.0 / (1.0 - beta * rho)) - 2.0 * alpha * rho


def critical_point(alpha=2.0, beta=0.5, k=1.0):
    """(T_c, rho_c, p_c) = (8a / (27 b k), 1 / (3b), a / (27 b^2))."""
    return 8.0 * alpha / (27.0 * beta * k), 1.0 / (3.0 * beta), alpha / (27.0 * beta**2)


@functools.lru_cache(maxsize=64)
def coexistence(T, alpha=2.0, beta=0.5, k=1.0):
    """Liquid and vapour densities at temperature T < T_c by Maxwell's equal-area construction.

    Solves mu(rho_l) = mu(rho_g) and p(rho_l) = p(rho_g): for each trial liquid density the vapour
    density with the same chemical potential is found on the gas branch (in log space, since it is
    ~1e-8 at T = 0.2), and the pressure difference is brought to zero by bracketing.

    Returns
    -------
    (rho_liquid, rho_vapour)
    """
    Tc, _, _ = critical_point(alpha, beta, k)
    if not (0 < T < Tc):
        raise ValueError(f"temperature must lie in (0, T_c = {Tc:.6g}) for coexistence, got {T}")
    p = lambda r: float(vdw_pressure(r, T, alpha, beta, k))
    mu = lambda r: float(chemical_potential(r, T, alpha, beta, k))
    dp = lambda r: k * T / (1.0 - beta * r) ** 2 - 2.0 * alpha * r
    # Spinodals: dp/drho = 0 at the local maximum (gas side) and minimum (liquid side) of p.
    rmax = 1.0 / beta
    grid = np.linspace(rmax * 1e-9, rmax * (1 - 1e-12), 400001)
    unstable = grid[dp(grid) < 0]
    try:
        lo = optimize.brentq(dp, grid[0], unstable.min() + 1e-15)
        hi = optimize.brentq(dp, unstable.max(), rmax * (1 - 1e-12))
    except ValueError as err:  # the gas spinodal below the grid (T far below T_c)
        raise RuntimeError(f"Maxwell construction failed at T = {T} (no gas spinodal above {grid[0]:.3g}): {err}") from None
    p_top = p(lo)

    mu_top = mu(lo)

    def gas_partner(rl):
        """Vapour density with the liquid's chemical potential (mu increases along the gas branch)."""
        target = mu(rl)
        if target >= mu_top:
            return lo
        return math.exp(optimize.brentq(lambda lr: mu(math.exp(lr)) - target, -740.0, math.log(lo), xtol=1e-14))

    try:
        upper = optimize.brentq(lambda r: p(r) - p_top, hi, rmax * (1 - 1e-15), xtol=1e-15)
        rl = optimize.brentq(lambda r: p(r) - p(gas_partner(r)), hi, upper, xtol=1e-15)
    except ValueError as err:  # the vapour density underflows at very low T
        raise RuntimeError(f"Maxwell construction failed at T = {T} (vapour density below 1e-300?): {err}") from None
    return float(rl), float(gas_partner(rl))


def rayleigh_frequency(sigma, rho, R, mode=2):
    """Inviscid 2D (cylinder) drop frequency: omega_n^2 = n (n^2 - 1) sigma / (rho R^3); n = 2 gives 6 sigma/(rho R^3)."""
    return math.sqrt(mode * (mode**2 - 1) * sigma / (rho * R**3))


def viscous_damping(eta, rho, R):
    """Small-viscosity damping rate of the n = 2 mode in 2D: gamma_2 = 4 nu / R^2, nu = eta / rho."""
    return 4.0 * (eta / rho) / R**2


def linear_period(sigma, rho, R, eta=0.0):
    """Period 2 pi / sqrt(omega_2^2 - gamma_2^2) of the damped linear n = 2 oscillation."""
    w = rayleigh_frequency(sigma, rho, R)
    g = viscous_damping(eta, rho, R)
    if g >= w:
        return math.inf
    return 2.0 * math.pi / math.sqrt(w * w - g * g)


def _normal_mode_determinant(s, oh, mode):
    """Determinant of the linear boundary conditions of a free viscous 2D drop (see viscous_normal_mode),
    in units R = rho = sigma = 1 (time sqrt(rho R^3 / sigma)), nu = Oh, the stream function's
    amplitude scaled by I_n(qR) so that nothing overflows."""
    n = mode
    q = np.sqrt(s / oh)
    g = (special.ive(n - 1, q) + special.ive(n + 1, q)) / (2 * special.ive(n, q))  # I_n'(q) / I_n(q)
    m = np.array([
        [n, 1j * n, -s],                                                        # kinematic: u_r = d zeta / dt
        [2j * n * (n - 1), -(q * q + 2 * n * n - 2 * q * g), 0],                 # no tangential stress
        [-s - 2 * oh * n * (n - 1), -2j * oh * n * (q * g - 1), -(n * n - 1)],    # normal stress = sigma kappa
    ], dtype=complex)
    return np.linalg.det(m)


def viscous_normal_mode(sigma, rho, R, eta, mode=2):
    """Exact damping rate and angular frequency of the n-th shape mode of a free 2D viscous drop.

    The drop (incompressible, density rho, viscosity eta, surface tension sigma, radius R, no outer
    fluid) linearised about the circle, with perturbations ~ exp(s t + i n theta): the velocity
    u = grad phi + curl(psi z), phi = A r^n, psi = B I_n(q r) with q^2 = s / nu, and the surface
    r = R + zeta. The kinematic condition s zeta = u_r(R), a free surface's zero tangential stress
    and its normal stress -p + 2 eta du_r/dr = -sigma (n^2 - 1) zeta / R^2 (p = -rho s phi) have a
    solution where their determinant vanishes; its root s = -gamma + i omega is found by continuation
    in the Ohnesorge number Oh = eta / (rho sigma R)^(1/2) from the weak-viscosity mode.

    For Oh -> 0 this gives omega -> rayleigh_frequency and gamma -> viscous_damping (4 nu / R^2 for
    n = 2, Lamb's potential-flow estimate), less a boundary-layer correction of order Oh^(1/2): at
    the paper's Re = 1/Oh = 11 the exact damping is 16 % below 4 nu / R^2 (docs/validation.md).
    Returns (gamma, omega); raises ValueError for non-positive sigma, rho or R, or eta < 0, and
    RuntimeError where the mode is overdamped (no oscillating root).
    """
    if sigma <= 0 or rho <= 0 or R <= 0 or eta < 0:
        raise ValueError(f"viscous_normal_mode needs sigma, rho, R > 0 and eta >= 0 (got {sigma}, {rho}, {R}, {eta})")
    if mode < 2:
        raise ValueError(f"mode must be >= 2 (got {mode})")
    tau = math.sqrt(rho * R**3 / sigma)
    w0 = math.sqrt(mode * (mode**2 - 1))
    oh_target = eta / math.sqrt(rho * sigma * R)
    if oh_target == 0:
        return 0.0, w0 / tau
    g0 = 2 * mode * (mode - 1)  # gamma / Oh in these units for Oh -> 0
    oh = min(oh_target, 1e-3)
    s = complex(-g0 * oh, w0)
    for oh in np.geomspace(oh, oh_target, 12):
        def residual(v, oh=oh):
            d = _normal_mode_determinant(complex(v[0], v[1]), oh, mode)
            return [d.real, d.imag]
        sol = optimize.root(residual, [s.real, s.imag], method="hybr", options={"xtol": 1e-13})
        s = complex(sol.x[0], sol.x[1])
        if not np.all(np.isfinite(sol.x)) or s.imag <= 1e-9 * w0:
            raise RuntimeError(f"mode {mode} has no oscillating root at Oh = {oh:.4g} (overdamped near Oh = {oh_target:.4g})")
    return -s.real / tau, s.imag / tau


def stability_limits(rho, T, h=1.35, alpha=2.0, beta=0.5, k=1.0, xi=2.0, kappa=5.0, eta=1.0):
    """Time-step limits of physics.md section 6 at density rho and temperature T.

    acoustic 0.25 h / c with the adiabatic sound speed of the repulsive pressure,
    c^2 = k T (1 + k / c_v) / (1 - b rho)^2 (c_v = xi k / 2); viscous 0.125 h^2 rho / eta;
    conduction 0.125 h^2 rho c_v / kappa. Returns a dict with the three and their minimum.
    """
    if not 0 < rho < 1.0 / beta:
        raise ValueError(f"density must lie in (0, 1/beta = {1.0 / beta}), got {rho}")
    cv = 0.5 * xi * k
    c = math.sqrt(max(k * T * (1.0 + k / cv), 1e-300)) / (1.0 - beta * rho)
    out = {
        "sound_speed": c,
        "acoustic": 0.25 * h / c,
        "viscous": 0.125 * h * h * rho / eta if eta > 0 else math.inf,
        "conduction": 0.125 * h * h * rho * cv / kappa if kappa > 0 else math.inf,
    }
    out["dt_max"] = min(out["acoustic"], out["viscous"], out["conduction"])
    return out
