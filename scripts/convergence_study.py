"""Convergence of the lambda0 = 4, eta = 1 case (docs/validation.md, "Convergence"): period and damping
at dt = 0.005 (the reference), at dt = 0.0025 from the same equilibrium drop, and at N = 10000 with the
same physics (h, H, a, b, k, T0 and drop area; d0 0.75 -> 0.375, particle mass 1 -> 0.25, the
settled threshold on kinetic energy per particle scaled with the mass).

    .venv/bin/python scripts/convergence_study.py OUTDIR [--threads N] [--reference RUN.h5]

Runs that are complete in OUTDIR are reused; --reference reuses a finished dt = 0.005 run (for example
the lambda0 = 4, eta = 1 run of `vdwdrop paper`). The N = 10000 case costs about 16 times the
reference (4 times the particles, each with 4 times the neighbours).
"""

import argparse
import os
import subprocess
import sys

from vdwdrop.io import RunFile
from vdwdrop.runner import analyze_run
from vdwdrop.sweep import _recorded_wall

CASES = {
    "reference": [],
    "dt0.0025": ["model.dt=0.0025", "equilibrate.dt=0.005", "experiment.sample_every=40"],
    "n10000": ["drop.nx=100", "drop.ny=100", "drop.spacing=0.375", "drop.mass=0.25",
               "equilibrate.kinetic_per_particle=5e-6"],
}
COMMON = ["experiment.frame_every=5", "output.plots=false"]


def completed(h5):
    try:
        return RunFile(h5).attrs.get("status") == "completed"
    except (OSError, ValueError):
        return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--reference", help="a finished dt = 0.005, N = 2500 run file to reuse")
    args = ap.parse_args()
    files = {}
    for name, sets in CASES.items():
        if name == "reference" and args.reference:
            files[name] = args.reference
            continue
        out = os.path.join(args.outdir, name)
        h5 = os.path.join(out, "run.h5")
        files[name] = h5
        if completed(h5):
            continue
        cmd = [sys.executable, "-m", "vdwdrop", "run", "-q", "-o", out, "--threads", str(args.threads)]
        for s in COMMON + sets + [f"equilibrate.cache_dir='{os.path.join(args.outdir, 'cache')}'"]:
            cmd += ["--set", s]
        print(" ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
    rows = {name: analyze_run(h5, write=False) for name, h5 in files.items()}
    ref = rows["reference"]
    print("| case | N | dt | period | damping | Δperiod | Δdamping | wall (s) |\n|---|---|---|---|---|---|---|---|")
    for name, a in rows.items():
        run = RunFile(files[name])
        cfg = run.config
        n = cfg["drop"]["nx"] * cfg["drop"]["ny"]

        dp = (a["period"] - ref["period"]) / ref["period"]
        dg = (a["damping"] - ref["damping"]) / ref["damping"]
        print(f"| {name} | {n} | {cfg['model']['dt']} | {a['period']:.2f} ± {a['period_err']:.2f} | "
              f"{a['damping']:.5f} ± {a['damping_err']:.1g} | {dp:+.2%} | {dg:+.2%} | {_recorded_wall(run):.0f} |")


if __name__ == "__main__":
    main()
