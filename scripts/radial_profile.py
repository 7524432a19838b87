"""Radial profiles of density and temperature in the frames of run files, and the mean temperature
and aspect ratio at a few times.

    .venv/bin/python scripts/radial_profile.py out/run.h5 [more.h5 ...]
"""

import sys

import numpy as np

from vdwdrop.io import RunFile

if __name__ == "__main__":
    for path in sys.argv[1:]:
        run = RunFile(path)
        print(f"\n{path} (kgc = {run.config['model']['kgc']})\n")
        print("| t | " + " | ".join(f"r in [{a}, {a + 4})" for a in range(0, 21, 4)) + " |")
        print("|---" * 7 + "|")
        for t in (0, 100, 200, 400):
            k = int(np.argmin(np.abs(run.frames["time"] - t)))
            x = run.frames["positions"][k]
            r = np.linalg.norm(x - x.mean(axis=0), axis=1)
            rho, T = run.frames["density"][k], run.frames["temperature"][k]
            cells = [f"{rho[(r >= a) & (r < a + 4)].mean():.3f} / {T[(r >= a) & (r < a + 4)].mean():.3f}"
                     for a in range(0, 21, 4)]
            print(f"| {run.frames['time'][k]:.0f} | " + " | ".join(cells) + " |")
        ts = run.timeseries
        idx = np.minimum(np.searchsorted(ts["time"], [0, 100, 200, 300, 400]), len(ts["time"]) - 1)
        print("\nmean T at t = 0, 100, 200, 300, 400:", " ".join(f"{v:.4f}" for v in ts["temperature"][idx]))
        print("lambda_fixed at the same times:   ", " ".join(f"{v:.3f}" for v in ts["aspect_ratio_fixed"][idx]))
