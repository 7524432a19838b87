"""Energy drift of the free (adiabatic) scheme against dt and scheme: a condensing 30 x 30 block,
every term on, from the lattice at rest, to t = 10.

    .venv/bin/python scripts/energy_drift_study.py
"""

import vdwdrop


def drift(t_end=10.0, **kw):
    d = vdwdrop.Drop.lattice(30, 30)
    integ = vdwdrop.Integrator(d, **kw)
    e0 = integ.energy()["total"]
    integ.run(int(round(t_end / integ.dt)))
    return (integ.energy()["total"] - e0) / abs(e0)


if __name__ == "__main__":
    print(f"threads {vdwdrop.get_num_threads()}")
    print("| variant | relative drift of E over t = 10 |\n|---|---|")
    plain = dict(kgc=False, interface_relaxation=0.0)  # the uncorrected sums, no interface relaxation
    for kw in [dict(), dict(dt=0.0025), dict(scheme="predictor_corrector"), dict(kgc_form="mean"),
               plain, dict(plain, dt=0.0025), dict(plain, dt=0.00125), dict(plain, scheme="predictor_corrector"),
               dict(plain, density="normalised_summation"), dict(plain, density="summation"),
               dict(plain, work="symmetric"), dict(plain, shepard_every=20), dict(plain, delta=0.1)]:
        print(f"| {kw or 'defaults (KGC, interface relaxation, leapfrog, dt = 0.005)'} | {drift(**kw):.2e} |")
