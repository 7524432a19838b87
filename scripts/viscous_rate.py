"""The damping rate that the viscous terms' power implies, frame by frame, against the measured one.

For a weakly damped mode x'' + 2 gamma x' + omega^2 x = 0 the energy E = K + U decays as
dE/dt = -4 gamma K, K the kinetic energy. So at each particle frame of a run the scheme's viscous
power P = -sum_i m_i u_i . (a_i - a_i^inviscid) (the run's eta and zeta against eta = zeta = 0, the
other terms unchanged) gives gamma_v = P / (4 K), with K = 1/2 sum_i m_i |u_i - u_cm|^2. Where the
viscous terms alone damp the oscillation, gamma_v equals the fitted damping; where gamma_v exceeds
it, something else feeds the oscillation at the difference. The last line gives the kinetic-energy
weighted mean, sum P / (4 sum K) over the frames, beside the run's fitted damping and its exact viscous
mode (/analysis). The l = 2 mode's own flow is the strain u = G x (G symmetric and traceless, fitted to
the velocities about the centre of mass, weighted by mass); its gamma_v is the scheme's viscous power on
that flow alone over 4 K_mode, which for an exact strain flow is 4 nu / R^2 (nu = eta / rho). The
kinetic energy besides the mode's, K - K_mode, is the motion on other scales. The thermal velocities add to K and to P alike; at rest they carry K ~ 0.03 (N = 2500).

    .venv/bin/python scripts/viscous_rate.py RUN.h5 [--t-min 0]
"""

import argparse

import numpy as np

import vdwdrop
from vdwdrop import config
from vdwdrop.io import RunFile


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run file with particle frames")
    p.add_argument("--t-min", type=float, default=0.0, help="first frame time to use (the shear's first frames excluded)")
    args = p.parse_args()
    run = RunFile(args.run)
    kwargs = config.integrator_kwargs(run.config)
    frames, m = run.frames, np.asarray(run.equilibrium["mass"])
    print(f"run: eta = {kwargs['eta']:g}, zeta = {kwargs['zeta']:g}")
    print("| t | K | viscous power P | gamma_v = P / 4K | mode's K | mode's gamma_v |\n|---|---|---|---|---|---|")
    P_sum = K_sum = Pm_sum = Km_sum = 0.0
    background = []
    for k, t in enumerate(frames["time"]):
        if t < args.t_min or k == 0:
            continue
        drop = vdwdrop.Drop(frames["positions"][k], velocities=frames["velocities"][k],
                            temperature=frames["temperature"][k], mass=m, density=frames["density"][k])
        u = np.asarray(drop.velocities)
        acc = np.asarray(vdwdrop.Integrator(drop, **kwargs).derivatives()[0])
        acc0 = np.asarray(vdwdrop.Integrator(drop, **{**kwargs, "eta": 0.0, "zeta": 0.0}).derivatives()[0])
        power = -float((m[:, None] * u * (acc - acc0)).sum())
        w = u - (m[:, None] * u).sum(axis=0) / m.sum()
        K = 0.5 * float((m[:, None] * w**2).sum())
        P_sum, K_sum = P_sum + power, K_sum + K
        # the l = 2 mode's flow: the strain u = G x (G symmetric, traceless) that fits the velocities best
        x = frames["positions"][k] - (m[:, None] * frames["positions"][k]).sum(axis=0) / m.sum()
        G = np.linalg.lstsq(np.sqrt(m)[:, None] * x, np.sqrt(m)[:, None] * w, rcond=None)[0].T
        G = 0.5 * (G + G.T) - 0.5 * np.trace(G) * np.eye(2)
        u_mode = x @ G.T
        K_mode = 0.5 * float((m[:, None] * u_mode**2).sum())
        mode = vdwdrop.Drop(frames["positions"][k], velocities=u_mode, temperature=frames["temperature"][k],
                            mass=m, density=frames["density"][k])
        acc_m = np.asarray(vdwdrop.Integrator(mode, **kwargs).derivatives()[0])
        acc_m0 = np.asarray(vdwdrop.Integrator(mode, **{**kwargs, "eta": 0.0, "zeta": 0.0}).derivatives()[0])
        power_mode = -float((m[:, None] * u_mode * (acc_m - acc_m0)).sum())
        Pm_sum, Km_sum = Pm_sum + power_mode, Km_sum + K_mode
        background.append(K - K_mode)
        print(f"| {t:.0f} | {K:.4f} | {power:.4e} | {power / (4 * K):.5f} | {K_mode:.4f} | {power_mode / (4 * K_mode):.5f} |")
    a = run.analysis
    R = float(a.get("radius", np.nan))
    rho = float(a.get("interior_density", np.nan))
    print(f"kinetic-energy weighted gamma_v = {P_sum / (4 * K_sum):.5f}, the mode's alone {Pm_sum / (4 * Km_sum):.5f} "
          f"(4 nu / R^2 = {4 * kwargs['eta'] / rho / R**2:.5f}); fitted damping {a.get('damping', np.nan):.5f}, "
          f"exact viscous mode {a.get('mode_damping', np.nan):.5f}; kinetic energy besides the mode's, K - K_mode: "
          f"mean {np.mean(background[len(background) // 2:]):.3f} over the second half of the frames, "
          f"{np.mean(background[len(background) // 2:]) / len(m):.2e} per particle")


if __name__ == "__main__":
    main()
