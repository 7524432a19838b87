"""How the 50 x 50 lattice condenses under the thermostat (T = 0.2) with damping 1 for t < 10 and
`late` damping after, with and without KGC, with the equilibration's density treatment
(normalised summation, unless the variant sets `density`): kinetic energy, interior density,
roundness over time (KGC in both its forms).

    .venv/bin/python scripts/equilibration_study.py            # the three variants, one after the other
    .venv/bin/python scripts/equilibration_study.py '{"kgc": true}' 0.1
"""

import json
import sys

import numpy as np

import vdwdrop
from vdwdrop import analysis


def study(kw, late=0.1, t_end=150.0, every=20.0):
    d = vdwdrop.Drop.lattice(50, 50)
    integ = vdwdrop.Integrator(d, thermostat=0.2, damping=1.0, **dict({"density": "normalised_summation"}, **kw))
    rows = []
    while integ.time < t_end - 1e-9:
        if integ.time >= 10.0 - 1e-9:
            integ.damping = late
        integ.run(int(round(min(every, 10.0) / integ.dt)) if integ.time < 10 else int(round(every / integ.dt)))
        r = np.linalg.norm(d.positions - d.centre_of_mass(), axis=1)
        rows.append((integ.time, integ.energy()["kinetic"], d.density[r < 10].mean(), analysis.roundness(d.positions)))
    return rows


if __name__ == "__main__":
    variants = [(json.loads(sys.argv[1]), float(sys.argv[2]))] if len(sys.argv) > 2 else [({"kgc": True}, 0.1), ({"kgc": True, "kgc_form": "mean"}, 0.1), ({"kgc": False}, 0.1)]
    print(f"threads {vdwdrop.get_num_threads()}")
    for kw, late in variants:
        print(f"\n{kw}, late damping {late}\n\n| t | kinetic | interior density | roundness |\n|---|---|---|---|")
        for t, ke, rho, rnd in study(kw, late):
            print(f"| {t:.0f} | {ke:.3g} | {rho:.4f} | {rnd:.4f} |")
