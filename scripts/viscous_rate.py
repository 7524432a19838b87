"""The viscous drain on a run's l = 2 mode, frame by frame, against its fitted damping.

The l = 2 mode's flow is the strain u_mode = c1 (x, -y) + c2 (y, x) about the centre of mass that fits
the velocities best (mass-weighted least squares), with kinetic energy K_mode. A weakly damped mode
loses energy at dE/dt = -4 gamma K_mode, so at each particle frame the viscous force of the whole
flow, a_visc = a - a(eta = zeta = 0) with the other terms unchanged, gives the mode's viscous rate

    gamma_on = -sum_i m_i u_mode,i . a_visc,i / (4 K_mode),

the work that viscosity does on the mode. Where the viscous terms alone damp the mode, gamma_on is
its fitted damping; where the fitted damping is smaller, something else feeds the mode at the
difference. Beside it, gamma_self evaluates the viscous force of the strain flow alone: for an
exact strain flow 4 nu / R^2 (nu = eta / rho); the flow besides the strain (among it, at the free surface, the
exact mode's vorticity layer) makes gamma_on differ from it. The last lines give the kinetic-energy
weighted means over the frames (sum P / (4 sum K_mode)), the run's fitted damping and exact viscous
mode (/analysis), and the kinetic energy besides the mode's, K - K_mode (motion on other scales),
over the second half of the frames.

    .venv/bin/python scripts/viscous_rate.py RUN.h5 [--t-min 0]
"""

import argparse

import numpy as np

import vdwdrop
from vdwdrop import config
from vdwdrop.io import RunFile


def strain_coefficients(x, w, m):
    """(c1, c2) of the mass-weighted best fit of w by c1 (x, -y) + c2 (y, x): the symmetric traceless strain."""
    basis = (x * np.array([1.0, -1.0]), x[:, ::-1])
    A = np.array([[np.sum(m[:, None] * bi * bj) for bj in basis] for bi in basis])
    return np.linalg.solve(A, [np.sum(m[:, None] * bi * w) for bi in basis])


def strain(x, c):
    """The strain flow c1 (x, -y) + c2 (y, x) at x."""
    return c[0] * (x * np.array([1.0, -1.0])) + c[1] * x[:, ::-1]


def strain_fit(x, w, m):
    """The mass-weighted best fit of w by the strain flow."""
    return strain(x, strain_coefficients(x, w, m))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run file with particle frames")
    p.add_argument("--t-min", type=float, default=0.0, help="first frame time to use (the first frame is never used)")
    args = p.parse_args()
    run = RunFile(args.run)
    kwargs = config.integrator_kwargs(run.config)
    frames, m = run.frames, np.asarray(run.equilibrium["mass"])

    def acceleration(k, u, **extra):
        drop = vdwdrop.Drop(frames["positions"][k], velocities=u, temperature=frames["temperature"][k],
                            mass=m, density=frames["density"][k])
        return np.asarray(vdwdrop.Integrator(drop, **{**kwargs, **extra}).derivatives()[0])

    print(f"run: eta = {kwargs['eta']:g}, zeta = {kwargs['zeta']:g}")
    print("| t | K | K_mode | gamma_on | gamma_self |\n|---|---|---|---|---|")
    on_sum = self_sum = Km_sum = 0.0
    background = []
    for k, t in enumerate(frames["time"]):
        if t < args.t_min or k == 0:
            continue
        u = np.asarray(frames["velocities"][k])
        x = frames["positions"][k] - (m[:, None] * frames["positions"][k]).sum(axis=0) / m.sum()
        w = u - (m[:, None] * u).sum(axis=0) / m.sum()
        u_mode = strain_fit(x, w, m)
        K = 0.5 * float((m[:, None] * w**2).sum())
        K_mode = 0.5 * float((m[:, None] * u_mode**2).sum())
        # the inviscid terms do not depend on the velocities: one evaluation serves both flows
        inviscid = acceleration(k, u, eta=0.0, zeta=0.0)
        on = -float((m[:, None] * u_mode * (acceleration(k, u) - inviscid)).sum())
        own = -float((m[:, None] * u_mode * (acceleration(k, u_mode) - inviscid)).sum())
        on_sum, self_sum, Km_sum = on_sum + on, self_sum + own, Km_sum + K_mode
        background.append(K - K_mode)
        print(f"| {t:.0f} | {K:.4f} | {K_mode:.4f} | {on / (4 * K_mode):.6f} | {own / (4 * K_mode):.6f} |")
    a = run.analysis
    R, rho = float(a.get("radius", np.nan)), float(a.get("interior_density", np.nan))
    rest = np.mean(background[len(background) // 2:])
    print(f"weighted: gamma_on = {on_sum / (4 * Km_sum):.6f}, gamma_self = {self_sum / (4 * Km_sum):.6f} "
          f"(4 nu / R^2 = {4 * kwargs['eta'] / rho / R**2:.6f})")
    print(f"run: fitted damping {a.get('damping', np.nan):.6f}, exact viscous mode {a.get('mode_damping', np.nan):.6f}; "
          f"K - K_mode {rest:.3f} ({rest / len(m):.2e} per particle) over the second half of the frames")


if __name__ == "__main__":
    main()
