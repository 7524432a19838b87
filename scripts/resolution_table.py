"""Resolution series of the small-amplitude oscillation (docs/validation.md, "Resolution at fixed h and H").

Reads the --json files of `scripts/density_study.py --oscillate` runs at three particle spacings,
coarsest first, each given as D0=FILE, and prints one table row per drop (sigma = P R of the held
drop, period and damping against the damped Rayleigh period and 4 nu / R^2) and the order of
convergence and limit of sigma, the period and the damping (`analysis.richardson_extrapolation`).

    .venv/bin/python scripts/resolution_table.py 0.75=A.json 0.535714=B.json 0.375=C.json
"""

import argparse
import json
import math

from vdwdrop import analysis


def drop_row(d0, path):
    rows = json.load(open(path))
    held = [r for r in rows if r["t"] >= 0][-1]
    free = [r for r in rows if r["t"] == -1][0]
    if free.get("failure"):
        raise SystemExit(f"{path}: the free run failed: {free['failure']}")
    n = round(math.pi * held["R"] ** 2 * held["rho_in"] / (d0 / 0.75) ** 2)  # total mass / particle mass
    return dict(d0=d0, R=held["R"], N=n, sigma=held["PR_label"], period=free["period"],
                theory=free["theory_period"], damping=free["damping"], gamma2=free["gamma2"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs=3, help="D0=FILE, coarsest first")
    a = ap.parse_args()
    drops = [drop_row(float(arg.split("=", 1)[0]), arg.split("=", 1)[1]) for arg in a.runs]
    for d in drops:
        print(f"| {d['R']:.2f} | {d['d0']:g} | {d['N']} | {d['sigma']:.3f} | {d['period']:.2f} | {d['theory']:.2f} | "
              f"{100 * (d['period'] / d['theory'] - 1):+.1f} % | {d['damping']:.5f} | {d['gamma2']:.5f} | "
              f"{100 * (d['damping'] / d['gamma2'] - 1):+.0f} % |")
    spacing = [d["d0"] for d in drops]
    for key in ("sigma", "period", "damping"):
        values = [d[key] for d in drops]
        try:
            fit = analysis.richardson_extrapolation(spacing, values)
            note = "" if fit["order"] >= 1 else ": an order below 1, so not the asymptotic range, and no limit to quote"
            print(f"{key}: order {fit['order']:.2f}, limit {fit['limit']:.5g} (finest {fit['finest_minus_limit']:+.3g} from it){note}")
        except ValueError as err:
            print(f"{key}: no extrapolation ({err})")


if __name__ == "__main__":
    main()
