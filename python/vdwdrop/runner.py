"""One run end to end: equilibrate, shear, oscillate, analyse, write HDF5/XDMF/plots, summarise."""

from __future__ import annotations

import math
import os
import time as _time

import h5py
import numpy as np

from . import analysis, theory
from ._core import set_num_threads
from .config import to_toml, validate_config
from .experiment import equilibrate, oscillate, with_interior_pressures
from .io import RunFile, RunWriter, write_xdmf

__all__ = ["run_experiment", "analyze_run", "summary_text"]


def _core_temperature(frames, mass, radius) -> float:
    """Mass-weighted mean temperature within radius/2 of the centre of mass in the last frame."""
    if not frames or not len(frames.get("time", ())) or mass is None or not np.isfinite(radius):
        return math.nan
    x, T = frames["positions"][-1], frames["temperature"][-1]
    inside = np.linalg.norm(x - (mass[:, None] * x).sum(axis=0) / mass.sum(), axis=1) < 0.5 * radius
    return float((mass[inside] * T[inside]).sum() / mass[inside].sum()) if inside.any() else math.nan


def clustering_at_rest_and_end(equilibrium, frames) -> tuple[float, float]:
    """analysis.clustering_index of the equilibrium drop and of the free run's last frame (NaN where absent).

    The equilibrium drop, not the first frame: the shear halves the minor axis's spacing at
    lambda0 = 4, which that index would count as pairing.
    """
    x_eq = (equilibrium or {}).get("positions")
    start = analysis.clustering_index(x_eq) if x_eq is not None and len(x_eq) >= 3 else math.nan
    if not frames or len(frames.get("time", ())) == 0 or frames["positions"].shape[1] < 3:
        return start, math.nan
    return start, analysis.clustering_index(frames["positions"][-1])


def analyze_run(h5_path, write=True, t_max=None) -> dict:
    """Fit lambda(t) and derive the physics of a run file; stores the results in /analysis.

    With ``t_max`` the oscillation is fitted to the samples with t <= t_max only (the fit's window;
    the energy drift and temperatures stay those of the whole free run), and ``fit_t_max`` records it.
    """
    if t_max is not None and not (t_max > 0 and math.isfinite(t_max)):
        raise ValueError(f"t_max: the fit window must be a positive time, got {t_max}")
    run = RunFile(h5_path)
    ts = run.timeseries
    cfg = run.config
    eta = cfg.get("model", {}).get("eta", math.nan)
    info = run.equilibrium_info
    rho = float(info.get("interior_density", np.nanmean(ts["interior_density"][:1]) if len(ts["time"]) else math.nan))
    R = float(info.get("radius", math.nan))
    res: dict = {}
    t, lam = ts.get("time", np.array([])), ts.get("aspect_ratio_fixed", np.array([]))
    window = t <= t_max if t_max is not None else np.ones(len(t), dtype=bool)
    if t_max is not None:
        res["fit_t_max"] = float(t_max)
    try:
        fit = analysis.fit_oscillation(t[window], lam[window])
        res.update(fit)
        res["fit_ok"] = True
    except (ValueError, RuntimeError) as err:
        res.update({k: math.nan for k in ("period", "period_err", "damping", "damping_err", "amplitude",
                                          "amplitude_err", "omega", "omega_err", "phase", "phase_err",
                                          "offset", "offset_err", "rms_residual")})
        res["fit_ok"] = False
        res["fit_error"] = str(err)
    if "interior_pressure_eos" not in info and run.equilibrium and np.isfinite(R):
        try:
            info = with_interior_pressures(_equilibrium_drop(run, h5_path), cfg, info)
        except (KeyError, ValueError):  # no usable drop: the stored EOS value is no Laplace pressure
            info = {k: v for k, v in info.items() if k != "interior_pressure"}
    res["interior_pressure"] = p_in = float(info.get("interior_pressure", math.nan))
    sigma_laplace = analysis.surface_tension_laplace(p_in, R) if np.isfinite(p_in) else math.nan
    res["sigma_laplace"] = sigma_laplace
    # Cross-checks: the surface tension the measured frequency implies, Rayleigh's omega^2 rho R^3 / 6
    # and the exact viscous normal mode's (the theory at the paper's Re, slower than Rayleigh's).
    res["sigma_from_frequency"] = res["omega"] ** 2 * rho * R**3 / 6 if res["fit_ok"] else math.nan
    try:
        res["sigma_from_mode"] = theory.surface_tension_from_mode(res["omega"], rho, R, eta) if res["fit_ok"] else math.nan
    except (ValueError, RuntimeError):
        res["sigma_from_mode"] = math.nan
    res["interior_density"] = rho
    res["radius"] = R
    res["reynolds"] = analysis.reynolds_number(rho, sigma_laplace, R, eta) if sigma_laplace > 0 else math.nan
    sf = res["sigma_from_frequency"]
    res["reynolds_from_frequency"] = analysis.reynolds_number(rho, sf, R, eta) if sf > 0 else math.nan
    lin = analysis.linear_theory(sigma_laplace, rho, R, eta)
    res["linear_omega2"], res["linear_gamma2"], res["linear_period"] = lin["omega2"], lin["gamma2"], lin["period"]
    res["mode_damping"], res["mode_period"] = lin["mode_damping"], lin["mode_period"]
    e = ts.get("total_energy", np.array([]))
    res["energy_drift"] = float((e[-1] - e[0]) / abs(e[0])) if len(e) > 1 else math.nan
    T = ts.get("temperature", np.array([]))
    res["temperature_start"] = float(T[0]) if len(T) else math.nan
    res["temperature_end"] = float(T[-1]) if len(T) else math.nan
    res["core_temperature_end"] = _core_temperature(run.frames, (run.equilibrium or {}).get("mass"), R)
    res["clustering_equilibrium"], res["clustering_end"] = clustering_at_rest_and_end(run.equilibrium, run.frames)
    res["t_end"] = float(t[-1]) if len(t) else math.nan
    if write:
        try:
            with h5py.File(h5_path, "a") as f:
                g = f.require_group("analysis")
                for k, v in res.items():
                    g.attrs[k] = v
        except OSError as err:  # e.g. a file whose writer was killed: analyse, do not store
            res["not_stored"] = f"results not stored in the file: {err}"
    return res


# Amplitude of ln(lambda) above which the summary says that linear theory does not apply.
LINEAR_AMPLITUDE = 0.25
# h/d0 (model.h / drop.spacing) below which the summary says that the plain sums' rigidity raises a
# small oscillation's damping: the finest measured, 11 % above the exact mode with the hyperbolic
# kernel (docs/validation.md, "Damping of the small-amplitude oscillation"; 6-78 % at 1.8-2.9).
RIGID_H_OVER_D0 = 3.6
# Fraction of the particles paired up at the end of the free run (analysis.clustering_index: nearest
# neighbour within half the mean spacing) above which the summary says so: 0 in a liquid drop, 0.04
# with tau = 1 at eta = 0.1 and h/d0 = 2.5, 0.21 at h/d0 = 3.6 (docs/validation.md, "Without
# viscosity, and at eta = 0.1"; the default tau = 0.3 pairs none there: "The relaxation time").
CLUSTERING_NOTE = 0.01
# The default (KGC) scheme's small-amplitude damping falls short of the exact normal mode's by about
# this rate at N >= 2500 (0.00014-0.00025 with tau = 1, 0.00026-0.00027 at the default tau = 0.3 with
# the cap at N = 2500; its numerical gain without viscosity is 0.0001 at N = 2500;
# docs/validation.md, "Without viscosity, and at eta = 0.1"). The summary says so where it is a tenth
# of the exact mode's damping or more.
KGC_DAMPING_DEFICIT = 2e-4


def _relaxes_interface(model: dict) -> bool:
    """Did the run's interface relaxation act (Parameters::relaxes_interface)? A run file from
    before the option has no key: it ran without."""
    return bool(model.get("interface_relaxation")) and model.get("density", "continuity") == "continuity"


def summary_text(res: dict, run: RunFile | None = None, wall=None) -> str:
    def f(name, fmt="{:.4g}"):
        v = res.get(name, math.nan)
        return fmt.format(v) if isinstance(v, (int, float)) and np.isfinite(v) else "n/a"

    lines = ["vdwdrop run summary", "-" * 60]
    if run is not None:
        ex = run.config.get("experiment", {})
        m = run.config.get("model", {})
        kgc = f"{m.get('kgc')}{' (' + m['kgc_form'] + ')' if m.get('kgc') and 'kgc_form' in m else ''}" \
              f"{' kgc_cohesive=True' if m.get('kgc_cohesive') else ''}"
        kgc += (f" interface_relaxation={m['interface_relaxation']:g}{' (capped)' if m.get('relaxation_cap') else ''}"
                if _relaxes_interface(m) else "")
        lines.append(f"case: kernel={m.get('kernel')} kgc={kgc} lambda0={ex.get('aspect_ratio')} eta={m.get('eta')} "
                     f"N={run.equilibrium['positions'].shape[0] if run.equilibrium else '?'} t_end={ex.get('t_end')}")
    lines += [
        f"equilibrium: interior density {f('interior_density', '{:.5f}')}, radius {f('radius', '{:.3f}')}",
        f"oscillation: period {f('period', '{:.2f}')} ± {f('period_err', '{:.2f}')}, "
        f"damping {f('damping', '{:.5f}')} ± {f('damping_err', '{:.5f}')}, "
        f"amplitude (ln lambda) {f('amplitude', '{:.3f}')} ± {f('amplitude_err', '{:.3f}')}"
        + (f" (fitted over t <= {res['fit_t_max']:g})" if "fit_t_max" in res else ""),
        f"surface tension: Laplace (one drop) {f('sigma_laplace', '{:.3g}')}; from the measured frequency "
        f"{f('sigma_from_mode', '{:.3g}')} through the exact viscous mode, {f('sigma_from_frequency', '{:.3g}')} "
        f"through Rayleigh's omega^2 rho R^3 / 6 (Re = {f('reynolds_from_frequency', '{:.3g}')} with that)",
        f"linear theory (Laplace sigma): period {f('linear_period', '{:.2f}')}, damping {f('linear_gamma2', '{:.5f}')}; "
        f"Re = {f('reynolds', '{:.3g}')}",
        f"exact viscous normal mode (Laplace sigma): period {f('mode_period', '{:.2f}')}, damping {f('mode_damping', '{:.5f}')}",
        f"energy drift: {f('energy_drift', '{:.2e}')} (relative, over the free run)",
        f"temperature: mean {f('temperature_start', '{:.4f}')} at the start of the free run, "
        f"{f('temperature_end', '{:.4f}')} at its end ({f('core_temperature_end', '{:.4f}')} within R/2)",
    ]
    clustering = res.get("clustering_end", math.nan)
    if isinstance(clustering, (int, float)) and np.isfinite(clustering):
        lines.append(f"paired particles (nearest neighbour within half the mean spacing): fraction {f('clustering_equilibrium', '{:.3f}')} "
                     f"in the equilibrium drop, {clustering:.3f} at the end of the free run")
        if clustering > CLUSTERING_NOTE:
            lines.append(f"note: {clustering:.1%} of the particles have paired up by the end of the free run: the particle "
                         f"arrangement has collapsed locally and the figures above are not the liquid's. The cubic spline "
                         f"does this (the tensile instability); KGC with the continuity density does it with too little viscosity "
                         f"for its interface relaxation (model.interface_relaxation = 1: eta = 0 at the default h/d0 = 1.8, "
                         f"eta = 0.1 at h/d0 = 2.5 and 3.6; the default 0.3 held it off at all three over t = 400); a faster relaxation "
                         f"(0.1) held it off without viscosity at h/d0 = 1.8, and for small oscillations model.density = "
                         f"\"normalised_summation\" at h/d0 = 2.5 (docs/validation.md, \"The relaxation time\")")
    amplitude = res.get("amplitude", math.nan)
    fitted = isinstance(amplitude, (int, float)) and np.isfinite(amplitude)
    if fitted and abs(amplitude) > LINEAR_AMPLITUDE:
        lines.append(f"note: linear theory and the frequency's sigma are for small oscillations; this one's amplitude "
                     f"of ln lambda is {abs(amplitude):.2f}, above {LINEAR_AMPLITUDE} (lambda0 = 1.2 gives 0.19), "
                     f"and large oscillations are slower (docs/validation.md)")
    model = run.config.get("model", {}) if run is not None else {}
    spacing = run.config.get("drop", {}).get("spacing") if run is not None else None
    if (fitted and abs(amplitude) <= LINEAR_AMPLITUDE and not model.get("kgc") and model.get("kernel") == "hyperbolic"
            and model.get("h") and spacing and model["h"] / spacing < RIGID_H_OVER_D0):
        lines.append(f"note: at h/d0 = {model['h'] / spacing:.2f} (model.h / drop.spacing), below {RIGID_H_OVER_D0}, "
                     f"the particle arrangement's shear rigidity raises the damping of small oscillations above the "
                     f"liquid's (at the default h/d0 = 1.8, 30-63 % above the exact normal mode's; docs/validation.md, "
                     f"\"Damping of the small-amplitude oscillation\"): take the damping as an upper estimate, or run the "
                     f"default scheme, KGC with the interface relaxation (docs/validation.md, \"The interface relaxation\")")
    mode_damping = res.get("mode_damping", math.nan)
    if (fitted and abs(amplitude) <= LINEAR_AMPLITUDE and model.get("kgc") and isinstance(mode_damping, float)
            and 0 < mode_damping < 10 * KGC_DAMPING_DEFICIT):
        lines.append(f"note: with KGC the small oscillation's damping falls short of the exact mode's by about "
                     f"{KGC_DAMPING_DEFICIT:g} (measured at eta = 1 for N = 2500-10000 and at eta = 0.1 for N = 2500; without "
                     f"viscosity the corrected scheme's oscillation draws on the heat), which is {KGC_DAMPING_DEFICIT / mode_damping:.0%} of this drop's {mode_damping:.5f}: take the "
                     f"damping as a lower estimate (docs/validation.md, \"Without viscosity, and at eta = 0.1\")")
    if model.get("kgc") and model.get("density", "continuity") == "continuity" and not _relaxes_interface(model):
        lines.append("note: with KGC and the continuity density a motion grows beneath the surface and warms the "
                     "drop, at rest too (docs/validation.md, \"The paper's drop\"); model.interface_relaxation "
                     "removes it")
    if not res.get("fit_ok", True):
        lines.append(f"fit: {res.get('fit_error')}")
    if wall is not None:
        lines.append(f"wall time: {wall:.1f} s")
    return "\n".join(lines)


def _equilibrium_drop(run, path):
    """The Drop stored in a run file's /equilibrium group."""
    from ._core import Drop

    eq = run.equilibrium
    missing = [k for k in ("positions", "velocities", "density", "temperature", "mass") if k not in eq]
    if missing:
        raise ValueError(f"{path} holds no equilibrium drop (missing /equilibrium/{', '.join(missing)})")
    return Drop(eq["positions"], velocities=eq["velocities"], temperature=eq["temperature"], mass=eq["mass"],
                density=eq["density"])


def load_initial_drop(path, drop_config=None):
    """The equilibrium drop of a run file (its /equilibrium group) and its info, for ``initial=``.

    With ``drop_config`` (a configuration's [drop] table) the drop must match it: drop.nx * drop.ny
    particles of mass drop.mass, condensed from a lattice of drop.spacing where the file's own
    configuration made the drop (not where it too came from another file), so that the new run's
    drop.* settings describe the drop it runs. The equilibration settings are not compared; the
    run file names its source (/equilibrium initial_from).
    """
    run = RunFile(path)
    try:
        drop = _equilibrium_drop(run, path)
    except ValueError as err:
        raise ValueError(f"initial: {err}") from None
    if drop_config is not None:
        n = drop_config["nx"] * drop_config["ny"]
        if len(drop) != n:
            raise ValueError(f"initial: {path} holds {len(drop)} particles, the configuration drop.nx * drop.ny = {n}")
        mass, stored = np.asarray(drop.mass), (run.config or {}).get("drop", {})
        if not np.allclose(mass, drop_config["mass"], rtol=1e-9, atol=0.0):
            raise ValueError(f"initial: {path} holds particles of mass {mass.mean():g}, the configuration drop.mass = "
                             f"{drop_config['mass']:g}; give the drop settings of the run that made it")
        made_here = "initial_from" not in run.equilibrium_info
        if made_here and "spacing" in stored and not math.isclose(stored["spacing"], drop_config["spacing"], rel_tol=1e-9):
            raise ValueError(f"initial: {path} was made at drop.spacing = {stored['spacing']:g}, the configuration "
                             f"drop.spacing = {drop_config['spacing']:g}; give the drop settings of the run that made it")
    info = dict(run.equilibrium_info)
    info.update(cached=False, initial_from=os.path.abspath(path))
    return drop, info


def checkpoint_config(config: dict) -> dict:
    """A checkpoint's configuration as it ran: one written before model.kgc_form existed ran KGC in
    the mean form, one written before model.interface_relaxation existed ran without it, and one
    written before model.relaxation_cap existed ran its relaxation uncapped, so a resumed run keeps
    them (and its bits)."""
    model = config.get("model", {})
    if model.get("kgc") and "kgc_form" not in model:
        model = dict(model, kgc_form="mean")
    if model and "interface_relaxation" not in model:
        model = dict(model, interface_relaxation=0.0)
    if model and "relaxation_cap" not in model:
        model = dict(model, relaxation_cap=False)
    return dict(config, model=model) if model else config


def run_experiment(cfg, outdir, *, progress=True, log=print, stop=None, resume=False, initial=None) -> dict:
    """Run the experiment of ``cfg`` into ``outdir``: <name>.h5, .xdmf, PNG plots and summary.txt.

    A checkpoint ``outdir/checkpoint.h5`` is kept while the free run is under way (removed when it
    completes). ``resume=True`` continues from it, with the configuration stored there (``cfg`` may
    then only change output.threads). ``initial`` (a run file) starts from the equilibrium drop
    stored there instead of equilibrating; it must be the drop that cfg's [drop] describes. ``stop``
    is polled between chunks: when it returns True the run checkpoints, closes its file as
    'interrupted' and returns.
    """
    from .checkpoint import load_checkpoint

    wall0 = _time.perf_counter()
    ck_path = os.path.join(outdir, "checkpoint.h5")
    ck = None
    if resume:
        ck = load_checkpoint(ck_path)
        threads = cfg["output"]["threads"] if cfg else 0
        cfg = validate_config(checkpoint_config(ck["config"]))
        if threads:
            cfg["output"]["threads"] = threads
    cfg = validate_config(cfg)
    if cfg["output"]["threads"] > 0:
        set_num_threads(cfg["output"]["threads"])
    os.makedirs(outdir, exist_ok=True)
    name = cfg["output"]["name"]
    h5 = os.path.join(outdir, f"{name}.h5")
    if ck is None and initial is not None:
        drop, info = load_initial_drop(initial, cfg["drop"])
        info = with_interior_pressures(drop, cfg, info)
    elif ck is None:
        drop, info = equilibrate(cfg, progress=progress, stop=stop)
    if ck is None:
        log(f"equilibrium drop{' from ' + str(initial) if initial else ''}: t = {info['time']:.0f}"
            f"{' (cached)' if info.get('cached') else ''}, interior density "
            f"{info['interior_density']:.5f}, radius {info['radius']:.3f}, settled = {info['settled']}")
        writer = RunWriter(h5, to_toml(cfg), cfg, len(drop))
    else:
        drop = None
        writer = RunWriter(h5, to_toml(cfg), cfg, len(ck["drop"]["mass"]), mode="a")
        writer.truncate(int(ck["state"]["n_samples"]), int(ck["state"]["n_frames"]))
        log(f"resuming from {ck_path} at t = {ck['time']:.2f} (step {ck['step']})")
    status = "completed"
    try:
        if ck is None:
            writer.write_equilibrium(drop, info)
            drop.deform(cfg["experiment"]["aspect_ratio"])
        result = oscillate(drop, cfg, writer=writer, progress=progress, stop=stop, checkpoint_path=ck_path, resume=ck)
        if not result.completed:
            status = "interrupted"
    except BaseException as err:
        status = f"failed: {err}"
        raise
    finally:
        writer.close(status)
    if status == "interrupted":
        return {"h5": h5, "files": [h5, ck_path], "analysis": {}, "status": status, "checkpoint": ck_path,
                "time": result.integrator.time, "summary": "", "wall_seconds": _time.perf_counter() - wall0}
    if os.path.exists(ck_path):
        os.remove(ck_path)
    res = analyze_run(h5)
    files = [h5]
    if cfg["output"]["xdmf"]:
        files.append(write_xdmf(h5))
    if cfg["output"]["plots"]:
        from .plots import plot_all

        files += plot_all(h5, outdir, name)
    wall = _time.perf_counter() - wall0
    text = summary_text(res, RunFile(h5), wall)
    with open(os.path.join(outdir, "summary.txt"), "w") as f:
        f.write(text + "\n")
    files.append(os.path.join(outdir, "summary.txt"))
    return {"h5": h5, "files": files, "analysis": res, "summary": text, "wall_seconds": wall, "status": status}
