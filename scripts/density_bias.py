"""The summation density's bias on an equilibrium drop, and the surface tension it implies.

At a few particles per smoothing length the kernel sum rho_i = sum_j m_j W_ij (the equilibration's
density; normalising it by sum_j V_j W_ij changes nothing in the bulk) exceeds the particles' number
density n_i = m_i / (area of i's Voronoi cell) by a factor c, and with V_j = m_j / rho_j the first
moment A_i = sum_j V_j grad_i W_ij (x) x_ji is A_t / c, A_t the gradient sum's own lattice error. The
cohesive force sum_j m_j grad_i W^H_ij does not involve rho, so it acts on n. In the bulk the
short-range acceleration is then

    plain:  -(A_t / c^2) grad p_r(c n) / n,    KGC (L = A^-1 = c / A_t):  -(1 / c) grad p_r(c n) / n,

that of a van der Waals fluid of density n with the repulsion p_r(n) = n k T / (1 - b n) replaced by

    plain:  (A_t / c) n k T / (1 - b c n),     KGC:  n k T / (1 - b c n):

an excluded volume b c (and, without KGC, a Boltzmann constant k A_t / c). The script measures c and
A_t in the interior (r < 0.6 R) and prints the mean-field planar surface tension of that fluid
(theory.planar_surface_tension, the continuum limit at fixed H) beside the drop's Laplace sigma:
the part of sigma's dependence on the spacing that the density's bias accounts for.

    .venv/bin/python scripts/density_bias.py RUN.h5 [RUN.h5 ...]
"""

import argparse

import numpy as np
from scipy.spatial import ConvexHull, Voronoi

import vdwdrop
from vdwdrop import theory
from vdwdrop.io import RunFile
from vdwdrop.runner import load_initial_drop

from correction_eigenvalues import smallest_eigenvalue  # this folder's script


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", help="run files whose /equilibrium drop is used")
    args = p.parse_args()
    print("| run | N | d0 | kgc | T | R | sigma = p_in R | rho (SPH) | n (Voronoi) | c | A_t | "
          "mean-field sigma with this c, A_t | with c = 1, A_t = 1 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for path in args.runs:
        cfg = RunFile(path).config
        model, T = cfg["model"], float(cfg["drop"]["temperature"])
        drop, info = load_initial_drop(path)
        x = np.asarray(drop.positions) - np.asarray(drop.centre_of_mass())
        m, rho = np.asarray(drop.mass), np.asarray(drop.density)
        R = float(info["radius"])
        inner = np.nonzero(np.hypot(*x.T) < 0.6 * R)[0]
        vor = Voronoi(x)
        area = np.array([ConvexHull(vor.vertices[vor.regions[vor.point_region[i]]]).volume for i in inner])
        n = float((m[inner] / area).mean())
        c = float(rho[inner].mean()) / n
        lam = float(smallest_eigenvalue(x, m / rho, vdwdrop.Kernel(model["kernel"], float(model["h"])), inner).mean())
        A_t = c * lam
        kgc = bool(model["kgc"])
        alpha, beta, k = float(model["alpha"]), float(model["beta"]), float(model["k"])
        kernel = dict(H=float(model["H"]), kernel=model["kernel"])
        biased = theory.planar_surface_tension(T, alpha, beta * c, k if kgc else k * A_t / c, **kernel).sigma
        exact = theory.planar_surface_tension(T, alpha, beta, k, **kernel).sigma
        print(f"| {path} | {len(x)} | {cfg['drop']['spacing']:.4g} | {kgc} | {T:g} | {R:.3f} | "
              f"{float(info['interior_pressure']) * R:.3f} | {rho[inner].mean():.4f} | {n:.4f} | {c:.4f} | {A_t:.4f} | "
              f"{biased:.3f} | {exact:.3f} |")


if __name__ == "__main__":
    main()
