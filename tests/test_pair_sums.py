"""The integrator's pair sums against a direct NumPy evaluation of physics.md sections 3-5.

The C++ passes sum several rows at once in SIMD lanes over a padded neighbour layout; this oracle
sums each particle's neighbours one by one from a brute-force search, so a lane mixing rows, a
padding slot adding something, or a lost neighbour shows up here.
"""

import numpy as np
import pytest

import vdwdrop


def _drop(nx, ny, seed, uniform_mass):
    rng = np.random.default_rng(seed)
    d = vdwdrop.Drop.lattice(nx, ny)
    n = d.size if hasattr(d, "size") else len(d.positions)
    x = d.positions + rng.uniform(-0.08, 0.08, size=(n, 2))
    u = rng.normal(0, 0.05, size=(n, 2))
    T = 0.2 + 0.02 * rng.uniform(-1, 1, n)
    m = np.ones(n) if uniform_mass else 1 + 0.1 * rng.uniform(-1, 1, n)
    rho = 1.8 + 0.05 * rng.uniform(-1, 1, n)
    return vdwdrop.Drop(x, velocities=u, temperature=T, mass=m, density=rho)


def _gradients(kernel, x):
    """x_ij, r_ij and grad_i W_ij = x_ij / r dW/dr for every ordered pair (zero for i == j)."""
    xij = x[:, None, :] - x[None, :, :]
    r = np.sqrt((xij**2).sum(-1))
    dw = kernel.dwdr(r.ravel()).reshape(r.shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(r > 0, dw / r, 0.0)
    return xij, r, f[..., None] * xij


def _correction(A, none, full):
    """L_i = w A_i^-1 + (1 - w) I, w from the smaller eigenvalue of A_i's symmetric part."""
    sym = 0.5 * (A + np.swapaxes(A, 1, 2))
    lam = np.linalg.eigvalsh(sym)[:, 0]
    w = np.clip((lam - none) / (full - none), 0, 1)
    L = np.empty_like(A)
    for i, wi in enumerate(w):
        L[i] = np.eye(2) if wi == 0 else wi * np.linalg.inv(A[i]) + (1 - wi) * np.eye(2)
    return L


def reference(d, p, kernel, cohesive_kernel):
    x, u, T, m, rho = d.positions, d.velocities, d.temperature, d.mass, d.density
    xij, r, g = _gradients(kernel, x)
    V = m / rho
    xji = -xij
    # A_i = sum_j V_j grad_i W_ij (x) x_ji;  B_i = sum_j V_j u_ji (x) grad_i W_ij
    A = np.einsum("j,ija,ijb->iab", V, g, xji)
    uji = u[None, :, :] - u[:, None, :]
    B = np.einsum("j,ija,ijb->iab", V, uji, g)
    L = _correction(A, p["kgc_none"], p["kgc_full"]) if p["kgc"] else np.tile(np.eye(2), (len(x), 1, 1))
    J = B @ np.swapaxes(L, 1, 2)
    pr = rho * p["k"] * T / (1 - p["beta"] * rho)
    S = p["eta"] * (J + np.swapaxes(J, 1, 2))
    iso = (p["zeta"] - p["eta"]) * np.trace(J, axis1=1, axis2=2) - pr
    S = S + iso[:, None, None] * np.eye(2)
    P = S / (rho**2)[:, None, None]
    if p["kgc"] and p["kgc_form"] == "variational":
        # G_ij = L_i grad_i W_ij; momentum pair term P_i L_i g + P_j L_j g
        G = np.einsum("iab,ijb->ija", L, g)
        Gj = np.einsum("jab,ijb->ija", L, g)
        PG = np.einsum("iab,ijb->ija", P, G) + np.einsum("jab,ijb->ija", P, Gj)
    else:
        # G_ij = (L_i + L_j)/2 grad_i W_ij
        Lm = 0.5 * (L[:, None] + L[None, :])
        G = np.einsum("ijab,ijb->ija", Lm, g)
        PG = np.einsum("ijab,ijb->ija", P[:, None] + P[None, :], G)
    acc = np.einsum("j,ija->ia", m, PG)
    uij = -uji
    drho = np.einsum("j,ija,ija->i", m, uij, G)
    if p["work"] == "own":  # -sum_j m_j S_i/rho_i^2 : (u_ij (x) G_ij)
        work = -np.einsum("j,ija,ija->i", m, uij, np.einsum("iab,ijb->ija", P, G))
    else:  # -1/2 sum_j m_j u_ij . (the momentum pair term)
        work = -0.5 * np.einsum("j,ija,ija->i", m, uij, PG)
    reg = p["heat_regulariser"] * p["h"] ** 2
    # delta-SPH: drho_i/dt += delta h c0 sum_j 2 (rho_j - rho_i) (x_ji . grad_i W_ij) V_j / (r^2 + eps h^2)
    drho = drho + 2 * p["delta"] * p["h"] * p["delta_sound_speed"] * np.einsum(
        "ij,ij,j->i", rho[None, :] - rho[:, None], -(xij * g).sum(-1) / (r**2 + reg), V)
    heat = 2 * p["kappa"] * np.einsum(
        "j,ij,ij->i", m, -(xij * g).sum(-1), (T[None, :] - T[:, None]) / (rho[:, None] * rho[None, :] * (r**2 + reg))
    )
    # cohesive du_i/dt = 2 a sum_j m_j grad_i W^H_ij
    _, _, gh = _gradients(cohesive_kernel, x)
    acoh = 2 * p["alpha"] * np.einsum("j,ija->ia", m, gh)
    acc = acc + acoh
    if p["interface_relaxation"] > 0 and p["density"] == "continuity":
        # drho_i/dt += w_i (rho^T_i - rho_i) / tau, w_i = min(1, |a^coh_i| / a_full), rho^T = rho^N
        # or, capped, min(rho^N_i, max_j rho_j) over j = i and i's neighbours within 2h
        W = kernel.w(r.ravel()).reshape(r.shape)
        raw = W @ m
        target = raw / (W @ (m / raw))
        if p["relaxation_cap"]:
            target = np.minimum(target, np.where(W > 0, rho[None, :], -np.inf).max(axis=1))
        w = np.minimum(1.0, np.linalg.norm(acoh, axis=1) / p["interface_acceleration"])
        drho = drho + w * (target - rho) / p["interface_relaxation"]
    dT = (work + heat) / (0.5 * p["xi"] * p["k"])
    return acc, drho, dT, J, L


@pytest.mark.parametrize(
    "nx, ny, kw, uniform_mass",
    [
        (13, 11, {"kgc": True}, True),  # 143 particles: the last lane chunk is partial
        (13, 11, {"kgc": True, "kgc_form": "mean"}, True),
        (13, 11, {"kgc": True, "interface_relaxation": 0.5, "interface_acceleration": 0.3}, True),
        (12, 11, {"kgc": True, "interface_relaxation": 0.5, "interface_acceleration": 0.3, "relaxation_cap": False}, False),
        (9, 7, {}, False),
        (10, 10, {"kernel": "cubic", "kgc": True, "work": "symmetric"}, False),
        (10, 10, {"kernel": "cubic", "kgc": True, "kgc_form": "mean", "work": "symmetric"}, False),
        (8, 9, {"kernel": "wendland_c2", "eta": 0.1, "zeta": 0.3, "kgc": True, "delta": 0.1}, True),
        (9, 8, {"density": "summation", "kgc": True}, False),
        (8, 8, {"density": "normalised_summation"}, True),
    ],
)
@pytest.mark.parametrize("threads", [1, 2])
def test_pair_sums_equal_direct_evaluation(nx, ny, kw, uniform_mass, threads):
    vdwdrop.set_num_threads(threads)
    d = _drop(nx, ny, seed=nx * ny, uniform_mass=uniform_mass)
    rho_given = d.density.copy()
    integ = vdwdrop.Integrator(d, **kw)
    acc, drho, dT = integ.derivatives()
    # The summation treatments replace the density by rho_i = sum_j m_j W_ij (normalised: divided by
    # sum_j (m_j / rho_j) W_ij over those sums); the continuity density is the one given.
    x, m = d.positions, d.mass
    r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    W = integ.kernel.w(r.ravel()).reshape(r.shape)
    raw = W @ m
    expected = {"continuity": rho_given, "summation": raw, "normalised_summation": raw / (W @ (m / raw))}
    assert np.allclose(d.density, expected[integ.parameters["density"]], rtol=1e-13, atol=0)
    ref_acc, ref_drho, ref_dT, ref_J, ref_L = reference(d, integ.parameters, integ.kernel, integ.cohesive_kernel)
    # Both sides sum the same terms in other orders: agreement to round-off of the largest term.
    assert np.allclose(integ.correction_matrices(), ref_L, rtol=0, atol=1e-12)
    assert np.allclose(integ.velocity_gradient(), ref_J, rtol=0, atol=1e-12 * np.abs(ref_J).max())
    assert np.allclose(acc, ref_acc, rtol=0, atol=1e-11 * np.abs(ref_acc).max())
    assert np.allclose(drho, ref_drho, rtol=0, atol=1e-11 * np.abs(ref_drho).max())
    assert np.allclose(dT, ref_dT, rtol=0, atol=1e-11 * np.abs(ref_dT).max())
    # The sums are not trivially zero: the drop has an edge, a flow and a temperature field.
    assert np.abs(ref_drho).max() > 1e-3 and np.abs(ref_dT).max() > 1e-3


@pytest.mark.parametrize("threads", [1, 2])
def test_pair_sums_with_particles_in_random_index_order(threads):
    # Short supports (h = H = 0.5, about ten neighbours within 2H + skin) and 900 particles in
    # random index order: most Verlet rows span more 64-index words than they have entries, so the
    # list build orders them by sorting; rows of the ordered drop take the bitmap path instead.
    vdwdrop.set_num_threads(threads)
    d = _drop(30, 30, seed=7, uniform_mass=False)
    order = np.random.default_rng(8).permutation(len(d.positions))
    d = vdwdrop.Drop(d.positions[order], velocities=d.velocities[order], temperature=d.temperature[order],
                     mass=d.mass[order], density=d.density[order])
    integ = vdwdrop.Integrator(d, h=0.5, H=0.5, kgc=False)
    acc, drho, dT = integ.derivatives()
    ref_acc, ref_drho, ref_dT, ref_J, _ = reference(d, integ.parameters, integ.kernel, integ.cohesive_kernel)
    assert np.allclose(integ.velocity_gradient(), ref_J, rtol=0, atol=1e-12 * np.abs(ref_J).max())
    assert np.allclose(acc, ref_acc, rtol=0, atol=1e-11 * np.abs(ref_acc).max())
    assert np.allclose(drho, ref_drho, rtol=0, atol=1e-11 * np.abs(ref_drho).max())
    assert np.allclose(dT, ref_dT, rtol=0, atol=1e-11 * np.abs(ref_dT).max())
    assert np.abs(ref_drho).max() > 1e-3 and np.abs(ref_dT).max() > 1e-3


@pytest.mark.parametrize("kernel", ["hyperbolic", "cubic", "wendland_c2"])
@pytest.mark.parametrize("uniform_mass", [True, False])
@pytest.mark.parametrize("threads", [1, 2])
def test_cohesive_density_equals_direct_evaluation(kernel, uniform_mass, threads):
    # The energy samples' rho^H_i = sum_j m_j W^H_ij (self included), summed in lanes of 8 rows over
    # the long Verlet list (143 particles: a partial last chunk), against a direct sum.
    vdwdrop.set_num_threads(threads)
    d = _drop(13, 11, seed=5, uniform_mass=uniform_mass)
    integ = vdwdrop.Integrator(d, kernel=kernel)
    integ.run(2)  # the lists exist and still cover the pairs: the lane path
    x, m = d.positions, d.mass
    r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    ref = (m[None, :] * integ.cohesive_kernel.w(r.ravel()).reshape(r.shape)).sum(axis=1)
    rho_h = integ.cohesive_density()
    assert np.allclose(rho_h, ref, rtol=1e-13, atol=0)
    assert integ.energy()["cohesive"] == pytest.approx(-integ.parameters["alpha"] * (m * ref).sum(), rel=1e-13)


def test_density_diffusion_conserves_sum_of_volume_weighted_rates():
    # delta-SPH adds D_i = delta h c0 sum_j 2 (rho_j - rho_i) F_ij V_j with F_ij = F_ji, so
    # sum_i V_i D_i = 0 (it moves density between particles, conserving sum_i m_i ln rho_i).
    d = _drop(10, 9, seed=3, uniform_mass=False)
    off = vdwdrop.Integrator(d.copy(), kgc=True).derivatives()[1]
    on = vdwdrop.Integrator(d.copy(), kgc=True, delta=0.1).derivatives()[1]
    diffusion = on - off
    V = d.mass / d.density
    assert np.abs(diffusion).max() > 1e-2
    assert abs(np.dot(V, diffusion)) < 1e-12 * np.abs(V * diffusion).sum()
