"""Do the discrete viscous terms dissipate? Their power on a run's frames.

For each of a few frames the script evaluates the scheme's derivatives with the run's parameters
and viscosities (eta, zeta) = (0, 0), (0, 0.1), (1, 1) and (1, 0.1) and prints, for each viscous
case less the inviscid one, the heating sum_i m_i c dT_i/dt, the power on the flow
sum_i m_i u_i . du_i/dt (energy conservation makes them opposite) and the continuum's dissipation
with the scheme's velocity gradients, sum_i V_i tau_i:(grad u)_i with
tau = eta (grad u + grad u^T) + (zeta - eta) tr(grad u) I (physics.md section 4). A viscous
discretisation that does not dissipate would show a negative heating.

    .venv/bin/python scripts/viscous_power.py RUN.h5 [--frames 6]
"""

import argparse

import numpy as np

import vdwdrop
from vdwdrop import config
from vdwdrop.io import RunFile

CASES = {"bulk only (eta 0, zeta 0.1)": (0.0, 0.1), "shear (eta 1, zeta 1)": (1.0, 1.0), "default (eta 1, zeta 0.1)": (1.0, 0.1)}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run file with particle frames")
    p.add_argument("--frames", type=int, default=6, help="how many frames to evaluate")
    args = p.parse_args()
    run = RunFile(args.run)
    kwargs = config.integrator_kwargs(run.config)
    frames, m = run.frames, np.asarray(run.equilibrium["mass"])
    c = kwargs["xi"] * kwargs["k"] / 2
    print("| t | case | heating | power on the flow | sum V tau:grad u |\n|---|---|---|---|---|")
    for k in np.linspace(1, len(frames["time"]) - 1, args.frames).astype(int):
        drop = vdwdrop.Drop(frames["positions"][k], velocities=frames["velocities"][k],
                            temperature=frames["temperature"][k], mass=m, density=frames["density"][k])
        u, V = np.asarray(drop.velocities), m / np.asarray(drop.density)
        acc0, _, dT0 = (np.asarray(a) for a in vdwdrop.Integrator(drop, **{**kwargs, "eta": 0.0, "zeta": 0.0}).derivatives())
        for name, (eta, zeta) in CASES.items():
            integ = vdwdrop.Integrator(drop, **{**kwargs, "eta": eta, "zeta": zeta})
            acc, _, dT = (np.asarray(a) for a in integ.derivatives())
            G = np.asarray(integ.velocity_gradient())
            D, tr = G + np.transpose(G, (0, 2, 1)), G[:, 0, 0] + G[:, 1, 1]
            dissipation = float((V * (0.5 * eta * (D**2).sum(axis=(1, 2)) + (zeta - eta) * tr**2)).sum())
            print(f"| {frames['time'][k]:.0f} | {name} | {float((m * c * (dT - dT0)).sum()):+.4e} | "
                  f"{float((m[:, None] * u * (acc - acc0)).sum()):+.4e} | {dissipation:+.4e} |")


if __name__ == "__main__":
    main()
