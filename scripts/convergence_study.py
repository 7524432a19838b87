"""Convergence of the lambda0 = 4, eta = 1 case (docs/validation.md): period and damping at dt = 0.005
(the reference); at dt = 0.0025 from the same equilibrium drop (`--initial`); and at N = 5041 and
10000 with the same physics (h, H, a, b, k, T0 and drop area; d0 0.75 -> 0.528 -> 0.375, particle
mass 1 -> 0.496 -> 0.25, the settled threshold on kinetic energy per particle scaled with the mass).
With --study mts, the same comparison for multiple time stepping of the cohesive force
(model.cohesive_every = 5, 10, 20, each from the reference's equilibrium drop), with two round-off
controls (the exact scheme at Verlet skins 0.3 and 0.5). With --study dt, time steps of 0.01 and 0.02
(samples every 0.1 time units, as in the reference), alone and with the cohesive force every 0.05
time units.

    .venv/bin/python scripts/convergence_study.py OUTDIR [--study convergence|mts|dt] [--threads N]
                                                  [--reference RUN.h5] [--t-fit T] [--no-run]
                                                  [--cases NAME,...] [--set KEY=VALUE ...]

--set adds configuration overrides to every case (for example the same study with KGC:
--set model.kgc=true --set equilibrate.kgc=true); --cases runs and compares only those cases
(the reference always).

Runs that are complete in OUTDIR are reused; --reference reuses a finished dt = 0.005 run (for example
the lambda0 = 4, eta = 1 run of `vdwdrop paper`). The N = 10000 case costs about 16 times the
reference (4 times the particles, each with 4 times the neighbours), N = 5041 about 4 times.
"""

import argparse
import os
import subprocess
import sys

import numpy as np

from vdwdrop import analysis
from vdwdrop.io import RunFile
from vdwdrop.sweep import _completed, _recorded_wall

CASES = {  # name: (overrides, start from the reference's equilibrium drop)
    "reference": ([], False),
    "dt0.0025": (["model.dt=0.0025", "experiment.sample_every=40"], True),
    "n5041": (["drop.nx=71", "drop.ny=71", "drop.spacing=0.528169", "drop.mass=0.495933",
               "equilibrate.kinetic_per_particle=9.92e-6"], False),
    "n10000": (["drop.nx=100", "drop.ny=100", "drop.spacing=0.375", "drop.mass=0.25",
                "equilibrate.kinetic_per_particle=5e-6"], False),
}
MTS_CASES = {"reference": ([], False)}
MTS_CASES.update({f"cohesive_every{k}": ([f"model.cohesive_every={k}"], True) for k in (5, 10, 20)})
# Round-off controls: the exact scheme with other long-list skins, which change the lanes of its
# vectorised cohesive sums and so the results at round-off: the spread a perturbation of 1e-16 grows to.
MTS_CASES.update({f"skin{s}": ([f"model.skin={s}"], True) for s in (0.3, 0.5)})
# Larger time steps, the samples every 0.1 time units as in the reference, alone and with multiple
# time stepping of the cohesive force every 0.05 time units.
DT_CASES = {"reference": ([], False)}
for dt, every in ((0.01, 10), (0.02, 5)):
    base = [f"model.dt={dt}", f"experiment.sample_every={every}"]
    DT_CASES[f"dt{dt}"] = (base, True)
DT_CASES["dt0.01_cohesive5"] = (DT_CASES["dt0.01"][0] + ["model.cohesive_every=5"], True)
DT_CASES["dt0.02_cohesive3"] = (DT_CASES["dt0.02"][0] + ["model.cohesive_every=3"], True)
STUDIES = {"convergence": CASES, "mts": MTS_CASES, "dt": DT_CASES}
COMMON = ["experiment.frame_every=5", "output.plots=false"]


def timeline(t, lam):
    """The first two times lambda crosses 1 (linear interpolation) and the first minimum (t, lambda)."""
    d = lam - 1.0
    idx = np.nonzero(((d[:-1] > 0) & (d[1:] <= 0)) | ((d[:-1] < 0) & (d[1:] >= 0)))[0][:2]
    crossings = [float(t[k] + (1.0 - lam[k]) * (t[k + 1] - t[k]) / (lam[k + 1] - lam[k])) for k in idx]
    first_min = None
    if len(idx):
        after = np.arange(idx[0], len(lam) if len(idx) < 2 else idx[1] + 1)
        k = after[np.argmin(lam[after])]
        first_min = (float(t[k]), float(lam[k]))
    return crossings, first_min


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--study", choices=tuple(STUDIES), default="convergence")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--reference", help="a finished dt = 0.005, N = 2500 run file to reuse")
    ap.add_argument("--t-fit", type=float, help="fit every case over 0 <= t <= T (default: the shortest run)")
    ap.add_argument("--no-run", action="store_true", help="only compare the runs in OUTDIR, finished or not")
    ap.add_argument("--cases", help="comma-separated cases to run and compare (the reference always)")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="a configuration override for every case (repeatable)")
    args = ap.parse_args()
    files = {}
    cases = STUDIES[args.study]
    if args.cases:
        wanted = set(args.cases.split(",")) | {"reference"}
        unknown = wanted - set(cases)
        if unknown:
            ap.error(f"--cases: {', '.join(sorted(unknown))} not in {', '.join(cases)}")
        cases = {name: case for name, case in cases.items() if name in wanted}
    for name, (sets, same_drop) in cases.items():
        if name == "reference" and args.reference:
            files[name] = args.reference
            continue
        out = os.path.join(args.outdir, name)
        h5 = os.path.join(out, "run.h5")
        files[name] = h5
        if _completed(h5) or args.no_run:
            continue
        cmd = [sys.executable, "-m", "vdwdrop", "run", "-q", "-o", out, "--threads", str(args.threads)]
        if same_drop:
            cmd += ["--initial", files["reference"]]
        for s in COMMON + args.sets + sets + [f"equilibrate.cache_dir='{os.path.join(args.outdir, 'cache')}'"]:
            cmd += ["--set", s]
        print(" ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
    runs = {name: RunFile(h5) for name, h5 in files.items() if os.path.exists(h5)}
    t_fit = args.t_fit or min(float(r.timeseries["time"][-1]) for r in runs.values())
    print(f"fits of ln lambda over 0 <= t <= {t_fit:g}")
    rows = {}
    for name, run in list(runs.items()):
        ts = run.timeseries
        if ts["time"][-1] < t_fit - 1e-9:
            print(f"{name}: at t = {ts['time'][-1]:.1f}, not yet at t = {t_fit:g}; left out")
            del runs[name]
            continue
        keep = ts["time"] <= t_fit + 1e-9
        rows[name] = analysis.fit_oscillation(ts["time"][keep], ts["aspect_ratio_fixed"][keep])
    ref = rows["reference"]
    # sigma = P R of each run's equilibrium drop (its stored analysis) and the period in capillary
    # time, tau = period (sigma / rho R^3)^(1/2): what is left of a period change once sigma's is out.
    print("| case | N | dt | Shepard every | cohesive every | sigma = P R | period | tau | damping | Δperiod | Δdamping "
          "| run wall (s) | status |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, a in rows.items():
        run = runs[name]
        m = run.config["model"]
        n = run.config["drop"]["nx"] * run.config["drop"]["ny"]
        dp = (a["period"] - ref["period"]) / ref["period"]
        dg = (a["damping"] - ref["damping"]) / ref["damping"]
        sigma = run.analysis.get("sigma_laplace", np.nan)
        tau = a["period"] * np.sqrt(sigma / (run.analysis.get("interior_density", np.nan)
                                              * run.analysis.get("radius", np.nan) ** 3))
        print(f"| {name} | {n} | {m['dt']} | {m['shepard_every']} steps | {m.get('cohesive_every', 1)} | {sigma:.4g} | "
              f"{a['period']:.2f} ± {a['period_err']:.2f} | {tau:.4f} | "
              f"{a['damping']:.5f} ± {a['damping_err']:.1g} | {dp:+.2%} | {dg:+.2%} | {_recorded_wall(run):.0f} | "
              f"{run.attrs.get('status', '?')} |")
    # Order of convergence in the spacing and the extrapolated limit, from the three resolutions.
    series = [name for name in ("reference", "n5041", "n10000") if name in rows]
    if len(series) == 3:
        spacing = [runs[name].config["drop"]["spacing"] for name in series]
        print("\nresolution (d0 = " + ", ".join(f"{d:.4g}" for d in spacing) + ")")
        for key in ("period", "damping"):
            values = [rows[name][key] for name in series]
            try:
                r = analysis.richardson_extrapolation(spacing, values)
            except ValueError as e:
                print(f"{key}: {', '.join(f'{v:.5g}' for v in values)}; {e}")
                continue
            print(f"{key}: {', '.join(f'{v:.5g}' for v in values)}; order {r['order']:.2f}, limit {r['limit']:.5g}, "
                  f"finest {r['finest_minus_limit'] / r['limit']:+.1%} from it")
    print("\n| case | lambda = 1 at | first minimum of lambda |")
    print("|---|---|---|")
    for name, run in runs.items():
        crossings, first_min = timeline(run.timeseries["time"], run.timeseries["aspect_ratio_fixed"])
        fm = f"{first_min[1]:.4f} at t = {first_min[0]:.1f}" if first_min else "none"
        print(f"| {name} | {', '.join(f'{c:.1f}' for c in crossings)} | {fm} |")
    # How far each run's ln(lambda) is from the reference's up to time t (samples at equal times).
    ref_ts = runs["reference"].timeseries
    marks = (10, 50, 100, 200, 400)
    print("\nmax |Δ ln λ| against the reference up to time t")
    print("| case | " + " | ".join(f"t ≤ {m}" for m in marks) + " |")
    print("|---|" + "---|" * len(marks))
    for name, run in runs.items():
        if name == "reference":
            continue
        ts = run.timeseries
        n = min(len(ts["time"]), len(ref_ts["time"]))
        if not np.allclose(ts["time"][:n], ref_ts["time"][:n]):
            continue  # sampled at other times (the dt cases)
        d = np.abs(np.log(ts["aspect_ratio_fixed"][:n]) - np.log(ref_ts["aspect_ratio_fixed"][:n]))
        t = ts["time"][:n]
        print(f"| {name} | " + " | ".join(f"{d[t <= m + 1e-9].max():.1e}" for m in marks) + " |")


if __name__ == "__main__":
    main()
