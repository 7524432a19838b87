"""Shape, energy and oscillation analysis of drop runs (pure numpy/scipy).

Aspect ratios follow physics.md section 7.4: from the second moments about the centre of mass,
``lambda_fixed = sqrt(I_yy / I_xx)`` (crosses 1 when the drop turns oblate) and
``lambda_principal = sqrt(I_max / I_min)`` (always >= 1).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from . import theory

__all__ = [
    "centre_of_mass", "second_moments", "aspect_ratio_fixed", "aspect_ratio_principal", "aspect_ratios",
    "aspect_ratio_from_moments",
    "equivalent_radius", "interior_mask", "roundness", "fit_oscillation", "damped_cosine",
    "surface_tension_laplace", "reynolds_number", "linear_theory", "nearest_neighbour_distances",
    "clustering_index", "hexatic_order", "laplace_fit",
]


def centre_of_mass(x, m=None):
    """Mass-weighted centre of mass of (N, 2) positions."""
    x = np.asarray(x, dtype=float)
    m = np.ones(len(x)) if m is None else np.asarray(m, dtype=float)
    return (m[:, None] * x).sum(axis=0) / m.sum()


def second_moments(x, m=None, centre=None):
    """I_kl = sum m (x_k - c_k)(x_l - c_l) / sum m about the centre of mass, shape (2, 2).
    ``centre``: centre_of_mass(x, m) where the caller has it already."""
    x = np.asarray(x, dtype=float)
    m = np.ones(len(x)) if m is None else np.asarray(m, dtype=float)
    d = x - (centre_of_mass(x, m) if centre is None else centre)
    return (m[:, None, None] * d[:, :, None] * d[:, None, :]).sum(axis=0) / m.sum()


def aspect_ratio_fixed(x, m=None):
    """lambda = sqrt(I_yy / I_xx): > 1 prolate along y, < 1 oblate."""
    return _fixed(second_moments(x, m))


def aspect_ratio_principal(x, m=None):
    """lambda = sqrt(I_max / I_min) from the eigenvalues of the inertia tensor (>= 1)."""
    return _principal(second_moments(x, m))


def aspect_ratios(x, m=None, centre=None):
    """(aspect_ratio_fixed, aspect_ratio_principal) from one evaluation of the second moments
    (``centre`` as for second_moments)."""
    I = second_moments(x, m, centre)
    return _fixed(I), _principal(I)


def aspect_ratio_from_moments(I, kind="fixed"):
    """The aspect ratio of second moments I (2 x 2): "fixed" sqrt(I_yy / I_xx) or "principal"
    sqrt(I_max / I_min)."""
    return _fixed(I) if kind == "fixed" else _principal(I)


def _fixed(I):
    return math.sqrt(I[1, 1] / I[0, 0])


def _principal(I):
    # eigenvalues of the symmetric 2 x 2 tensor: mean +- sqrt(((I_xx - I_yy) / 2)^2 + I_xy^2)
    mean, half_gap = 0.5 * (I[0, 0] + I[1, 1]), math.hypot(0.5 * (I[0, 0] - I[1, 1]), I[0, 1])
    return math.sqrt((mean + half_gap) / (mean - half_gap))


def equivalent_radius(total_mass, density):
    """R = (M / (pi rho))^(1/2): the radius of a uniform disc of that mass and density."""
    return math.sqrt(total_mass / (math.pi * density))


def interior_mask(x, radius):
    """Particles within ``radius`` of the centre of mass."""
    x = np.asarray(x, dtype=float)
    return np.linalg.norm(x - centre_of_mass(x), axis=1) < radius


def roundness(x, sectors=16):
    """Relative spread (std / mean) of the boundary radius over angular sectors; 0 for a circle."""
    d = np.asarray(x, dtype=float) - centre_of_mass(x)
    r = np.hypot(d[:, 0], d[:, 1])
    s = np.floor((np.arctan2(d[:, 1], d[:, 0]) + np.pi) / (2 * np.pi) * sectors).astype(int) % sectors
    edge = np.array([r[s == k].max() if np.any(s == k) else 0.0 for k in range(sectors)])
    return float(edge.std() / edge.mean())


def damped_cosine(t, amplitude, damping, omega, phase, offset):
    """A exp(-gamma t) cos(omega t + phi) + c."""
    return amplitude * np.exp(-damping * t) * np.cos(omega * t + phase) + offset


def _initial_guess(t, y):
    c = float(np.mean(y[len(y) * 3 // 4:]))
    z = y - c
    crossings = t[1:][np.sign(z[1:]) != np.sign(z[:-1])]
    if len(crossings) < 2:
        raise ValueError("the signal crosses its mean fewer than twice: no oscillation to fit")
    period = 2.0 * float(np.mean(np.diff(crossings)))
    # extrema between crossings give the decay
    edges = np.concatenate([[t[0]], crossings, [t[-1]]])
    peaks = []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (t >= a) & (t <= b)
        if sel.sum() > 2:
            k = np.argmax(np.abs(z[sel]))
            peaks.append((t[sel][k], abs(z[sel][k])))
    gamma = 0.0
    if len(peaks) >= 2:
        tp, ap = np.array(peaks).T
        good = ap > 0
        if good.sum() >= 2:
            gamma = max(0.0, -np.polyfit(tp[good], np.log(ap[good]), 1)[0])
    A = float(z[0]) if abs(z[0]) > 0 else float(np.max(np.abs(z)))
    return [A, gamma, 2 * math.pi / period, 0.0, c]


def fit_oscillation(t, aspect_ratio):
    """Fit ln lambda(t) = A exp(-gamma t) cos(omega t + phi) + c (physics.md section 8).

    Returns a dict: period 2 pi / omega, damping gamma, amplitude A, omega, phase, offset, each
    with its one-sigma uncertainty ``<name>_err`` from the fit covariance, and the rms residual.
    Raises ValueError when the signal does not oscillate.
    """
    t = np.asarray(t, dtype=float)
    lam = np.asarray(aspect_ratio, dtype=float)
    if t.shape != lam.shape or t.ndim != 1 or len(t) < 10:
        raise ValueError("fit_oscillation needs matching 1D arrays of at least 10 samples")
    if np.any(~np.isfinite(lam)) or np.any(lam <= 0):
        raise ValueError("aspect ratios must be finite and > 0")
    y = np.log(lam)
    p0 = _initial_guess(t, y)
    lower = [-np.inf, -1.0, 0.0, -np.inf, -np.inf]
    upper = [np.inf, np.inf, np.inf, np.inf, np.inf]
    popt, pcov = optimize.curve_fit(damped_cosine, t, y, p0=p0, bounds=(lower, upper), maxfev=20000)
    A, g, w, phi, c = popt
    if A < 0:  # canonical sign: A > 0, phase in (-pi, pi]
        A, phi = -A, phi + math.pi
    phi = (phi + math.pi) % (2 * math.pi) - math.pi
    err = np.sqrt(np.abs(np.diag(pcov)))
    resid = y - damped_cosine(t, *popt)
    rms = float(np.sqrt(np.mean(resid**2)))
    if 2 * math.pi / w > t[-1] - t[0] or A < 3 * rms:
        raise ValueError(f"no resolved oscillation: fitted period {2 * math.pi / w:.3g} over a span of "
                         f"{t[-1] - t[0]:.3g}, amplitude {A:.3g} against residual {rms:.3g}")
    out = {
        "period": 2 * math.pi / w, "period_err": 2 * math.pi / w**2 * err[2],
        "damping": g, "damping_err": err[1],
        "amplitude": A, "amplitude_err": err[0],
        "omega": w, "omega_err": err[2],
        "phase": phi, "phase_err": err[3],
        "offset": c, "offset_err": err[4],
        "rms_residual": rms,
    }
    return {k: float(v) for k, v in out.items()}


def surface_tension_laplace(interior_pressure, radius, outside_pressure=0.0):
    """Single-drop Laplace estimate sigma = (p_in - p_out) R in 2D, with p_in the mechanical (virial)
    interior pressure; a fit over drop sizes (laplace_fit) also checks that p_out = 0."""
    return (interior_pressure - outside_pressure) * radius


def virial_pressure(positions, velocities, mass, density, pair_virial, mask):
    """Mechanical pressure of a region: p = tr P / 2 with the virial stress
    P = sum_{i in region} (m_i u_i (x) u_i + W_i) / A, A = sum_{i in region} m_i / rho_i
    (W_i = 1/2 sum_j x_ij (x) F_ij from Integrator.pair_virial). Unlike the EOS at the SPH density, it
    includes the discrete sums the particles feel, so Laplace's law holds for it."""
    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        raise ValueError("virial_pressure: the region holds no particle")
    m, u = np.asarray(mass)[mask], np.asarray(velocities)[mask]
    kinetic = float((m * (u * u).sum(axis=1)).sum())
    potential = float(np.trace(np.asarray(pair_virial)[mask].sum(axis=0)))
    area = float((m / np.asarray(density)[mask]).sum())
    return 0.5 * (kinetic + potential) / area


def reynolds_number(density, sigma, radius, eta):
    """Re = (rho sigma R)^(1/2) / eta."""
    if eta <= 0 or sigma <= 0:
        return math.inf if eta <= 0 else math.nan
    return math.sqrt(density * sigma * radius) / eta


def linear_theory(sigma, density, radius, eta):
    """Linear theory of the n = 2 mode (physics.md 8): the Rayleigh frequency, Lamb's weak-viscosity
    damping 4 nu / R^2 and the damped period with it; and the exact normal mode of the viscous drop
    (theory.viscous_normal_mode), its damping and period, nan where it is overdamped."""
    nan = {"omega2": math.nan, "gamma2": math.nan, "period": math.nan, "mode_damping": math.nan, "mode_period": math.nan}
    if not sigma > 0:
        return nan
    try:
        gamma, omega = theory.viscous_normal_mode(sigma, density, radius, eta)
        mode_period = 2 * math.pi / omega
    except RuntimeError:
        gamma = mode_period = math.nan
    return {
        "omega2": theory.rayleigh_frequency(sigma, density, radius),
        "gamma2": theory.viscous_damping(eta, density, radius),
        "period": theory.linear_period(sigma, density, radius, eta),
        "mode_damping": gamma,
        "mode_period": mode_period,
    }


def nearest_neighbour_distances(x):
    """Distance from every particle to its nearest neighbour, shape (N,)."""
    from scipy.spatial import cKDTree

    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        raise ValueError("nearest-neighbour distances need at least two particles")
    d, _ = cKDTree(x).query(x, k=2)
    return d[:, 1]


def clustering_index(x, spacing=None, fraction=0.5):
    """Fraction of particles whose nearest neighbour is closer than ``fraction`` of the mean spacing.

    The mean spacing defaults to sqrt(A / N) with A the area of the convex hull: 0 for a lattice,
    1 for a lattice of pairs, the measure of the paired-particle (tensile-instability) clustering
    of the cubic-spline kernel (paper Fig. 2).
    """
    x = np.asarray(x, dtype=float)
    if spacing is None:
        from scipy.spatial import ConvexHull

        spacing = math.sqrt(ConvexHull(x).volume / len(x))
    return float(np.mean(nearest_neighbour_distances(x) < fraction * spacing))


def hexatic_order(x, mask=None):
    """Mean local bond-orientational order |psi_6|, psi_6,i = (1/6) sum_k exp(6 i theta_ik) over the
    six nearest neighbours k of each particle i (of ``mask``, all by default): 1 on a triangular
    lattice, 0.37 for uncorrelated random points; the particles of an SPH drop at rest
    arrange themselves hexagonally (docs/validation.md, "One drop")."""
    from scipy.spatial import cKDTree

    x = np.asarray(x, dtype=float)
    if len(x) < 7:
        raise ValueError("hexatic_order needs at least 7 particles")
    _, nb = cKDTree(x).query(x, k=7)
    d = x[nb[:, 1:]] - x[:, None, :]
    psi = np.abs(np.exp(6j * np.arctan2(d[..., 1], d[..., 0])).mean(axis=1))
    return float(psi.mean() if mask is None else psi[np.asarray(mask, dtype=bool)].mean())


def laplace_fit(radius, pressure_jump, pressure_err=None):
    """Fit Laplace's law in 2D, dp = sigma / R + c, over drops of several sizes.

    Returns sigma and the offset c (the discretisation's bulk-pressure offset) with one-sigma
    uncertainties from the weighted least-squares covariance.
    """
    R = np.asarray(radius, dtype=float)
    dp = np.asarray(pressure_jump, dtype=float)
    if R.shape != dp.shape or R.ndim != 1 or len(R) < 3:
        raise ValueError("laplace_fit needs matching 1D arrays of at least three drops")
    w = None if pressure_err is None else 1.0 / np.asarray(pressure_err, dtype=float)
    coef, cov = np.polyfit(1.0 / R, dp, 1, w=w, cov="unscaled" if w is not None else True)
    err = np.sqrt(np.diag(cov))
    return {"sigma": float(coef[0]), "sigma_err": float(err[0]), "offset": float(coef[1]), "offset_err": float(err[1])}


def richardson_extrapolation(spacing, values):
    """Order of convergence and limit of three results at three resolutions.

    Solves f_k = f_0 + C d_k^p for (f_0, C, p) through the three points (d_k, f_k): p from
    (f_1 - f_2) / (f_2 - f_3) = (d_1^p - d_2^p) / (d_2^p - d_3^p) by bisection on p in (0.05, 10),
    which needs the differences to have one sign (monotone convergence). Returns order p, limit f_0
    and the finest result's distance from it.
    """
    d = np.asarray(spacing, dtype=float)
    f = np.asarray(values, dtype=float)
    if d.shape != (3,) or f.shape != (3,) or not np.all(np.diff(d) < 0) or d[-1] <= 0:
        raise ValueError("richardson_extrapolation needs three positive spacings, coarsest first, and three values")
    a, b = f[0] - f[1], f[1] - f[2]
    if a == 0 or b == 0 or (a > 0) != (b > 0):
        raise ValueError(f"the values {f.tolist()} do not converge monotonically: no order of convergence")
    ratio = a / b

    def excess(p):
        return (d[0] ** p - d[1] ** p) / (d[1] ** p - d[2] ** p) - ratio

    lo, hi = 0.05, 10.0
    if excess(lo) > 0 or excess(hi) < 0:
        raise ValueError(f"the differences' ratio {ratio:.4g} implies an order of convergence outside (0.05, 10)")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) < 0 else (lo, mid)
    p = 0.5 * (lo + hi)
    C = b / (d[1] ** p - d[2] ** p)
    limit = float(f[2] - C * d[2] ** p)
    return {"order": float(p), "limit": limit, "finest_minus_limit": float(f[2] - limit)}
