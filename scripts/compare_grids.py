"""Period and damping of two sweeps of the paper grid, case by case (docs/validation.md).

    .venv/bin/python scripts/compare_grids.py REFERENCE.csv OTHER.csv [OTHER.csv ...]

Each CSV is a sweep's table (`vdwdrop sweep` or `vdwdrop paper`); cases are matched on
experiment.aspect_ratio and model.eta, rows with another kernel are left out.
"""

import csv
import sys


def table(path):
    rows = {}
    for r in csv.DictReader(open(path)):
        if r.get("model.kernel") not in (None, ""):
            continue
        rows[(float(r["experiment.aspect_ratio"]), float(r["model.eta"]))] = r
    return rows


def main():
    ref = table(sys.argv[1])
    others = [(p, table(p)) for p in sys.argv[2:]]
    head = "| λ0 | η | period | damping |" + "".join(f" Δperiod, Δdamping ({p}) |" for p, _ in others)
    print(head)
    print("|---|---|---|---|" + "---|" * len(others))
    for key in sorted(ref):
        r = ref[key]
        line = f"| {key[0]:g} | {key[1]:g} | {float(r['period']):.2f} | {float(r['damping']):.5f} |"
        for _, t in others:
            o = t.get(key)
            if o is None:
                line += " - |"
                continue
            dp = float(o["period"]) / float(r["period"]) - 1
            dg = float(o["damping"]) / float(r["damping"]) - 1
            line += f" {dp:+.2%}, {dg:+.2%} |"
        print(line)


if __name__ == "__main__":
    main()
