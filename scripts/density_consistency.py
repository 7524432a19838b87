"""How far the continuity density moves from the particle arrangement during a run: the interior's
mean of rho_i - sum_j m_j W_ij over the frames of run files (docs/validation.md, "Kernel gradient
correction").

The plain continuity rate sum_j m_j u_ij . grad_i W_ij is the exact time derivative of the plain sum
sum_j m_j W_ij, so their difference stays what it was at the start (up to the time step's error);
KGC's corrected rate is not the derivative of any function of the positions, so the continuity
density can drift away from the arrangement.

    .venv/bin/python scripts/density_consistency.py RUN.h5 [more.h5 ...] [--times 0,100,200,300,400]
"""

import argparse

import numpy as np

import vdwdrop
from vdwdrop.io import RunFile


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+")
    p.add_argument("--times", default="0,100,200,300,400")
    p.add_argument("--radius", type=float, default=10.0, help="the interior: within this of the centre")
    args = p.parse_args()
    for path in args.runs:
        run = RunFile(path)
        model = run.config["model"]
        kernel = vdwdrop.Kernel(model["kernel"], model["h"])
        m = np.asarray(run.equilibrium["mass"])
        frames = run.frames
        print(f"\n{path} (kgc = {model.get('kgc')}, kgc_form = {model.get('kgc_form', '-')})\n")
        print("| t | rho - sum_j m_j W_ij (interior mean) | rho | sum_j m_j W_ij |\n|---|---|---|---|")
        for t in (float(v) for v in args.times.split(",")):
            k = int(np.argmin(np.abs(frames["time"] - t)))
            x, rho = frames["positions"][k], frames["density"][k]
            r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
            summed = kernel.w(r.ravel()).reshape(r.shape) @ m
            inner = np.hypot(*(x - x.mean(axis=0)).T) < args.radius
            print(f"| {frames['time'][k]:.0f} | {(rho - summed)[inner].mean():+.5f} | {rho[inner].mean():.4f} | "
                  f"{summed[inner].mean():.4f} |")


if __name__ == "__main__":
    main()
