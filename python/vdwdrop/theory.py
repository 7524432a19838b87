"""Closed-form and near-closed-form results the simulations are compared with.

All in reduced units (m = 1, k = 1). The van der Waals fluid per unit mass (physics.md section 3):

    p(rho, T) = rho k T / (1 - b rho) - a rho^2
    psi(rho, T) = k T ln(rho / (1 - b rho)) - a rho          (Helmholtz free energy per mass, + c(T))
    mu(rho, T) = psi + p / rho = k T [ln(rho / (1 - b rho)) + 1 / (1 - b rho)] - 2 a rho
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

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
    "viscous_mode_velocity",
    "surface_tension_from_mode",
    "planar_surface_tension",
    "square_gradient_surface_tension",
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


def _normal_mode_matrix(s, oh, mode):
    """The linear boundary conditions of a free viscous 2D drop (see viscous_normal_mode) on the
    amplitudes (A, B, zeta), in units R = rho = sigma = 1 (time sqrt(rho R^3 / sigma)), nu = Oh, the
    stream function's amplitude B scaled by I_n(qR) so that nothing overflows."""
    n = mode
    q = np.sqrt(s / oh)
    g = (special.ive(n - 1, q) + special.ive(n + 1, q)) / (2 * special.ive(n, q))  # I_n'(q) / I_n(q)
    return np.array([
        [n, 1j * n, -s],                                                        # kinematic: u_r = d zeta / dt
        [2j * n * (n - 1), -(q * q + 2 * n * n - 2 * q * g), 0],                 # no tangential stress
        [-s - 2 * oh * n * (n - 1), -2j * oh * n * (q * g - 1), -(n * n - 1)],    # normal stress = sigma kappa
    ], dtype=complex)


def _normal_mode_determinant(s, oh, mode):
    return np.linalg.det(_normal_mode_matrix(s, oh, mode))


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


def viscous_mode_velocity(x, sigma, rho, R, eta, mode=2, phase=0.0):
    """The velocity field of the exact viscous n-th shape mode (viscous_normal_mode) at positions x.

    x: (N, 2) positions relative to the drop's centre. In polar coordinates, with the complex
    amplitudes (A, B) of the mode's null vector and q^2 = s / nu,

        u_r = Re[(n A r^(n-1) + i n B I_n(q r) / (I_n(q R) r)) e^(i (n theta + phase))]
        u_theta = Re[(i n A r^(n-1) - B q I_n'(q r) / I_n(q R)) e^(i (n theta + phase))]

    (u = grad phi + curl(psi z), phi = A r^n, psi = B I_n(q r) / I_n(q R); r in units of R): the
    potential strain A plus the vorticity layer B, of thickness about (2 nu / omega)^(1/2), that makes
    the surface free of tangential stress. Normalised so that the surface's radial velocity u_r(R)
    has amplitude 1 (in units of R / time scale sqrt(rho R^3 / sigma)); phase advances the field
    through its cycle. Evaluated for r up to a few R beyond the surface (an interface's particles),
    the same expressions continue the field smoothly. Raises as viscous_normal_mode does, and
    ValueError for positions that are not (N, 2).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2:
        raise ValueError(f"x must have shape (N, 2) (got {x.shape})")
    gamma, omega = viscous_normal_mode(sigma, rho, R, eta, mode)
    tau = math.sqrt(rho * R**3 / sigma)
    n = mode
    r = np.hypot(x[:, 0], x[:, 1]) / R
    theta = np.arctan2(x[:, 1], x[:, 0])
    wave = np.exp(1j * (n * theta + phase))
    oh = eta / math.sqrt(rho * sigma * R)
    if oh == 0:
        A, B, q = 1.0 / n, 0.0, None
        ur = n * A * r ** (n - 1)
        ut = 1j * n * A * r ** (n - 1)
    else:
        s = complex(-gamma, omega) * tau
        _, _, vh = np.linalg.svd(_normal_mode_matrix(s, oh, n))
        A, B, zeta = np.conj(vh[-1])
        scale = 1.0 / (n * A + 1j * n * B)  # u_r(R) = n A + i n B
        A, B = A * scale, B * scale
        q = np.sqrt(s / oh)
        rs = np.maximum(r, 1e-12)
        # I_n(q r) / I_n(q) and I_n'(q r) / I_n(q) through the exponentially scaled Bessel functions
        growth = np.exp(q.real * (rs - 1.0))
        i_n = special.ive(n, q * rs) / special.ive(n, q) * growth
        di_n = 0.5 * (special.ive(n - 1, q * rs) + special.ive(n + 1, q * rs)) / special.ive(n, q) * growth
        ur = n * A * rs ** (n - 1) + 1j * n * B * i_n / rs
        ut = 1j * n * A * rs ** (n - 1) - B * q * di_n
    ur, ut = np.real(ur * wave), np.real(ut * wave)
    c, si = np.cos(theta), np.sin(theta)
    return (R / tau) * np.column_stack([ur * c - ut * si, ur * si + ut * c])


def surface_tension_from_mode(omega, rho, R, eta, mode=2):
    """The surface tension whose exact viscous normal mode (viscous_normal_mode) has angular frequency omega.

    The inverse of viscous_normal_mode's frequency at fixed rho, R and eta: the sigma a measured
    oscillation frequency implies. For eta = 0 it is Rayleigh's omega^2 rho R^3 / (n (n^2 - 1)); a
    viscous mode is slower than Rayleigh's, so at the paper's Re of about 11 it is a few per cent
    above that estimate. Raises ValueError for non-positive omega, rho or R, or eta < 0, and
    RuntimeError where no sigma up to 100 times Rayleigh's gives a mode that fast.
    """
    if not (omega > 0 and rho > 0 and R > 0) or eta < 0:
        raise ValueError(f"surface_tension_from_mode needs omega, rho, R > 0 and eta >= 0 (got {omega}, {rho}, {R}, {eta})")
    rayleigh = omega**2 * rho * R**3 / (mode * (mode**2 - 1))
    if eta == 0:
        return rayleigh

    def excess(log_sigma):
        try:
            return viscous_normal_mode(math.exp(log_sigma), rho, R, eta, mode)[1] - omega
        except RuntimeError:  # overdamped: no oscillation at this sigma, so slower than omega
            return -omega

    lo, hi = math.log(rayleigh), math.log(100 * rayleigh)  # viscosity slows the mode: sigma >= Rayleigh's
    if excess(hi) < 0:
        raise RuntimeError(f"no surface tension up to {100 * rayleigh:.4g} gives mode {mode} the frequency {omega:.6g}")
    return math.exp(optimize.brentq(excess, lo, hi, xtol=1e-13))


class PlanarInterface(NamedTuple):
    """A planar liquid-vapour interface of the model's continuum limit (planar_surface_tension)."""

    sigma: float          #: surface tension (energy per unit length in 2D)
    z: np.ndarray         #: positions across the interface, liquid at z < 0
    density: np.ndarray   #: the equilibrium density profile rho(z)
    width: float          #: distance between the 90 % and 10 % points of rho - rho_vapour


def _line_kernel(H, z, kernel):
    """w(z) = integral of the 2D kernel W^H(sqrt(z^2 + y^2)) over y: the attraction across a plane."""
    from ._core import Kernel

    W = Kernel(kernel, H)
    s = W.support
    out = np.zeros(len(z))
    for i, zz in enumerate(z):
        if abs(zz) < s:
            y = np.linspace(0.0, math.sqrt(s * s - zz * zz), 2001)
            out[i] = 2.0 * np.trapezoid(W.w(np.sqrt(zz * zz + y * y)), y)
    return out


def _free_energy_terms(T, alpha, beta, k):
    rl, rg = coexistence(T, alpha, beta, k)
    mu = float(chemical_potential(rl, T, alpha, beta, k))
    p = float(vdw_pressure(rl, T, alpha, beta, k))
    return rl, rg, mu, p


def planar_surface_tension(T, alpha=2.0, beta=0.5, k=1.0, H=2.7, kernel="hyperbolic", dz=0.02, half_width=None,
                           tol=1e-12, mixing=0.05, max_iterations=200000) -> PlanarInterface:
    """Surface tension of the model's continuum limit: a planar interface in mean-field theory.

    The SPH model discretises a van der Waals fluid whose repulsion is local and whose attraction is
    the convolution with the long kernel (physics.md sections 3 and 5): per unit length of a planar
    interface the grand potential is

        Omega[rho] = integral [f_r(rho) - mu rho] dz - a integral rho(z) (rho * w)(z) dz,
        f_r = rho k T ln(rho / (1 - b rho)),   w(z) = integral W^H(sqrt(z^2 + y^2)) dy,

    which in a uniform phase is -p. Its stationary profile solves
    mu_r(rho(z)) = mu + 2 a (rho * w)(z) with mu_r = f_r' = k T [ln(rho/(1 - b rho)) + 1/(1 - b rho)],
    liquid (rho_l) at z -> -inf and vapour (rho_g) at +inf at coexistence (coexistence()); it is
    found by damped Picard iteration, rho <- (1 - mixing) rho + mixing mu_r^-1(mu + 2 a rho * w), the
    inverse in closed form through Lambert's W. Then

        sigma = integral [f_r(rho) - mu rho + p - a rho (rho * w)] dz.

    This is the limit d0, h -> 0 at fixed H of the SPH model, whose short-range smoothing h and
    discrete sums move its sigma from this value (docs/validation.md, "Surface tension").

    Parameters
    ----------
    T, alpha, beta, k : temperature (below T_c) and the vdW constants
    H, kernel : the cohesive smoothing length and kernel family (vdwdrop.Kernel names)
    dz : grid spacing; half_width : the grid spans [-half_width, half_width] (default 6 H plus ten
        times the square-gradient width estimate, which grows towards T_c)
    tol : largest change of rho in one iteration at convergence

    Returns
    -------
    PlanarInterface(sigma, z, density, width). Raises RuntimeError if the iteration does not converge
    or the profile has not reached its bulk values at the ends of the grid.
    """
    if not (dz > 0) or not (H > 0):
        raise ValueError(f"dz and H must be > 0, got dz = {dz}, H = {H}")
    if not (0 < mixing <= 1):
        raise ValueError(f"mixing must lie in (0, 1], got {mixing}")
    rl, rg, mu, p = _free_energy_terms(T, alpha, beta, k)
    m = int(round(2 * H / dz))
    w = _line_kernel(H, np.arange(-m, m + 1) * dz, kernel)
    w /= w.sum()  # discrete normalisation: a uniform field convolves to itself
    if half_width is None:
        M2 = float(np.sum((np.arange(-m, m + 1) * dz) ** 2 * w))
        Tc = critical_point(alpha, beta, k)[0]
        half_width = 6 * H + 10 * math.sqrt(alpha * M2) / math.sqrt(max(1 - T / Tc, 1e-6))
    n = 2 * int(math.ceil(half_width / dz)) + 1
    z = (np.arange(n) - n // 2) * dz

    def smoothed(rho):
        return np.convolve(np.concatenate([np.full(m, rl), rho, np.full(m, rg)]), w, mode="valid")

    def inverse_mu_r(y):
        # k T [t + e^t + 1 - ln b] = y with t = ln(b rho / (1 - b rho)): t = c - W(e^c).
        c = y / (k * T) + math.log(beta) - 1.0
        big = c > 600
        t = np.empty_like(c)
        t[~big] = c[~big] - special.lambertw(np.exp(c[~big])).real
        lc = np.log(c[big])
        t[big] = lc - lc / c[big]  # W(e^c) ~ c - ln c + ln c / c
        return 1.0 / (beta * (1.0 + np.exp(-t)))

    rho = rg + (rl - rg) * 0.5 * (1 - np.tanh(z / H))
    change = math.inf
    for _ in range(max_iterations):
        new = inverse_mu_r(mu + 2 * alpha * smoothed(rho))
        change = float(np.abs(new - rho).max())
        rho = (1 - mixing) * rho + mixing * new
        if change < tol:
            break
    else:
        raise RuntimeError(f"planar_surface_tension: no convergence in {max_iterations} iterations (last change {change:.2e})")
    if abs(rho[0] - rl) > 1e-6 * rl or abs(rho[-1] - rg) > 1e-3 * rg + 1e-12:
        raise RuntimeError("planar_surface_tension: the profile has not reached its bulk densities at the ends of the grid; "
                           "increase half_width")
    integrand = rho * k * T * np.log(rho / (1 - beta * rho)) - mu * rho + p - alpha * rho * smoothed(rho)
    sigma = float(np.trapezoid(integrand, z))
    rel = (rho - rg) / (rl - rg)
    width = float(np.interp(0.1, rel[::-1], z[::-1]) - np.interp(0.9, rel[::-1], z[::-1]))
    return PlanarInterface(sigma, z, rho, width)


def square_gradient_surface_tension(T, alpha=2.0, beta=0.5, k=1.0, H=2.7, kernel="hyperbolic", points=20001) -> float:
    """The square-gradient (van der Waals 1893) approximation of planar_surface_tension.

    Expanding rho * w = rho + (M2/2) rho'' with M2 = integral z^2 w(z) dz turns the attraction into
    -a rho^2 plus a gradient energy (c/2) rho'^2 with c = a M2, and

        sigma = integral_{rho_g}^{rho_l} sqrt(2 c [f(rho) - mu rho + p]) drho,  f = f_r - a rho^2.

    Exact for the nonlocal model as T -> T_c, where the interface is wide beside H; an upper
    estimate below.
    """
    rl, rg, mu, p = _free_energy_terms(T, alpha, beta, k)
    dz = 2 * H / 2000
    zk = np.arange(-2000, 2001) * dz
    w = _line_kernel(H, zk, kernel)
    M2 = float(np.sum(zk**2 * w) / np.sum(w))
    rho = np.linspace(rg, rl, points)
    excess = rho * k * T * np.log(rho / (1 - beta * rho)) - alpha * rho**2 - mu * rho + p
    return float(np.trapezoid(np.sqrt(2 * alpha * M2 * np.clip(excess, 0, None)), rho))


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
