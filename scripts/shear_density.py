"""What the paper's shear does to a summed density (docs/validation.md, "Why the free run does not sum its density").

Each run file's equilibrium drop is sheared, x' = x/(1+e), y' = (1+e) y with lambda0 = (1+e)^2 (the
experiment's Drop.deform), and its normalised summation density rho_i = sum_j m_j W_ij / sum_j V_j W_ij
(V_j = m_j / sum_k m_k W_jk, self included; physics.md section 4) is compared with the unsheared drop's.
The shear keeps every area, so the fluid's density is unchanged and the continuity density keeps its
value; whatever the sum changes by is the kernel's response to the new arrangement. With r0 a
particle's distance from the centre before the shear and R the largest r0 (the outermost particle),
it prints per drop and lambda0: the largest density (1/b = 2 is the van der Waals limit) and where it
sits (r0 / R and polar angle before the shear, 90 degrees being the tips of the prolate drop), the
relative change where r0 < R - 5 (mean and largest) and where r0 > R - 1.5 (largest), and the
repulsive pressure p = rho k T / (1 - b rho) that the interior's mean change adds at the drop's mean
temperature (k = 1), and how many particles the shear takes to 1/b or beyond. The lambda0 = 1 row
gives the unsheared drop's largest density and the Laplace pressure sigma / R from the run's /analysis
(its one-drop sigma and radius). A run file's kernel, h and b come from its configuration; --h and
--b set them for files without one and for --smooth (the hyperbolic kernel). --particles prints
the named particles' densities before and after each shear.

With --smooth D0 the drops are instead square lattices of spacing D0 whose masses follow a smooth
profile rho(r) = rho_b (1 - tanh((r - R) / w)) / 2 (--profile R,w,rho_b), a drop without the particle
arrangement of an equilibrium surface; for each it prints the largest density before and after the
shear and the largest relative change where the unsheared density exceeds 0.9 rho_b.

    .venv/bin/python scripts/shear_density.py RUN.h5 [RUN.h5 ...] [--ratios 2,3,4,5] [--h 1.35] [--b 0.5] [--particles 27]
    .venv/bin/python scripts/shear_density.py --smooth 0.3,0.2 [--profile 19.8,0.8,1.9] [--ratios 4]
"""

import argparse
import json

import h5py
import numpy as np
from scipy.spatial import cKDTree

import vdwdrop


def normalised_sum(x, m, kernel):
    """sum_j m_j W_ij / sum_j V_j W_ij with V_j = m_j / sum_k m_k W_jk, self included."""
    pairs = cKDTree(x).query_pairs(kernel.support, output_type="ndarray")
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    w = kernel.w(np.linalg.norm(x[i] - x[j], axis=1))
    n, w0 = len(x), kernel.w(0.0)
    raw = m * w0 + np.bincount(i, m[j] * w, n)
    V = m / raw
    return raw / (V * w0 + np.bincount(i, V[j] * w, n))


def sheared(x, c, ratio):
    e = np.sqrt(ratio) - 1
    y = x.copy()
    y[:, 0] = c[0] + (x[:, 0] - c[0]) / (1 + e)
    y[:, 1] = c[1] + (x[:, 1] - c[1]) * (1 + e)
    return y


def smooth_drop(d0, radius, width, rho_b):
    """A square lattice of spacing d0 whose masses m_i = rho(r_i) d0^2 follow the tanh profile."""
    n = int(2 * (radius + 4 * width + 3) / d0)
    g = (np.arange(n) - 0.5 * n) * d0
    x = np.column_stack([c.ravel() for c in np.meshgrid(g, g)])
    rho = 0.5 * rho_b * (1 - np.tanh((np.linalg.norm(x, axis=1) - radius) / width))
    keep = rho > 1e-3 * rho_b
    return x[keep], rho[keep] * d0 * d0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="*", help="run files whose /equilibrium drop is sheared")
    ap.add_argument("--smooth", help="comma-separated lattice spacings: smooth-profile drops instead of run files")
    ap.add_argument("--profile", default="19.8,0.8,1.9", help="R,w,rho_b of the smooth profile")
    ap.add_argument("--ratios", default="2,3,4,5", help="comma-separated aspect ratios lambda0")
    ap.add_argument("--h", type=float, default=1.35,
                    help="smoothing length where the run file has no configuration, and for --smooth")
    ap.add_argument("--particles", default="",
                    help="comma-separated particle indices whose density before and after each shear is printed")
    ap.add_argument("--b", type=float, default=0.5,
                    help="excluded volume b of the van der Waals pressure where the run file has no configuration")
    a = ap.parse_args()
    if not a.runs and not a.smooth:
        ap.error("give run files or --smooth")
    kernel = vdwdrop.Kernel("hyperbolic", a.h)
    if a.smooth:
        radius, width, rho_b = (float(v) for v in a.profile.split(","))
        print("lattice spacing | N | lambda0 | largest density before / after | largest change where rho > 0.9 rho_b")
        for d0 in (float(v) for v in a.smooth.split(",")):
            x0, m = smooth_drop(d0, radius, width, rho_b)
            base = normalised_sum(x0, m, kernel)
            for ratio in (float(v) for v in a.ratios.split(",")):
                rho = normalised_sum(sheared(x0, np.zeros(2), ratio), m, kernel)
                dense = base > 0.9 * rho_b
                print(f"{d0:g} | {len(x0)} | {ratio:g} | {base.max():.4f} / {rho.max():.4f} | "
                      f"{(rho / base - 1)[dense].max():+.4f}")
        return
    print("drop | N | lambda0 | largest density | at r0/R, angle | interior mean / largest change | "
          "surface largest change | interior pressure added | particles at 1/b or beyond")
    for path in a.runs:
        with h5py.File(path, "r") as f:
            x0 = f["equilibrium/positions"][:]
            m = f["equilibrium/mass"][:]
            T = float(f["equilibrium/temperature"][:].mean())
            laplace = float(f["analysis"].attrs["sigma_laplace"]) / float(f["analysis"].attrs["radius"])
            model = json.loads(f.attrs.get("config_json", "{}")).get("model", {})
        kernel = vdwdrop.Kernel(model.get("kernel", "hyperbolic"), float(model.get("h", a.h)))
        b = float(model.get("beta", a.b))
        c = x0.mean(axis=0)
        r0 = np.linalg.norm(x0 - c, axis=1)
        R = float(r0.max())
        angle = np.degrees(np.arctan2(x0[:, 1] - c[1], x0[:, 0] - c[0]))
        base = normalised_sum(x0, m, kernel)
        interior, surface = r0 < R - 5, r0 > R - 1.5
        rho_in = float(base[interior].mean())

        def pressure(rho):
            return rho * T / (1 - b * rho)

        print(f"{path} | {len(x0)} | 1 | {base.max():.4f} | | | | (sigma/R = {laplace:.3f}) | {int((base * b >= 1).sum())}")
        for ratio in (float(v) for v in a.ratios.split(",")):
            rho = normalised_sum(sheared(x0, c, ratio), m, kernel)
            change = rho / base - 1
            k = int(np.argmax(rho))
            print(f"{path} | {len(x0)} | {ratio:g} | {rho[k]:.4f} | {r0[k] / R:.3f}, {angle[k]:.0f} | "
                  f"{change[interior].mean():+.4f} / {change[interior].max():+.4f} | {change[surface].max():+.4f} | "
                  f"{pressure(rho_in * (1 + change[interior].mean())) - pressure(rho_in):.3f} | "
                  f"{int((rho * b >= 1).sum())}")
            for i in (int(v) for v in a.particles.split(",") if v):
                print(f"    particle {i}: {base[i]:.4f} -> {rho[i]:.4f} at r0/R = {r0[i] / R:.3f}, angle {angle[i]:.0f}")


if __name__ == "__main__":
    main()
