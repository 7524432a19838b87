"""`vdwdrop paper`: regenerate the results of Ma, Su, Liu & Meng (2015) and check its claims.

One command runs, through the sweep machinery (so a rerun skips what is done): the lambda0 x Re grid
(lambda0 in {1.5, 2, 3, 4}, eta in {1, 0.1}; paper Fig. 4-5), the cubic-spline twin of the
lambda0 = 4, eta = 1 case (Fig. 2 against Fig. 3), the lambda0 = 5 drop (Fig. 1), a small-amplitude
run (lambda0 = 1.2) for linear theory, and equilibrium drops of several sizes for the Laplace fit of
the surface tension. It writes figures, tables and REPORT.md into the output folder.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from . import analysis, theory
from .config import load_config
from .experiment import equilibrate
from .io import RunFile
from .runner import clustering_at_rest_and_end
from .sweep import run_id, run_sweep

__all__ = ["reproduce"]

GRID_LAMBDA = [1.5, 2.0, 3.0, 4.0]
GRID_ETA = [1.0, 0.1]
PAPER_TIMES = [0.0, 15.0, 50.0, 80.0, 120.0, 200.0, 300.0, 400.0]


def _settings(quick):
    if quick:  # 400 particles: periods scale as R^1.5, so t_end shrinks with the drop
        return {"overrides": ["drop.nx=20", "drop.ny=20", "experiment.t_end=150", "experiment.frame_every=5",
                              "equilibrate.t_max=80", "output.plots=false", "output.xdmf=false"],
                "sizes": [12, 16, 20, 24], "times": [0.0, 6.0, 20.0, 32.0, 48.0, 80.0, 120.0, 150.0]}
    return {"overrides": ["experiment.frame_every=5", "output.plots=false"],
            "sizes": [20, 30, 40, 50, 60], "times": PAPER_TIMES}


def _sweep_file(path, overrides, cache):
    sets = ", ".join(f'"{o}"' for o in overrides + [f"equilibrate.cache_dir='{cache}'"])
    runs = "".join(
        f'\n[[runs]]\n"experiment.aspect_ratio" = {lam}\n"model.eta" = {eta}\n"model.kernel" = "{k}"\n'
        for lam, eta, k in [(4.0, 1.0, "cubic"), (5.0, 1.0, "hyperbolic"), (1.2, 1.0, "hyperbolic")])
    text = (f'[sweep]\nname = "paper"\nset = [{sets}]\n\n[grid]\n"experiment.aspect_ratio" = {GRID_LAMBDA}\n'
            f'"model.eta" = {GRID_ETA}\n' + runs)
    with open(path, "w") as f:
        f.write(text)


def _laplace(sizes, overrides, cache, log):
    rows = []
    for n in sizes:
        cfg = load_config(None, overrides + [f"drop.nx={n}", f"drop.ny={n}", f"equilibrate.cache_dir='{cache}'"])
        drop, info = equilibrate(cfg)
        rows.append({"N": n * n, "radius": info["radius"], "interior_density": info["interior_density"],
                     "interior_pressure": info["interior_pressure"], "interior_pressure_eos": info["interior_pressure_eos"],
                     "settled": info["settled"]})
        log(f"laplace: N = {n * n}, R = {info['radius']:.3f}, p_in = {info['interior_pressure']:.5f}")
    R = np.array([r["radius"] for r in rows])
    dp = np.array([r["interior_pressure"] for r in rows])
    return rows, analysis.laplace_fit(R, dp)


def _kernel_verdict(hyperbolic, cubic):
    """Verdict on 'the cubic spline clusters and the hyperbolic kernel does not' from each run's
    clustering indices (equilibrium drop, end of the free run; NaN for a run that failed or is missing)."""
    h, c = (np.asarray(x, dtype=float) for x in (hyperbolic, cubic))
    for name, x in (("hyperbolic", h), ("cubic", c)):
        if not np.isfinite(x).any():
            return f"is not judged: the {name} run failed or is missing"
    ok = [a > b for a, b in zip(c, h) if np.isfinite(a) and np.isfinite(b)]
    if not ok:
        return "is not judged: the two runs have no index in common"
    return "holds here" if all(ok) else ("does not hold here" if not any(ok) else "holds in part here")


def _claims(table):
    """The paper's claims (physics.md section 8) against the grid; each with its evidence."""
    def val(lam, eta, key):
        return table.get((lam, eta), {}).get(key, math.nan)

    out = []

    def claim(text, pairs):
        ok = [a > b for a, b in pairs if np.isfinite(a) and np.isfinite(b)]
        verdict = "holds" if ok and all(ok) else ("does not hold" if ok and not any(ok) else
                                                  ("holds in part" if ok else "not measurable"))
        out.append((text, f"{sum(ok)} of {len(ok)} comparisons", verdict))

    claim("larger Re (eta 0.1 vs 1) gives a larger amplitude", [(val(l, 0.1, "amplitude"), val(l, 1.0, "amplitude")) for l in GRID_LAMBDA])
    claim("larger Re gives weaker damping", [(val(l, 1.0, "damping"), val(l, 0.1, "damping")) for l in GRID_LAMBDA])
    claim("larger Re gives a longer period", [(val(l, 0.1, "period"), val(l, 1.0, "period")) for l in GRID_LAMBDA])
    for eta in GRID_ETA:
        lams = GRID_LAMBDA
        claim(f"larger lambda0 gives a larger amplitude (eta = {eta})",
              [(val(b, eta, "amplitude"), val(a, eta, "amplitude")) for a, b in zip(lams, lams[1:])])
        claim(f"larger lambda0 gives a longer period (eta = {eta})",
              [(val(b, eta, "period"), val(a, eta, "period")) for a, b in zip(lams, lams[1:])])
    return out


def _reuse_note(rows):
    reused = [r for r in rows if r["status"] == "done (skipped)"]
    if not reused:
        return ""
    walls = [r["wall_seconds"] for r in reused if np.isfinite(r["wall_seconds"])]
    return (f"; {len(reused)} of {len(rows)} runs were already done and reused (their files record "
            f"{sum(walls):.0f} s of run time, without equilibration)")


def _fmt(v, f="{:.4g}"):
    return f.format(v) if isinstance(v, (int, float)) and np.isfinite(v) else "n/a"


def reproduce(outdir, quick=False, workers=None, log=print) -> str:
    """Run everything and write REPORT.md; returns its path."""
    from .plots import plt, plot_shapes

    t0 = time.perf_counter()
    os.makedirs(outdir, exist_ok=True)
    cache = os.path.abspath(os.path.join(outdir, "cache"))
    s = _settings(quick)
    sweep_path = os.path.join(outdir, "paper_sweep.toml")
    _sweep_file(sweep_path, s["overrides"], cache)
    res = run_sweep(sweep_path, outdir, workers=workers, log=log)
    rows = {r["run"]: r for r in res["rows"]}

    def h5(lam, eta, kernel=None):
        ov = {"experiment.aspect_ratio": lam, "model.eta": eta}
        if kernel:
            ov["model.kernel"] = kernel
        return os.path.join(outdir, run_id(ov), "run.h5"), rows.get(run_id(ov), {})

    model_overrides = [o for o in s["overrides"] if not o.startswith("drop.")]
    lap_rows, lap = _laplace(s["sizes"], model_overrides, cache, log)
    sigma = lap["sigma"]
    cfg = load_config(None, model_overrides)
    m = cfg["model"]
    sigma_continuum = theory.planar_surface_tension(cfg["drop"]["temperature"], m["alpha"], m["beta"], m["k"], m["H"],
                                                    m["kernel"], dz=0.05).sigma  # converged to 1e-4 (tests)

    # tables
    table = {}
    for lam in GRID_LAMBDA:
        for eta in GRID_ETA:
            path, row = h5(lam, eta)
            if row.get("status") in ("completed", "done (skipped)"):
                a = RunFile(path).analysis
                rho, R = a.get("interior_density", math.nan), a.get("radius", math.nan)
                a["reynolds_laplace"] = analysis.reynolds_number(rho, sigma, R, eta) if sigma > 0 else math.nan
                table[(lam, eta)] = a
    figs = []
    for eta, fig in ((1.0, "fig4_lambda_eta1.png"), (0.1, "fig5_lambda_eta0.1.png")):
        f, ax = plt.subplots(figsize=(7, 4))
        for lam in GRID_LAMBDA:
            path, row = h5(lam, eta)
            if os.path.exists(path) and row.get("status") != "failed":
                ts = RunFile(path).timeseries
                ax.plot(ts["time"], ts["aspect_ratio_fixed"], label=f"λ0 = {lam}")
        ax.axhline(1, color="0.6", lw=0.5)
        ax.set_xlabel("t")
        ax.set_ylabel("a/b")
        ax.set_title(f"η = {eta}")
        ax.legend(fontsize=8)
        f.tight_layout()
        f.savefig(os.path.join(outdir, fig), dpi=110)
        plt.close(f)
        figs.append(fig)
    shape_figs = {}
    for name, (lam, eta, kernel) in {"fig1_lambda5": (5.0, 1.0, "hyperbolic"), "fig2_cubic": (4.0, 1.0, "cubic"),
                                     "fig3_hyperbolic": (4.0, 1.0, None)}.items():
        path, row = h5(lam, eta, kernel)
        if os.path.exists(path) and row.get("status") != "failed":
            plot_shapes(RunFile(path), os.path.join(outdir, f"{name}.png"), times=s["times"])
            shape_figs[name] = f"{name}.png"
    # clustering: cubic against hyperbolic
    clus = {}
    f, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for label, (path, row) in (("hyperbolic", h5(4.0, 1.0)), ("cubic", h5(4.0, 1.0, "cubic"))):
        if not os.path.exists(path) or row.get("status") == "failed":
            continue
        run = RunFile(path)
        ci = [analysis.clustering_index(x) for x in run.frames["positions"]]
        clus[label] = clustering_at_rest_and_end(run.equilibrium, run.frames)
        ax1.plot(run.frames["time"], ci, label=label)
        ax2.hist(analysis.nearest_neighbour_distances(run.frames["positions"][-1]), bins=60, histtype="step", label=label)
    ax1.set_xlabel("t")
    ax1.set_ylabel("fraction with nearest neighbour < d/2")
    ax2.set_xlabel("nearest-neighbour distance at the end")
    ax1.legend(fontsize=8)
    ax2.legend(fontsize=8)
    f.tight_layout()
    f.savefig(os.path.join(outdir, "clustering.png"), dpi=110)
    plt.close(f)
    # Laplace
    f, ax = plt.subplots(figsize=(5, 4))
    Rl = np.array([r["radius"] for r in lap_rows])
    ax.plot(1 / Rl, [r["interior_pressure"] for r in lap_rows], "o", label="p_in (virial, r < R/2)")
    xx = np.linspace(0, 1.1 / Rl.min(), 50)
    ax.plot(xx, lap["sigma"] * xx + lap["offset"], "k--", label=f"σ = {lap['sigma']:.3g} ± {lap['sigma_err']:.2g}")
    ax.set_xlabel("1/R")
    ax.set_ylabel("p_in")
    ax.legend(fontsize=8)
    f.tight_layout()
    f.savefig(os.path.join(outdir, "laplace.png"), dpi=110)
    plt.close(f)
    # small amplitude against linear theory
    path, row = h5(1.2, 1.0, "hyperbolic")
    lin_line = "small-amplitude run missing"
    if os.path.exists(path) and row.get("status") != "failed":
        a = RunFile(path).analysis
        lt = analysis.linear_theory(sigma, a["interior_density"], a["radius"], 1.0)
        laplace_vs_mode = 100 * (sigma / a.get("sigma_from_mode", np.nan) - 1)
        lin_line = (f"measured period {_fmt(a.get('period'))} ± {_fmt(a.get('period_err'))}, damping "
                    f"{_fmt(a.get('damping'))} ± {_fmt(a.get('damping_err'))}; linear theory with the Laplace σ: "
                    f"period {_fmt(lt['period'])}, damping γ₂ = {_fmt(lt['gamma2'])}; the exact normal mode of the "
                    f"viscous drop: period {_fmt(lt['mode_period'])}, damping {_fmt(lt['mode_damping'])}. The measured frequency "
                    f"implies σ = {_fmt(a.get('sigma_from_mode'))} through the exact viscous mode (the Laplace fit's σ is "
                    f"{_fmt(laplace_vs_mode, '{:+.1f}')} % from it) and {_fmt(a.get('sigma_from_frequency'))} "
                    f"through Rayleigh's ω²ρR³/6, which neglects the viscosity's slowing of the mode")

    lines = ["# Reproduction of Ma, Su, Liu & Meng (2015)", "",
             f"Made by `vdwdrop paper{' --quick' if quick else ''}` in {time.perf_counter() - t0:.0f} s "
             f"(wall){_reuse_note(res['rows'])}. "
             f"{'Reduced version: 400 particles, t = 150.' if quick else '2500 particles, t = 400.'}",
             "The default scheme (docs/validation.md): the equilibrium drop condensed with the normalised "
             "summation density, the free run with the continuity density, the work term paired with each "
             "particle's own stress, kernel gradient correction as configured (`model.kgc`, on by default, the drop "
             "condensed with it) and the free run's interface density relaxed to the positions', capped at the "
             "densest density nearby (`model.interface_relaxation`, `model.relaxation_cap`).", "",
             "## Surface tension (Laplace fit over drop sizes)", "",
             "p_in is the mechanical (pair-virial) pressure of the interior (r < R/2), "
             "P = Σ(m u⊗u + ½Σ_j x_ij⊗F_ij)/A; the vdW EOS at the SPH density is shown for comparison (it misses "
             "the discrete sums the particles feel, and its error is as large as σ/R). Fit: p_in = σ/R + offset.", "",
             "| N | R | interior density | p_in (virial) | p (EOS) | σ = p_in R | settled |",
             "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['N']} | {r['radius']:.3f} | {r['interior_density']:.5f} | {r['interior_pressure']:.5f} | "
              f"{r['interior_pressure_eos']:.4f} | {r['interior_pressure'] * r['radius']:.3f} | {r['settled']} |"
              for r in lap_rows]
    lines += ["", f"σ = {lap['sigma']:.4g} ± {lap['sigma_err']:.2g} (offset {lap['offset']:.4g} ± {lap['offset_err']:.2g}, "
              f"0 for a drop in vacuum); the model's continuum limit, a planar interface in mean-field theory "
              f"(`theory.planar_surface_tension`), has σ = {sigma_continuum:.4g}.", "",
              "![Laplace](laplace.png)", "",
              "## λ0 × Re grid (paper Fig. 4 and 5)", "",
              "| λ0 | η | period | damping | amplitude (ln λ) | Re (Laplace σ) | Re (σ from frequency) |", "|---|---|---|---|---|---|---|"]
    for lam in GRID_LAMBDA:
        for eta in GRID_ETA:
            a = table.get((lam, eta), {})
            lines.append(f"| {lam} | {eta} | {_fmt(a.get('period'))} ± {_fmt(a.get('period_err'), '{:.2g}')} | "
                         f"{_fmt(a.get('damping'))} ± {_fmt(a.get('damping_err'), '{:.2g}')} | "
                         f"{_fmt(a.get('amplitude'))} | {_fmt(a.get('reynolds_laplace'))} | {_fmt(a.get('reynolds_from_frequency'))} |")
    lines += ["", "![eta 1](fig4_lambda_eta1.png)", "", "![eta 0.1](fig5_lambda_eta0.1.png)", "",
              "## Claims of the paper", "", "| claim | evidence | verdict |", "|---|---|---|"]
    lines += [f"| {c} | {e} | {v} |" for c, e, v in _claims(table)]
    ci_h = clus.get("hyperbolic", (math.nan, math.nan))
    ci_c = clus.get("cubic", (math.nan, math.nan))
    lines += ["", "## Kernels: cubic spline (Fig. 2) against hyperbolic (Fig. 3)", "",
              f"Clustering index (fraction of particles whose nearest neighbour is closer than half the mean "
              f"spacing) of the equilibrium drop: hyperbolic {_fmt(ci_h[0])}, cubic {_fmt(ci_c[0])}; at the end "
              f"of the free run: hyperbolic {_fmt(ci_h[1])}, cubic {_fmt(ci_c[1])}. (Right after the shear the "
              f"index counts the minor axis's halved spacing, not pairing: it is read at rest and at the end.) "
              f"The paper's claim that the cubic spline clusters and the hyperbolic kernel does not "
              f"{_kernel_verdict(ci_h, ci_c)}.", "",
              "![clustering](clustering.png)", ""]
    lines += [f"![{k}]({v})" for k, v in shape_figs.items()]
    lines += ["", "## Linear theory (λ0 = 1.2, η = 1)", "", lin_line, "",
              "Failed runs: " + (", ".join(f"{r['run']} ({r['error']})" for r in res["rows"] if r["status"] == "failed") or "none"),
              f"Results table: {os.path.basename(res['csv'])}, {os.path.basename(res['h5'])}.", ""]
    report = os.path.join(outdir, "REPORT.md")
    with open(report, "w") as f:
        f.write("\n".join(lines))
    return report
