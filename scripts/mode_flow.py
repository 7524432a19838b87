"""The scheme's viscous drain on the exact viscous mode's flow, against the continuum's.

scripts/viscous_rate.py finds the run's viscous drain on its l = 2 mode 8-15 % below the exact
mode's damping at eta = 0.1 (docs/validation.md). This script separates the discrete operator from
the flow: it puts the exact mode's velocity field (theory.viscous_mode_velocity: the potential
strain plus its vorticity layer) on the run's equilibrium drop and evaluates, as viscous_rate.py
does on a run's own flow,

    gamma_on = -sum_i m_i u_s,i . a_visc,i / (4 K_s),

with u_s the mass-weighted strain fit of the field, K_s its kinetic energy and a_visc the scheme's
viscous acceleration (a - a(eta = zeta = 0)), summed over phases through the mode's cycle. Beside it
gamma_self, the same for the strain u_s alone. The continuum figures are the same quantities for a
disc of radius R and uniform density: the weak form -int grad u_s : tau dA of a traction-free
surface gives

    gamma_on = 2 eta e_s : int e dA / (rho (c1^2 + c2^2) pi R^4),   int e dA = oint sym(u n) ds,

which is 4 nu / R^2 for the strain alone. gamma_D = <2 eta int e:e dA> / <4 K> is the exact mode's
own dissipation rate, to be compared with its damping (a check of the field). If the scheme's
gamma_on / gamma_self on the exact flow matches the continuum's, its operator treats the vorticity
layer as the continuum does, and a run whose ratio is lower carries a different flow.

    .venv/bin/python scripts/mode_flow.py RUN.h5 [--phases 16]
"""

import argparse
import math

import numpy as np

import vdwdrop
from vdwdrop import config, theory
from vdwdrop.io import RunFile
from viscous_rate import strain_coefficients, strain_fit


def continuum(sigma, rho, R, eta, phases, radial=160, angular=256):
    """gamma_on, gamma_self and gamma_D of the exact mode's flow on a uniform disc (see the module text)."""
    zr, wr = np.polynomial.legendre.leggauss(radial)
    r = 0.5 * R * (zr + 1.0)
    theta = 2.0 * math.pi * np.arange(angular) / angular
    rr, tt = np.meshgrid(r, theta, indexing="ij")
    x = np.column_stack([(rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel()])
    weight = (np.outer(0.5 * R * wr * r, np.full(angular, 2.0 * math.pi / angular))).ravel()  # r dr dtheta
    edge = R * np.column_stack([np.cos(theta), np.sin(theta)])
    normal = edge / R
    step = 1e-5 * R
    on = own = dissipation = kinetic = ks = 0.0
    for phase in phases:
        def field(p):
            return theory.viscous_mode_velocity(p, sigma, rho, R, eta, phase=phase)
        u = field(x)
        c = strain_coefficients(x, u, weight)
        e_s = np.array([[c[0], c[1]], [c[1], -c[0]]])
        ub = field(edge)
        e_int = 0.5 * (ub[:, :, None] * normal[:, None, :] + normal[:, :, None] * ub[:, None, :])
        e_int = (e_int * (R * 2.0 * math.pi / angular)).sum(axis=0)
        on += 2.0 * eta * float(np.sum(e_s * e_int))
        own += 2.0 * eta * float(np.sum(e_s * e_s)) * math.pi * R**2
        ks += 0.5 * rho * (c[0] ** 2 + c[1] ** 2) * math.pi * R**4 / 2.0
        grad = np.empty((len(x), 2, 2))
        for j in range(2):
            d = np.zeros(2)
            d[j] = step
            grad[:, :, j] = (field(x + d) - field(x - d)) / (2.0 * step)
        e = 0.5 * (grad + grad.transpose(0, 2, 1))
        dissipation += 2.0 * eta * float(np.sum(weight * np.einsum("nij,nij->n", e, e)))
        kinetic += 0.5 * rho * float(np.sum(weight * np.einsum("ni,ni->n", u, u)))
    return on / (4 * ks), own / (4 * ks), dissipation / (4 * kinetic)


def angular_harmonic(x, v, m, n, width=1.0):
    """The n-th angular harmonic of the field v: in rings of the given width, the mass-weighted fit of
    v_r and v_theta by cos(n theta) and sin(n theta), put back at each particle."""
    r = np.hypot(x[:, 0], x[:, 1])
    theta = np.arctan2(x[:, 1], x[:, 0])
    c, s = np.cos(theta), np.sin(theta)
    vr, vt = v[:, 0] * c + v[:, 1] * s, -v[:, 0] * s + v[:, 1] * c
    basis = np.column_stack([np.cos(n * theta), np.sin(n * theta)])
    out_r, out_t = np.zeros_like(r), np.zeros_like(r)
    ring = np.floor(r / width).astype(int)
    for b in np.unique(ring):
        sel = ring == b
        if sel.sum() < 4:
            continue
        wts = np.sqrt(m[sel])[:, None]
        for comp, out in ((vr, out_r), (vt, out_t)):
            coef = np.linalg.lstsq(basis[sel] * wts, comp[sel] * wts[:, 0], rcond=None)[0]
            out[sel] = basis[sel] @ coef
    return np.column_stack([out_r * c - out_t * s, out_r * s + out_t * c])


RINGS = (0.0, 0.5, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0)


def ring_profile(x, w, fit, m, R):
    """Per ring of RINGS: sum m w_l2 . fit and sum m fit . fit, for the radial and the tangential
    components (w_l2 the run's l = 2 harmonic)."""
    r = np.hypot(x[:, 0], x[:, 1])
    n = x / np.maximum(r, 1e-12)[:, None]
    t = np.column_stack([-n[:, 1], n[:, 0]])
    w2 = angular_harmonic(x, w, m, 2)
    out = np.zeros((len(RINGS) - 1, 4))
    for j in range(len(RINGS) - 1):
        sel = (r >= RINGS[j] * R) & (r < RINGS[j + 1] * R)
        for col, e in ((0, n), (2, t)):
            a, b = np.sum(w2[sel] * e[sel], axis=1), np.sum(fit[sel] * e[sel], axis=1)
            out[j, col] = np.sum(m[sel] * a * b)
            out[j, col + 1] = np.sum(m[sel] * b * b)
    return out


def to_circle(x, m):
    """x mapped by the area-preserving affine map that takes its mass-weighted gyration ellipse to a circle."""
    g = np.einsum("n,ni,nj->ij", m, x, x) / m.sum()
    vals, vecs = np.linalg.eigh(g)
    stretch = vecs @ np.diag((vals / math.sqrt(vals.prod())) ** -0.5) @ vecs.T
    return x @ stretch.T


def frames_table(run, kwargs, m, sigma, rho, R, eta):
    """Per frame: the run's flow w fitted by the exact mode's fields at two phases a quarter-cycle apart,
    and gamma_on (on the run's strain fit) split between the fitted exact flow and the rest."""
    frames = run.frames
    print("| t | K | K_mode | exact fit's share of K | gamma_on | from the exact fit | from the rest | its l = 2 part | rest's K beyond R - 2h |")
    print("|---|---|---|---|---|---|---|---|---|")
    sums = np.zeros(4)
    ring_sums = 0.0
    h = kwargs["h"]
    for k, t in enumerate(frames["time"]):
        if k == 0:
            continue
        pos = np.asarray(frames["positions"][k])
        x = pos - (m[:, None] * pos).sum(axis=0) / m.sum()
        u = np.asarray(frames["velocities"][k])
        w = u - (m[:, None] * u).sum(axis=0) / m.sum()
        # the exact fields are evaluated on the drop mapped back to a circle (the area-preserving affine
        # map of its gyration ellipse), so that their vorticity layer follows the deformed surface
        xc = to_circle(x, m)
        fields = [theory.viscous_mode_velocity(xc, sigma, rho, R, eta, phase=ph) for ph in (0.0, 0.5 * math.pi)]
        A = np.array([[np.sum(m[:, None] * f * g) for g in fields] for f in fields])
        c = np.linalg.solve(A, [np.sum(m[:, None] * f * w) for f in fields])
        fit = c[0] * fields[0] + c[1] * fields[1]
        rest = w - fit
        us = strain_fit(x, w, m)
        ks = 0.5 * float((m[:, None] * us**2).sum())
        K = 0.5 * float((m[:, None] * w**2).sum())
        drop = vdwdrop.Drop(pos, velocities=fit, temperature=frames["temperature"][k], mass=m,
                            density=frames["density"][k])

        def viscous(v):
            drop.velocities = v
            return (np.asarray(vdwdrop.Integrator(drop, **kwargs).derivatives()[0])
                    - np.asarray(vdwdrop.Integrator(drop, **{**kwargs, "eta": 0.0, "zeta": 0.0}).derivatives()[0]))

        on_fit = -float((m[:, None] * us * viscous(fit)).sum())
        rest_l2 = angular_harmonic(x, rest, m, 2)
        on_rest_l2 = -float((m[:, None] * us * viscous(rest_l2)).sum())
        on_rest = -float((m[:, None] * us * viscous(rest)).sum())
        k_fit = 0.5 * float((m[:, None] * fit**2).sum())
        r = np.hypot(x[:, 0], x[:, 1])
        k_rest = 0.5 * float((m[:, None] * rest**2).sum())
        outer = 0.5 * float((m[r > R - 2 * h, None] * rest[r > R - 2 * h] ** 2).sum())
        sums += [on_fit, on_rest, ks, on_rest_l2]
        ring_sums += ring_profile(xc, w, fit, m, R)
        print(f"| {t:.0f} | {K:.4f} | {ks:.4f} | {k_fit / K:.3f} | {(on_fit + on_rest) / (4 * ks):.6f} | "
              f"{on_fit / (4 * ks):.6f} | {on_rest / (4 * ks):.6f} | {on_rest_l2 / (4 * ks):.6f} | {outer / k_rest:.2f} |")
    edges = R * np.array(RINGS)
    print("\nthe run's l = 2 flow against the exact fit's, ring by ring (sums over the frames): "
          "<w_l2, fit> / <fit, fit> for the radial and the tangential component")
    eq = run.equilibrium
    x0 = np.asarray(eq["positions"]) - (m[:, None] * np.asarray(eq["positions"])).sum(axis=0) / m.sum()
    r0, rho0 = np.hypot(x0[:, 0], x0[:, 1]), np.asarray(eq["density"])
    print("| ring (r / R) | radial | tangential | equilibrium density / interior |\n|---|---|---|---|")
    for j in range(len(RINGS) - 1):
        num_r, den_r, num_t, den_t = ring_sums[j]
        ring = (r0 >= RINGS[j] * R) & (r0 < RINGS[j + 1] * R)
        print(f"| {RINGS[j]:.2f}-{RINGS[j + 1]:.2f} | {num_r / den_r:.3f} | {num_t / den_t:.3f} | "
              f"{rho0[ring].mean() / rho:.3f} |")
    print(f"weighted over the frames: gamma_on = {(sums[0] + sums[1]) / (4 * sums[2]):.6f}, of which the exact fit "
          f"{sums[0] / (4 * sums[2]):.6f} and the rest {sums[1] / (4 * sums[2]):.6f} (its l = 2 part {sums[3] / (4 * sums[2]):.6f})")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run file (its equilibrium drop, configuration and analysis are used)")
    p.add_argument("--phases", type=int, default=16, help="phases through the mode's cycle (default 16)")
    p.add_argument("--frames", action="store_true",
                   help="also split each particle frame's drain between the exact mode's flow fitted to it and the rest")
    args = p.parse_args()
    run = RunFile(args.run)
    kwargs = config.integrator_kwargs(run.config)
    eq, a = run.equilibrium, run.analysis
    m = np.asarray(eq["mass"])
    pos = np.asarray(eq["positions"])
    x = pos - (m[:, None] * pos).sum(axis=0) / m.sum()
    sigma, rho, R = float(a["sigma_laplace"]), float(a["interior_density"]), float(a["radius"])
    eta = kwargs["eta"]
    gamma, omega = theory.viscous_normal_mode(sigma, rho, R, eta)
    phases = 2.0 * math.pi * np.arange(args.phases) / args.phases

    def viscous(u):
        drop = vdwdrop.Drop(pos, velocities=u, temperature=eq["temperature"], mass=m, density=eq["density"])
        return (np.asarray(vdwdrop.Integrator(drop, **kwargs).derivatives()[0])
                - np.asarray(vdwdrop.Integrator(drop, **{**kwargs, "eta": 0.0, "zeta": 0.0}).derivatives()[0]))

    on = own = ks = 0.0
    for phase in phases:
        u = theory.viscous_mode_velocity(x, sigma, rho, R, eta, phase=phase)
        us = strain_fit(x, u, m)
        on -= float((m[:, None] * us * viscous(u)).sum())
        own -= float((m[:, None] * us * viscous(us)).sum())
        ks += 0.5 * float((m[:, None] * us**2).sum())
    if args.frames:
        frames_table(run, kwargs, m, sigma, rho, R, eta)
    c_on, c_self, c_d = continuum(sigma, rho, R, eta, phases)
    lamb = 4.0 * eta / rho / R**2
    print(f"drop: N = {len(m)}, R = {R:.3f}, rho = {rho:.4f}, sigma (Laplace) = {sigma:.3f}, eta = {eta:g}")
    print(f"exact mode: damping {gamma:.6f}, period {2 * math.pi / omega:.2f}, "
          f"vorticity layer (2 nu / omega)^1/2 = {math.sqrt(2 * eta / rho / omega):.2f}; 4 nu / R^2 = {lamb:.6f}")
    print("| on the exact mode's flow | gamma_on | gamma_self | gamma_on / gamma_self |\n|---|---|---|---|")
    print(f"| scheme (the drop's particles) | {on / (4 * ks):.6f} | {own / (4 * ks):.6f} | {on / own:.3f} |")
    print(f"| continuum (uniform disc) | {c_on:.6f} | {c_self:.6f} | {c_on / c_self:.3f} |")
    print(f"exact flow's dissipation rate gamma_D = {c_d:.6f} (its damping {gamma:.6f})")


if __name__ == "__main__":
    main()
