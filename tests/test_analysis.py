"""Shape measures, the oscillation fit and the linear theory."""

import math

import numpy as np
import pytest
from scipy import optimize

import vdwdrop
from vdwdrop import analysis, theory


def lattice_disc(R=20.5, d=0.7266):
    g = np.arange(-int(R / d) - 2, int(R / d) + 3) * d
    x = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    return x[np.hypot(x[:, 0], x[:, 1]) < R]


@pytest.mark.parametrize("lam", [1.2, 1.5, 2.0, 3.0, 4.0, 5.0])
def test_sheared_uniform_disc_has_requested_aspect_ratio(lam):
    x = lattice_disc()
    d = vdwdrop.Drop(x + [1.0, -2.0])
    d.deform(lam)
    assert analysis.aspect_ratio_fixed(d.positions) == pytest.approx(lam, rel=0.02)
    assert analysis.aspect_ratio_principal(d.positions) == pytest.approx(lam, rel=0.02)
    # semi-axes a = (1 + e) R along y and b = R / (1 + e): for lambda = 4, a = 41, b = 10.25
    if lam == 4.0:
        y = d.positions - d.centre_of_mass()
        assert np.abs(y[:, 1]).max() == pytest.approx(41.0, rel=0.02)
        assert np.abs(y[:, 0]).max() == pytest.approx(10.25, rel=0.03)


def test_fixed_aspect_ratio_crosses_one_principal_does_not():
    x = lattice_disc(10.0)
    oblate = x * [1.5, 1 / 1.5]
    assert analysis.aspect_ratio_fixed(oblate) < 1 < analysis.aspect_ratio_principal(oblate)
    rot = np.array([[0.8, -0.6], [0.6, 0.8]])
    assert analysis.aspect_ratio_principal(oblate @ rot.T) == pytest.approx(analysis.aspect_ratio_principal(oblate))


def test_roundness_of_circle_and_square():
    assert analysis.roundness(lattice_disc()) < 0.01
    g = np.arange(50) * 0.75
    square = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    assert analysis.roundness(square) > 0.1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fit_recovers_damped_oscillation_from_noisy_signal(seed):
    rng = np.random.default_rng(seed)
    t = np.arange(0, 400, 0.1)
    A, gamma, T, c = 1.2, 0.008, 73.0, 0.02
    y = A * np.exp(-gamma * t) * np.cos(2 * np.pi * t / T) + c + rng.normal(0, 0.02, t.size)
    fit = analysis.fit_oscillation(t, np.exp(y))
    for key, true in (("period", T), ("damping", gamma), ("amplitude", A)):
        assert abs(fit[key] - true) < 5 * fit[key + "_err"] + 1e-3 * true, key
        assert fit[key + "_err"] < 0.05 * true
    assert fit["rms_residual"] == pytest.approx(0.02, rel=0.1)


def test_fit_refuses_a_signal_that_does_not_oscillate():
    t = np.linspace(0, 10, 100)
    with pytest.raises(ValueError, match="oscillation"):
        analysis.fit_oscillation(t, np.exp(np.exp(-t)))


def test_linear_theory_formulas():
    sigma, rho, R, eta = 3.9, 1.894, 20.5, 1.0
    lin = analysis.linear_theory(sigma, rho, R, eta)
    assert lin["omega2"] == pytest.approx(math.sqrt(6 * sigma / (rho * R**3)))
    assert lin["gamma2"] == pytest.approx(4 * (eta / rho) / R**2)
    assert lin["period"] == pytest.approx(2 * math.pi / math.sqrt(lin["omega2"] ** 2 - lin["gamma2"] ** 2))
    assert analysis.reynolds_number(rho, sigma, R, eta) == pytest.approx(math.sqrt(rho * sigma * R))
    assert analysis.equivalent_radius(2500, 1.894427) == pytest.approx(20.50, abs=0.01)
    assert theory.rayleigh_frequency(1.0, 1.0, 1.0, mode=3) == pytest.approx(math.sqrt(24))


def test_viscous_normal_mode_limits():
    # Weak viscosity: Rayleigh's frequency and Lamb's 4 nu / R^2, less a boundary-layer correction
    # that shrinks as Oh^(1/2) (the same coefficient at two Ohnesorge numbers a decade apart).
    sigma, rho, R = 3.4, 1.9, 20.0
    w2, g2 = theory.rayleigh_frequency(sigma, rho, R), theory.viscous_damping(1.0, rho, R)
    oh = lambda eta: eta / math.sqrt(rho * sigma * R)
    coefficient = []
    for eta in (1e-4, 1e-3):
        gamma, omega = theory.viscous_normal_mode(sigma, rho, R, eta)
        assert omega == pytest.approx(w2, rel=1e-5)
        assert gamma == pytest.approx(g2 * eta, rel=1e-2)
        coefficient.append((1 - gamma / (g2 * eta)) / math.sqrt(oh(eta)))
    assert coefficient[0] == pytest.approx(coefficient[1], rel=0.01)
    assert coefficient[0] > 0  # the surface layer lowers the damping
    assert theory.viscous_normal_mode(sigma, rho, R, 0.0) == (0.0, pytest.approx(w2))
    with pytest.raises(ValueError, match="sigma"):
        theory.viscous_normal_mode(-1.0, rho, R, 1.0)
    with pytest.raises(RuntimeError, match="overdamped"):
        theory.viscous_normal_mode(1.0, 1.0, 1.0, 5.0)


def test_surface_tension_from_mode_inverts_the_viscous_normal_mode():
    # The sigma whose exact mode has the measured frequency: the mode's own sigma back, Rayleigh's
    # omega^2 rho R^3 / 6 without viscosity, and above it with (viscosity slows the mode).
    rho, R = 1.894, 20.5
    for sigma, eta in ((3.6, 1.0), (3.6, 0.1), (1.2, 2.0)):
        omega = theory.viscous_normal_mode(sigma, rho, R, eta)[1]
        assert theory.surface_tension_from_mode(omega, rho, R, eta) == pytest.approx(sigma, rel=1e-9)
        assert theory.surface_tension_from_mode(omega, rho, R, eta) > omega**2 * rho * R**3 / 6
    omega = theory.rayleigh_frequency(3.6, rho, R)
    assert theory.surface_tension_from_mode(omega, rho, R, 0.0) == pytest.approx(3.6, rel=1e-12)
    with pytest.raises(ValueError, match="omega"):
        theory.surface_tension_from_mode(-1.0, rho, R, 1.0)


def test_viscous_normal_mode_tends_to_the_plane_viscous_surface():
    # Large mode number n at fixed wavenumber k = n/R: Lamb's exact dispersion relation of capillary
    # waves on a deep viscous liquid, (s + 2 nu k^2)^2 + sigma k^3 / rho = 4 nu^2 k^3 (k^2 + s/nu)^(1/2),
    # an independent solution of the same boundary conditions.
    nu, k = 0.05, 1.0
    def plane(v):
        s = complex(*v)
        d = (s + 2 * nu * k * k) ** 2 + k**3 - 4 * nu * nu * k**3 * np.sqrt(k * k + s / nu)
        return [d.real, d.imag]
    sol = optimize.root(plane, [-2 * nu * k * k, 1.0])
    gamma_plane, omega_plane = -sol.x[0], sol.x[1]
    gamma, omega = theory.viscous_normal_mode(1.0, 1.0, 160 / k, nu, mode=160)
    assert gamma == pytest.approx(gamma_plane, rel=0.01)
    assert omega == pytest.approx(omega_plane, rel=0.001)
    assert gamma_plane < 2 * nu * k * k  # 16 % below the potential-flow damping here


def test_viscous_mode_velocity_solves_the_mode_and_dissipates_at_its_damping():
    # The exact mode's field: divergence-free, free of tangential stress and with unit radial velocity
    # amplitude at r = R, potential flow without viscosity, and its mean dissipation 2 eta <int e:e dA>
    # equal to 4 gamma <K>, the energy balance of a weakly damped oscillation (an independent check of
    # the null vector against the mode's damping).
    sigma, rho, R, eta = 3.57, 1.894, 20.5, 0.1
    gamma = theory.viscous_normal_mode(sigma, rho, R, eta)[0]
    tau = math.sqrt(rho * R**3 / sigma)
    step = 1e-5 * R

    def gradient(x, phase):
        g = np.empty((len(x), 2, 2))
        for j in range(2):
            d = np.zeros(2)
            d[j] = step
            g[:, :, j] = (theory.viscous_mode_velocity(x + d, sigma, rho, R, eta, phase=phase)
                          - theory.viscous_mode_velocity(x - d, sigma, rho, R, eta, phase=phase)) / (2 * step)
        return g

    theta = np.linspace(0.0, 2 * math.pi, 64, endpoint=False)
    edge = R * np.column_stack([np.cos(theta), np.sin(theta)])
    normal, tangent = edge / R, np.column_stack([-np.sin(theta), np.cos(theta)])
    for phase in (0.0, 1.0):
        u = theory.viscous_mode_velocity(edge, sigma, rho, R, eta, phase=phase)
        g = gradient(edge, phase)
        scale = np.abs(g).max()
        assert np.abs(g[:, 0, 0] + g[:, 1, 1]).max() < 1e-7 * scale
        assert np.abs(np.einsum("ni,nij,nj->n", tangent, g + g.transpose(0, 2, 1), normal)).max() < 1e-7 * scale
        ur = np.einsum("ni,ni->n", u, normal) * tau / R
        assert np.hypot(*np.linalg.lstsq(np.column_stack([np.cos(2 * theta), np.sin(2 * theta)]), ur,
                                         rcond=None)[0]) == pytest.approx(1.0, rel=1e-9)
    inner = 0.3 * edge
    assert theory.viscous_mode_velocity(inner, sigma, rho, R, 1e-7) == pytest.approx(
        theory.viscous_mode_velocity(inner, sigma, rho, R, 0.0), rel=1e-4, abs=1e-6)
    zr, wr = np.polynomial.legendre.leggauss(120)
    r = 0.5 * R * (zr + 1)
    rr, tt = np.meshgrid(r, theta, indexing="ij")
    x = np.column_stack([(rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel()])
    area = np.outer(0.5 * R * wr * r, np.full(len(theta), 2 * math.pi / len(theta))).ravel()
    dissipation = kinetic = 0.0
    for phase in np.linspace(0.0, 2 * math.pi, 8, endpoint=False):
        e = gradient(x, phase)
        e = 0.5 * (e + e.transpose(0, 2, 1))
        u = theory.viscous_mode_velocity(x, sigma, rho, R, eta, phase=phase)
        dissipation += 2 * eta * np.sum(area * np.einsum("nij,nij->n", e, e))
        kinetic += 0.5 * rho * np.sum(area * np.einsum("ni,ni->n", u, u))
    assert dissipation / (4 * kinetic) == pytest.approx(gamma, rel=2e-3)
    with pytest.raises(ValueError, match="shape"):
        theory.viscous_mode_velocity(np.zeros(3), sigma, rho, R, eta)


def test_planar_surface_tension_tends_to_square_gradient_theory_near_the_critical_point():
    # Near T_c the interface is wide beside H, the attraction's gradient expansion becomes exact and
    # the mean-field profile's sigma tends to van der Waals' square-gradient integral (an independent
    # quadrature over rho, no profile); far below T_c the sharp profile departs from it.
    Tc = theory.critical_point()[0]
    near = theory.planar_surface_tension(0.9 * Tc, dz=0.05)
    assert near.sigma / theory.square_gradient_surface_tension(0.9 * Tc) == pytest.approx(1.0, abs=0.015)
    assert near.width > 3 * 2.7  # wide beside H
    cold = theory.planar_surface_tension(0.2, dz=0.05)
    assert cold.sigma / theory.square_gradient_surface_tension(0.2) < 0.9
    assert theory.planar_surface_tension(0.2, dz=0.025).sigma == pytest.approx(cold.sigma, rel=1e-4)  # grid-converged
    rl, rg = theory.coexistence(0.2)
    assert cold.density[0] == pytest.approx(rl, rel=1e-9) and cold.density[-1] == pytest.approx(rg, rel=1e-3)


def test_hexatic_order_of_triangular_square_and_random_points():
    i, j = np.meshgrid(np.arange(30), np.arange(30))
    tri = np.stack([i + 0.5 * (j % 2), j * np.sqrt(3) / 2], axis=-1).reshape(-1, 2)
    inner = np.linalg.norm(tri - tri.mean(axis=0), axis=1) < 10
    assert analysis.hexatic_order(tri, inner) == pytest.approx(1.0, abs=1e-9)
    rng = np.random.default_rng(0)
    random = rng.uniform(0, 30, size=(900, 2))
    assert analysis.hexatic_order(random, np.linalg.norm(random - 15, axis=1) < 10) < 0.5
    square = np.stack([i, j], axis=-1).reshape(-1, 2).astype(float) + rng.normal(0, 1e-6, size=(900, 2))
    assert analysis.hexatic_order(square, np.linalg.norm(square - 14.5, axis=1) < 10) < 0.5


def test_clustering_index_of_lattice_and_paired_lattice():
    g = np.arange(30) * 0.75
    lattice = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    assert analysis.clustering_index(lattice) == 0.0
    paired = np.concatenate([lattice, lattice + [0.1, 0.0]])  # every particle has a partner 0.1 away
    assert analysis.clustering_index(paired) == 1.0
    half = np.concatenate([lattice, lattice[: len(lattice) // 2] + [0.05, 0.05]])
    assert analysis.clustering_index(half) == pytest.approx(2 * (len(lattice) // 2) / len(half))
    np.testing.assert_allclose(analysis.nearest_neighbour_distances(lattice), 0.75)


def test_laplace_fit_recovers_sigma_from_synthetic_drops():
    rng = np.random.default_rng(3)
    R = np.array([11.6, 15.4, 20.5, 24.6, 30.8])
    sigma, c = 3.9, -0.05
    err = np.full(R.shape, 0.004)
    dp = sigma / R + c + rng.normal(0, 0.004, R.shape)
    fit = analysis.laplace_fit(R, dp, err)
    assert abs(fit["sigma"] - sigma) < 4 * fit["sigma_err"] and fit["sigma_err"] < 0.3
    assert abs(fit["offset"] - c) < 4 * fit["offset_err"]
    with pytest.raises(ValueError, match="three drops"):
        analysis.laplace_fit(R[:2], dp[:2])


def test_richardson_extrapolation_recovers_order_and_limit():
    d = np.array([0.75, 0.528, 0.375])
    fit = analysis.richardson_extrapolation(d, 176.0 - 12.0 * d**2.3)
    assert fit["order"] == pytest.approx(2.3, rel=1e-9)
    assert fit["limit"] == pytest.approx(176.0, rel=1e-12)
    with pytest.raises(ValueError, match="monotonically"):
        analysis.richardson_extrapolation(d, [1.0, 2.0, 1.5])
    with pytest.raises(ValueError, match="spacings"):
        analysis.richardson_extrapolation(d[::-1], [1.0, 2.0, 3.0])
