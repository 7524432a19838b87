"""Where a drop's motion at rest lives, and whether its density still matches its positions
(docs/validation.md, "The paper's drop").

For each run file (a free run at rest, experiment.aspect_ratio = 1) and each time it prints the total
kinetic energy and mean temperature of the time series, and from the nearest frame: the kinetic energy
in radial bands (--bands; r < 10, 10-16, 16-19, beyond 19 by default, about the centre of mass), the
mean cosine between the velocities of particles closer than 0.9 (near 1 for a flow on the drop's
scale, near 0 for one on the particles'), the nearest-neighbour distance (least and mean), and, per
band, the mean of rho_i minus the normalised summation density of the frame's positions
(scripts/shear_density.py's sum): zero at every time for a summed density, and for a continuity
density the part of it that no longer follows the positions. Last, how many of the particles that
started beyond the last band but one (r = 16 by default; the frame at t = 0) have since moved by more than 0.3 in r: the exchange
between the layers of the interface. After each run's rows, the shape noise at rest (the standard
deviation and the largest magnitude of ln lambda, the time series' aspect_ratio_fixed) and, per
band at t = 0, the mean magnitude of the cohesive acceleration a^coh_i = 2 a sum_j m_j grad_i W^H_ij
(the long kernel of --H), which is zero where the long kernel's support is full and marks the
interface, the mean of the interface relaxation's weight w_i = min(1, |a^coh_i| / --threshold)
(model.interface_acceleration; docs/physics.md section 4), and the fraction of all particles with w_i > 0.5.

    .venv/bin/python scripts/rest_motion.py RUN.h5 [RUN.h5 ...] [--times 0,40,80,200] [--h 1.35] [--bands 10,16,19]
"""

import argparse

import numpy as np
from scipy.spatial import cKDTree

import vdwdrop
from shear_density import normalised_sum
from vdwdrop.io import RunFile


def bands_from(edges: str):
    """Radial bands (lo, hi) from their inner edges, e.g. "10,16,19": r < 10, 10-16, 16-19, beyond 19."""
    cuts = [0.0] + [float(v) for v in edges.split(",")] + [np.inf]
    if any(b <= a for a, b in zip(cuts, cuts[1:])):
        raise SystemExit(f"--bands must be increasing positive radii, got {edges!r}")
    return tuple(zip(cuts, cuts[1:]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--times", default="0,40,80,200")
    ap.add_argument("--h", type=float, default=1.35, help="smoothing length of the hyperbolic kernel")
    ap.add_argument("--H", type=float, default=2.7, help="smoothing length of the long (cohesive) kernel")
    ap.add_argument("--threshold", type=float, default=0.04, help="cohesive acceleration at which the interface weight reaches 1")
    ap.add_argument("--alpha", type=float, default=2.0, help="the vdW attraction a")
    ap.add_argument("--bands", default="10,16,19",
                    help="inner edges of the radial bands (default for R = 20.5; the exchange counts the particles beyond the last but one)")
    a = ap.parse_args()
    radial_bands = bands_from(a.bands)
    outer = radial_bands[-2][0]
    kernel = vdwdrop.Kernel("hyperbolic", a.h)
    long_kernel = vdwdrop.Kernel("hyperbolic", a.H)
    names = ", ".join(f"{lo:g}-{hi:g}" for lo, hi in radial_bands)
    print(f"run | t | kinetic energy, mean T | kinetic energy in r = {names} | velocity cosine | nearest neighbour least / mean | "
          f"rho - normalised sum in r = {names} | moved > 0.3 in r, of those beyond r = {outer:g} at t = 0")
    for path in a.runs:
        run = RunFile(path)
        frames, series = run.frames, run.timeseries
        m = run.equilibrium["mass"]

        def radii(x):
            return np.linalg.norm(x - (m[:, None] * x).sum(axis=0) / m.sum(), axis=1)

        r0 = radii(frames["positions"][0])
        for t in (float(v) for v in a.times.split(",")):
            q = int(np.argmin(np.abs(series["time"] - t)))
            k = int(np.argmin(np.abs(frames["time"] - t)))
            x, u, rho = frames["positions"][k], frames["velocities"][k], frames["density"][k]
            r = radii(x)
            kinetic = 0.5 * m * (u ** 2).sum(axis=1)
            tree = cKDTree(x)
            pairs = tree.query_pairs(0.9, output_type="ndarray")
            ui, uj = u[pairs[:, 0]], u[pairs[:, 1]]
            cosine = (ui * uj).sum(axis=1) / (np.linalg.norm(ui, axis=1) * np.linalg.norm(uj, axis=1) + 1e-300)
            nearest = tree.query(x, k=2)[0][:, 1]
            offset = rho - normalised_sum(x, m, kernel)
            bands = [(r >= lo) & (r < hi) for lo, hi in radial_bands]
            print(f"{path} | {series['time'][q]:.0f} | {series['kinetic'][q]:.3f}, {series['temperature'][q]:.4f} | "
                  + f"(frame t = {frames['time'][k]:.0f}) " + " / ".join(f"{kinetic[b].sum():.3f}" for b in bands)
                  + f" | {cosine.mean():.2f} | {nearest.min():.3f} / {nearest.mean():.3f} | "
                  + " / ".join(f"{offset[b].mean():+.4f}" for b in bands)
                  + f" | {int((np.abs(r - r0)[r0 > outer] > 0.3).sum())}")
        shape = np.log(series["aspect_ratio_fixed"])
        x0 = frames["positions"][0]
        pairs = cKDTree(x0).query_pairs(long_kernel.support, output_type="ndarray")
        i, j = np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]])
        d = x0[i] - x0[j]
        dist = np.linalg.norm(d, axis=1)
        g = (2 * a.alpha * m[j] * long_kernel.dwdr(dist) / dist)[:, None] * d
        grad = np.linalg.norm(np.column_stack([np.bincount(i, g[:, 0], len(x0)), np.bincount(i, g[:, 1], len(x0))]), axis=1)
        print(f"{path} | shape noise: ln lambda std {shape.std():.5f}, largest |ln lambda| {np.abs(shape).max():.5f} | "
              f"|a^coh| at t = 0 in r = {names}: "
              + " / ".join(f"{grad[(r0 >= lo) & (r0 < hi)].mean():.4f}" for lo, hi in radial_bands)
              + " | weight: " + " / ".join(f"{np.minimum(1, grad / a.threshold)[(r0 >= lo) & (r0 < hi)].mean():.2f}"
                                          for lo, hi in radial_bands)
              + f", above 0.5 for {(np.minimum(1, grad / a.threshold) > 0.5).mean():.0%} of the particles")


if __name__ == "__main__":
    main()
