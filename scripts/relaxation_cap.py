"""Where the interface relaxation's cap binds over a run (docs/validation.md, "The relaxation time").

The relaxation's target is rho^T_i = min(rho^N_i, max_j rho_j), rho^N the normalised summation
density of the positions and the maximum over i and its neighbours with W_ij > 0 (physics.md
section 4). For about ten of a run file's particle frames (their continuity density and positions)
it prints how many particles have rho^N_i above every density near them, the largest such excess,
and the mean |rho^N_i - rho_i|; with --shear LAMBDA it does the same for the run's equilibrium drop
sheared to aspect ratio LAMBDA (the experiment's Drop.deform; the continuity density keeps its
value). A run file's kernel and h come from its configuration.

    .venv/bin/python scripts/relaxation_cap.py RUN.h5 [RUN.h5 ...] [--shear 4]
"""

import argparse
import json

import h5py
import numpy as np
from scipy.spatial import cKDTree

import vdwdrop
from shear_density import normalised_sum, sheared


def cap_excess(x, m, rho, kernel):
    """rho^N_i - max_j rho_j (positive where the cap binds) and rho^N_i - rho_i."""
    normalised = normalised_sum(x, m, kernel)
    pairs = cKDTree(x).query_pairs(kernel.support, output_type="ndarray")
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    near = kernel.w(np.linalg.norm(x[i] - x[j], axis=1)) > 0
    densest = rho.copy()
    np.maximum.at(densest, i[near], rho[j[near]])
    return normalised - densest, normalised - rho


def line(label, excess, gap):
    binds = excess > 0
    worst = excess[binds].max() if binds.any() else 0.0
    return f"{label}: binds at {binds.sum()} particles, largest excess {worst:.4f}, mean |rho^N - rho| {np.abs(gap).mean():.4f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--shear", type=float, default=None, help="shear the equilibrium drop to this aspect ratio instead")
    args = ap.parse_args()
    for path in args.runs:
        with h5py.File(path, "r") as f:
            model = json.loads(f.attrs["config_json"])["model"]
            kernel = vdwdrop.Kernel(model["kernel"], model["h"])
            m = f["equilibrium/mass"][:]
            print(path)
            if args.shear:
                x, rho = f["equilibrium/positions"][:], f["equilibrium/density"][:]
                print(line("  at rest", *cap_excess(x, m, rho, kernel)))
                y = sheared(x, x.mean(axis=0), args.shear)
                print(line(f"  sheared to {args.shear:g}", *cap_excess(y, m, rho, kernel)))
                continue
            frames = f["frames"]
            times = frames["time"][:]
            for k in range(0, len(times), max(1, len(times) // 10)):
                print(line(f"  t = {times[k]:.0f}", *cap_excess(frames["positions"][k], m, frames["density"][k], kernel)))


if __name__ == "__main__":
    main()
