"""The smaller eigenvalue of A_i = sum_j V_j grad_i W_ij (x) x_ji by radius, for the short (h) and the
long (H) kernel, on a run file's equilibrium drop (docs/validation.md, "The rigidity is the pair sums'
first moment").

A_i is I for the continuum's integral with full support. In the bulk its discrete value is the
lattice sum's error, which KGC divides out (L_i = A_i^-1); near the free surface it falls with the
truncated support, where the KGC blend (kgc_none, kgc_full) switches the correction off. A direct
NumPy evaluation over all pairs (N up to a few thousand).

    .venv/bin/python scripts/correction_eigenvalues.py RUN.h5 [--width 2]
"""

import argparse

import numpy as np

import vdwdrop
from vdwdrop.io import RunFile
from vdwdrop.runner import load_initial_drop


def smallest_eigenvalue(x, V, kernel, rows=slice(None)):
    """Smaller eigenvalue of A_i's symmetric part for the particles in rows (all by default)."""
    xij = x[rows, None, :] - x[None, :, :]
    r = np.sqrt((xij**2).sum(-1))
    dw = kernel.dwdr(r.ravel()).reshape(r.shape)
    g = xij * np.divide(dw, r, out=np.zeros_like(r), where=r > 0)[..., None]
    A = np.einsum("j,ija,ijb->iab", V, g, -xij)
    a, b, d = A[:, 0, 0], 0.5 * (A[:, 0, 1] + A[:, 1, 0]), A[:, 1, 1]
    return 0.5 * (a + d) - np.sqrt(0.25 * (a - d) ** 2 + b * b)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run file whose /equilibrium drop is used")
    p.add_argument("--width", type=float, default=2.0, help="width of the radial bins")
    args = p.parse_args()
    drop, _ = load_initial_drop(args.run)
    model = RunFile(args.run).config["model"]
    x, m, rho = np.asarray(drop.positions), np.asarray(drop.mass), np.asarray(drop.density)
    r = np.hypot(*(x - drop.centre_of_mass()).T)
    lams = {name: smallest_eigenvalue(x, m / rho, vdwdrop.Kernel(model["kernel"], model[name])) for name in ("h", "H")}
    print(f"{args.run}: N = {len(x)}, h = {model['h']}, H = {model['H']}; smallest eigenvalue of A_i, "
          "min / median / max over each ring")
    print("| r | particles | short kernel (h) | long kernel (H) |\n|---|---|---|---|")
    edges = np.arange(0.0, r.max() + args.width, args.width)
    for lo in edges[:-1]:
        ring = (r >= lo) & (r < lo + args.width)
        if ring.any():
            cells = [f"{v[ring].min():.4f} / {np.median(v[ring]):.4f} / {v[ring].max():.4f}" for v in lams.values()]
            print(f"| [{lo:g}, {lo + args.width:g}) | {ring.sum()} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
