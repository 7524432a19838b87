"""Density treatments compared on a held equilibrium drop (docs/validation.md, "Density treatment").

A lattice of N x N particles condenses under the thermostat (T = 0.2) with a strong velocity damping
(rate 1) to t = 10, then a weak one (--late-damping, 0.1), and is held so to t_end. At each report time it prints the
interior pressure times the radius, P R (Laplace's sigma in 2D), with P the virial pressure of the
particles within half the radius: over the area their densities give (P_label, as the run summary
measures it) and over the circle's own area (P_geom, independent of the density field). R is the
equivalent radius of the interior density. Each treatment starts twice (--starts): from the lattice's
unset density ("summation": the Integrator sets it, normalised for the continuity treatments) and
from the uniform m / d0^2 ("uniform"); "plain" starts from the plain sum, its edge at about half the
interior.

With --oscillate LAMBDA, each held drop (to t_end) is then sheared to aspect ratio LAMBDA and runs
free for --t-free; the fitted period and damping are printed beside the damped Rayleigh period
2 pi / (omega_2^2 - gamma_2^2)^(1/2) with the drop's own sigma = P_label R, and gamma_2 = 4 nu / R^2.

    .venv/bin/python scripts/density_study.py [--n 30] [--t-end 300] [--report 100,200,300]
                                              [--treatments NAME,...] [--starts summation,uniform]
                                              [--work own|symmetric] [--eta 1] [--kgc] [--kgc-held] [--kgc-form mean]
                                              [--oscillate LAMBDA --t-free 300 [--free-density NAME]]
                                              [--shear 1.2,2,3,4,5] [--laplace 20,30,40,50,60]
                                              [--spacing 0.75] [--dt DT] [--h H] [--workers 2]
"""

import argparse
import json
import math
import multiprocessing as mp
import os

import numpy as np

TREATMENTS = {
    "continuity": dict(density="continuity", shepard_every=0),
    "shepard20": dict(density="continuity", shepard_every=20),
    "shepard20_interior": dict(density="continuity", shepard_every=20, shepard_none=0.9, shepard_full=0.97),
    "delta0.1": dict(density="continuity", shepard_every=0, delta=0.1),
    "summation": dict(density="summation", shepard_every=0),
    "normalised_summation": dict(density="normalised_summation", shepard_every=0),
}


def held_drop(args):
    name, start, n, t_end, report, extra, oscillate = args
    d0 = extra["spacing"]
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import vdwdrop
    from vdwdrop import analysis
    from vdwdrop.experiment import interior_density_and_radius

    # spacing d0 at the mass (d0 / 0.75)^2: the same density m / d0^2, h, H and total mass per area
    drop = vdwdrop.Drop.lattice(n, n, spacing=d0, temperature=0.2, mass=(d0 / 0.75) ** 2)
    if start == "uniform":
        drop.density[:] = 1.0 / 0.75**2
    elif start == "plain":  # the plain sum, with its surface deficit (an unset density starts normalised)
        vdwdrop.Integrator(drop, density="summation")
    kw = dict(TREATMENTS[name], **extra)
    eta = kw.pop("eta")
    kgc = kw.pop("kgc")
    kw.pop("free_density")
    kw.pop("late_damping")
    kw.pop("shear")
    kw.pop("spacing")
    for key in ("dt", "h"):  # the Integrator's defaults unless given
        if kw[key] is None:
            kw.pop(key)
    kgc_held = kw.pop("kgc_held")
    integ = vdwdrop.Integrator(drop, kgc=kgc_held, thermostat=0.2, damping=1.0, **kw)
    dt = integ.dt
    rows = []
    integ.run(int(round(10 / dt)))
    integ.damping = extra["late_damping"]
    for t in report:
        integ.run(int(round((t - integ.time) / dt)))
        rho_in, R = interior_density_and_radius(drop)
        c = drop.positions.mean(axis=0)
        r = np.linalg.norm(drop.positions - c, axis=1)
        inside = r < 0.5 * R
        W = integ.pair_virial()
        p_label = analysis.virial_pressure(drop.positions, drop.velocities, drop.mass, drop.density, W, inside)
        kin = float((drop.mass[inside, None] * drop.velocities[inside] ** 2).sum())
        p_geom = 0.5 * (kin + float(np.trace(W[inside].sum(axis=0)))) / (math.pi * (0.5 * R) ** 2)
        edge = np.argsort(r)[-4 * n:]
        rows.append(dict(treatment=name, start=start, t=round(integ.time, 6), PR_label=p_label * R,
                         PR_geom=p_geom * R, R=R, rho_in=rho_in, rho_edge=float(drop.density[edge].mean()),
                         beyond=int((r > R + 1).sum()), T_mean=float(drop.temperature.mean())))
    if extra.get("shear"):
        for lam in extra["shear"]:
            row = dict(treatment=name, start=start, t=-2, shear=lam)
            for dens in ("summation", "normalised_summation"):
                e = drop.copy()
                e.velocities[:] = 0
                e.deform(lam)
                # the summed densities of the sheared drop; the continuity density keeps the held drop's
                row[dens] = float(_summed(e, dens, kw.get("h", 1.35)).max())
            row["held_max"] = float(drop.density.max())
            rows.append(row)
    if oscillate:
        lam, t_free = oscillate
        drop.velocities[:] = 0
        drop.deform(lam)
        free_kw = dict(kw, **TREATMENTS[extra["free_density"]]) if extra["free_density"] else kw
        free = vdwdrop.Integrator(drop, kgc=kgc, eta=eta, **free_kw)
        ts, ys = [0.0], [analysis.aspect_ratio_fixed(drop.positions, drop.mass)]
        e0 = free.energy()["total"]
        try:
            while free.time < t_free - 1e-9:
                free.run(20)
                ts.append(free.time)
                ys.append(analysis.aspect_ratio_fixed(drop.positions, drop.mass))
            failure = ""
        except vdwdrop.NumericalError as err:
            failure = str(err)
        last = rows[-1]
        sigma, rho, R = last["PR_label"], last["rho_in"], last["R"]
        th = analysis.linear_theory(sigma, rho, R, eta)
        try:
            fit = analysis.fit_oscillation(np.array(ts), np.array(ys))
        except ValueError as err:
            fit = dict(period=math.nan, damping=math.nan, period_err=math.nan, damping_err=math.nan)
            failure = failure or str(err)
        c = drop.positions.mean(axis=0)
        r = np.linalg.norm(drop.positions - c, axis=1)
        T = drop.temperature
        rows.append(dict(treatment=name, start=start, t=-1, period=fit["period"], period_err=fit["period_err"],
                         damping=fit["damping"], damping_err=fit["damping_err"], theory_period=th["period"],
                         gamma2=th["gamma2"], drift=(free.energy()["total"] - e0) / abs(e0),
                         T_core=float(T[r < 0.5 * R].mean()), T_mean=float(T.mean()), failure=failure,
                         first_min=float(np.min(ys)), t_first_min=float(ts[int(np.argmin(ys))])))
    return rows


def _summed(drop, density, h=1.35):
    """The summation density of `density` at the drop's positions, by brute force (small drops only;
    the Integrator refuses densities >= 1/b)."""
    import vdwdrop

    x, m = drop.positions, drop.mass
    r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    W = vdwdrop.Kernel("hyperbolic", h).w(r.ravel()).reshape(r.shape)
    raw = W @ m
    return raw if density == "summation" else raw / (W @ (m / raw))



def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--t-end", type=float, default=300)
    ap.add_argument("--report", default="100,200,300")
    ap.add_argument("--treatments", default=",".join(TREATMENTS))
    ap.add_argument("--starts", default="summation,uniform")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--work", choices=("own", "symmetric"), default="own")
    ap.add_argument("--late-damping", type=float, default=0.1, help="damping rate after t = 10")
    ap.add_argument("--eta", type=float, default=1.0)
    ap.add_argument("--kgc", action="store_true", help="KGC in the free run")
    ap.add_argument("--kgc-held", action="store_true", help="KGC while the drop condenses and is held")
    ap.add_argument("--kgc-form", choices=("variational", "mean"), default="variational", help="how KGC's L enters the pair terms")
    ap.add_argument("--interface-relaxation", type=float, default=0.0, help="the continuity density's interface "
                    "relaxation time (model.interface_relaxation; 0, the default here: none, as in the figures of "
                    "docs/validation.md measured with this script)")
    ap.add_argument("--oscillate", type=float, default=0.0)
    ap.add_argument("--shear", help="comma-separated aspect ratios: the held drop's summed densities after each shear")
    ap.add_argument("--t-free", type=float, default=300.0)
    ap.add_argument("--free-density", choices=tuple(TREATMENTS), help="the free run's density treatment "
                    "(default: the held drop's), started from the held drop's density")
    ap.add_argument("--spacing", type=float, default=0.75, help="lattice spacing d0, at particle mass "
                    "(d0 / 0.75)^2 so that the density, h and H stay those of d0 = 0.75")
    ap.add_argument("--dt", type=float, help="time step (default: the Integrator's)")
    ap.add_argument("--h", type=float, help="short smoothing length (default: the Integrator's, 1.35)")
    ap.add_argument("--json", help="also write the rows here")
    ap.add_argument("--laplace", help="comma-separated lattice sizes: held drops of the first treatment and "
                    "start, each reported at the last report time, and Laplace's fit P = sigma / R + c over them")
    a = ap.parse_args()
    report = [float(t) for t in a.report.split(",") if float(t) <= a.t_end]
    extra = dict(work=a.work, kgc_form=a.kgc_form, interface_relaxation=a.interface_relaxation, eta=a.eta, kgc=a.kgc, free_density=a.free_density, late_damping=a.late_damping,
                 kgc_held=a.kgc_held, spacing=a.spacing, dt=a.dt, h=a.h, shear=[float(v) for v in a.shear.split(",")] if a.shear else None)
    osc = (a.oscillate, a.t_free) if a.oscillate else None
    jobs = [(t, s, a.n, a.t_end, report, extra, osc) for t in a.treatments.split(",") for s in a.starts.split(",")]
    if a.laplace:
        t, s = a.treatments.split(",")[0], a.starts.split(",")[0]
        jobs = [(t, s, int(n), a.t_end, report[-1:], extra, None) for n in a.laplace.split(",")]
    with mp.get_context("spawn").Pool(a.workers) as pool:
        results = pool.map(held_drop, jobs, chunksize=1)
    rows = [r for res in results for r in res]
    print(f"{'treatment':22s} {'start':9s} {'t':>6s} {'P*R label':>10s} {'P*R geom':>10s} {'R':>7s} "
          f"{'rho_in':>7s} {'rho_edge':>8s} {'beyond R+1':>10s}")
    for r in rows:
        if r["t"] == -2:
            print(f"{r['treatment']:22s} {r['start']:9s} shear to {r['shear']}: max summation density "
                  f"{r['summation']:.4f}, normalised {r['normalised_summation']:.4f} (held drop's max "
                  f"{r['held_max']:.4f}; 1/b = 2)")
            continue
        if r["t"] < 0:
            print(f"{r['treatment']:22s} {r['start']:9s} free: period {r['period']:.2f} +- {r['period_err']:.2f} "
                  f"(theory {r['theory_period']:.2f}), damping {r['damping']:.5f} +- {r['damping_err']:.5f} "
                  f"(4 nu/R^2 {r['gamma2']:.5f}), first minimum {r['first_min']:.4f} at t = {r['t_first_min']:.1f}, "
                  f"energy drift {r['drift']:.2e}, T core/mean {r['T_core']:.4f}/{r['T_mean']:.4f} {r['failure']}")
            continue
        print(f"{r['treatment']:22s} {r['start']:9s} {r['t']:6.0f} {r['PR_label']:10.4f} {r['PR_geom']:10.4f} "
              f"{r['R']:7.3f} {r['rho_in']:7.4f} {r['rho_edge']:8.4f} {r['beyond']:10d}")
    if a.laplace:
        from vdwdrop import analysis

        R = np.array([r["R"] for r in rows])
        for key in ("PR_label", "PR_geom"):
            fit = analysis.laplace_fit(R, np.array([r[key] for r in rows]) / R)
            print(f"Laplace fit ({key[3:]} area): sigma = {fit['sigma']:.4f} +- {fit['sigma_err']:.4f}, "
                  f"offset {fit['offset']:.5f} +- {fit['offset_err']:.5f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
