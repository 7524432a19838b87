"""Largest cohesive acceleration of a run's equilibrium drop, and the velocity kick k dt/2 |a_coh|
that impulse multiple time stepping would give it (ARCHITECTURE.md, "Multiple time stepping").

    .venv/bin/python scripts/cohesive_acceleration.py RUN.h5 [--every K] [--dt DT]

The drop is taken at T = 0 with no viscosity or conduction, so that the acceleration the integrator
returns is the cohesive one alone.
"""

import argparse

import numpy as np

import vdwdrop
from vdwdrop.runner import load_initial_drop


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--every", type=int, default=10)
    ap.add_argument("--dt", type=float, default=0.005)
    args = ap.parse_args()
    drop, _ = load_initial_drop(args.run)
    cold = vdwdrop.Drop(drop.positions, temperature=0.0, density=drop.density)
    a = vdwdrop.Integrator(cold, eta=0.0, zeta=0.0, kappa=0.0, kgc=False, shepard_every=0).derivatives()[0]
    mag = np.linalg.norm(a, axis=1)
    print(f"max |a_coh| = {mag.max():.3g}; k dt/2 max |a_coh| = {args.every * args.dt / 2 * mag.max():.3g} "
          f"(k = {args.every}, dt = {args.dt})")


if __name__ == "__main__":
    main()
