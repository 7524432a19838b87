"""The two forms of kernel gradient correction against the plain gradient: torque and angular momentum
(docs/validation.md, "Kernel gradient correction").

1. The net torque of the pair terms, |sum_i m_i x_i x a_i| / sum_i m_i |x_i| |a_i|, on a jittered
   12 x 12 lattice at uniform density with a velocity field and uneven temperatures, every particle
   fully corrected (kgc_none = 0): the variational form's vanishes to round-off (docs/physics.md
   section 4), the mean form's and the plain gradient's (the viscous stress is not central) do not.
2. The total angular momentum of an equilibrium drop sheared to lambda0 = 1.2 and run free with each
   force law (it starts at zero).

    .venv/bin/python scripts/kgc_forms.py RUN.h5 [--t 25]
"""

import argparse

import numpy as np

import vdwdrop
from vdwdrop import config
from vdwdrop.io import RunFile
from vdwdrop.runner import load_initial_drop

FORMS = {"plain": dict(kgc=False), "mean": dict(kgc=True, kgc_form="mean"),
         "variational": dict(kgc=True, kgc_form="variational")}


def stirred_lattice():
    lat = vdwdrop.Drop.lattice(12, 12)
    x = np.array(lat.positions)
    i = np.arange(len(x))
    x[:, 0] += 0.05 * np.sin(3.0 * i)
    x[:, 1] += 0.05 * np.cos(5.0 * i)
    u = np.c_[0.02 * np.sin(i), 0.01 * np.cos(2.0 * i)]
    T = 0.2 + 0.02 * np.sin(7.0 * i)
    return vdwdrop.Drop(x, velocities=u, temperature=T, mass=np.ones(len(x)), density=np.full(len(x), 1 / 0.75**2))


def relative_torque(kw):
    d = stirred_lattice()
    a = vdwdrop.Integrator(d, kgc_none=0.0, kgc_full=1e-9, **kw).derivatives()[0]
    x = np.asarray(d.positions)
    return abs((x[:, 0] * a[:, 1] - x[:, 1] * a[:, 0]).sum()) / (np.hypot(*x.T) * np.hypot(*a.T)).sum()


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run file whose /equilibrium drop is sheared")
    p.add_argument("--t", type=float, default=25.0, help="duration of each free run")
    args = p.parse_args()
    print(f"threads {vdwdrop.get_num_threads()}")
    print("| force law | relative torque, fully corrected lattice |\n|---|---|")
    for name, kw in FORMS.items():
        print(f"| {name} | {relative_torque(kw):.1e} |")
    drop0, _ = load_initial_drop(args.run)
    base = config.integrator_kwargs(RunFile(args.run).config)
    base.pop("kgc_form", None)
    times = np.linspace(args.t / 5, args.t, 5)
    print("\n| force law | " + " | ".join(f"L at t = {t:g}" for t in times) + " |")
    print("|---|" + "---|" * len(times))
    for name, kw in FORMS.items():
        d = vdwdrop.Drop(np.array(drop0.positions), velocities=np.array(drop0.velocities),
                         temperature=np.array(drop0.temperature), mass=np.array(drop0.mass),
                         density=np.array(drop0.density))
        d.deform(1.2)  # velocities to zero: the angular momentum starts at 0
        integ = vdwdrop.Integrator(d, **dict(base, **kw))
        row = []
        for t in times:
            integ.run(int(round(t / integ.dt)) - integ.step_count)
            row.append(f"{integ.angular_momentum():.3f}")
        print(f"| {name} | " + " | ".join(row) + " |", flush=True)


if __name__ == "__main__":
    main()
