"""The drop experiment (physics.md section 7): equilibrate, shear, oscillate, measure.

Example::

    import vdwdrop
    from vdwdrop import experiment, config
    cfg = config.load_config(overrides=["drop.nx=20", "drop.ny=20", "experiment.t_end=20"])
    drop, info = experiment.equilibrate(cfg)
    drop.deform(cfg["experiment"]["aspect_ratio"])
    result = experiment.oscillate(drop, cfg)
    fit = vdwdrop.analysis.fit_oscillation(result.timeseries["time"], result.timeseries["aspect_ratio_fixed"])
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
import time as _time
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import analysis
from ._core import Drop, Integrator, __version__
from .config import default_config, integrator_kwargs, validate_config
from .io import TIMESERIES

__all__ = ["Interrupted", "equilibrate", "equilibration_dt", "equilibration_model", "interior_pressures",
           "with_interior_pressures", "oscillate", "OscillationResult", "cache_directory", "equilibrium_key", "sample"]


def _progress(total, desc, enabled):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="t", mininterval=0.5, smoothing=0.1,
                bar_format="{l_bar}{bar}| t={n:.1f}/{total:.0f} [{elapsed}<{remaining}{postfix}]")


def _tick(bar, dt):
    if bar is not None:
        bar.update(min(dt, max(bar.total - bar.n, 0.0)))


def cache_directory(cfg) -> str:
    d = cfg["equilibrate"]["cache_dir"] or os.environ.get("VDWDROP_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "vdwdrop")
    return d


def equilibration_dt(cfg) -> float:
    """The equilibration time step: equilibrate.dt, or model.dt where that is 0."""
    return cfg["equilibrate"]["dt"] or cfg["model"]["dt"]


def equilibration_model(cfg) -> dict:
    """The [model] section as the equilibration runs it: equilibrate.density, and equilibrate.dt,
    equilibrate.shepard_every and equilibrate.cohesive_every in place of the model's values where
    they are set; the corrections of an evolved density (delta, interface_relaxation) only where
    equilibrate.density is continuity."""
    eq, model = cfg["equilibrate"], cfg["model"]
    as_model = model["shepard_every"] if eq["density"] == "continuity" else 0
    return dict(model, dt=equilibration_dt(cfg), density=eq["density"],
                shepard_every=as_model if eq["shepard_every"] < 0 else eq["shepard_every"],
                delta=model["delta"] if eq["density"] == "continuity" else 0.0,
                interface_relaxation=model["interface_relaxation"] if eq["density"] == "continuity" else 0.0,
                cohesive_every=eq["cohesive_every"] or model["cohesive_every"])


def equilibrium_key(cfg) -> str:
    """Hash of every parameter that shapes the equilibrium drop (and the vdwdrop version)."""
    eq = {k: v for k, v in cfg["equilibrate"].items()
          if k not in ("cache", "cache_dir", "dt", "shepard_every", "cohesive_every")}
    model = equilibration_model(cfg)
    if model.get("cohesive_every") == 1:
        del model["cohesive_every"]  # the exact default: keys of drops cached before the option stay valid
    if model.get("kgc_cohesive") is False:
        del model["kgc_cohesive"]  # likewise
    if not model.get("interface_relaxation"):
        model.pop("interface_relaxation", None)  # likewise, and its weight's scale with it
        model.pop("interface_acceleration", None)
        model.pop("relaxation_cap", None)
    if model.get("relaxation_cap") is False:
        model.pop("relaxation_cap", None)  # the option's absence: keys of drops cached before it stay valid
    if not eq["kgc"]:
        model.pop("kgc_form", None)  # no part in a drop condensed without KGC: such keys stay as they were
    blob = json.dumps({"model": model, "drop": cfg["drop"], "equilibrate": eq, "version": __version__},
                      sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def _save_drop(path, drop, info):
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), suffix=".tmp")
    os.close(fd)
    try:
        with open(tmp, "wb") as f:
            np.savez(f, positions=drop.positions, velocities=drop.velocities, density=drop.density,
                     temperature=drop.temperature, mass=drop.mass, info=json.dumps(info))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _load_drop(path):
    with np.load(path) as z:
        drop = Drop(z["positions"], velocities=z["velocities"], temperature=z["temperature"], mass=z["mass"],
                    density=z["density"])
        info = json.loads(str(z["info"]))
    return drop, info


class Interrupted(Exception):
    """The run was asked to stop (SIGINT/SIGTERM) before it could checkpoint."""


def equilibrate(cfg=None, *, progress=False, use_cache=None, stop=None):
    """Condense the lattice of ``cfg['drop']`` into a quasi-equilibrium circular drop.

    The thermostat holds T at drop.temperature; a strong damping carries the block through its
    first collapse, then a weak one; it stops when the kinetic energy per particle and the
    roundness (boundary radius spread) are below their thresholds, after t_min, or at t_max.
    Results are cached under a key of every parameter that shapes them.

    Returns
    -------
    (Drop, dict) the drop (velocities as reached) and info: time, steps, settled, kinetic,
    roundness, interior_density, radius, cached.
    """
    cfg = validate_config(cfg or default_config())
    eq, dr = cfg["equilibrate"], cfg["drop"]
    use_cache = eq["cache"] if use_cache is None else use_cache
    path = os.path.join(cache_directory(cfg), f"equilibrium-{equilibrium_key(cfg)}.npz")
    if use_cache and os.path.exists(path):
        try:
            drop, info = _load_drop(path)
            info["cached"] = True
            return drop, with_interior_pressures(drop, cfg, info)
        except (OSError, ValueError, KeyError):
            warnings.warn(f"ignoring unreadable equilibrium cache {path}")

    drop = Drop.lattice(dr["nx"], dr["ny"], spacing=dr["spacing"], temperature=dr["temperature"], mass=dr["mass"])
    kw = dict(integrator_kwargs(dict(cfg, model=equilibration_model(cfg))), kgc=eq["kgc"], thermostat=dr["temperature"],
              damping=eq["damping_strong"])
    integ = Integrator(drop, **kw)
    dt = integ.dt
    bar = _progress(eq["t_max"], "equilibrate", progress)
    wall0 = _time.perf_counter()
    settled = False
    n = len(drop)
    try:
        def advance(t_target):
            steps = int(round((t_target - integ.time) / dt))
            while steps > 0:
                if stop is not None and stop():
                    raise Interrupted(f"stopped during equilibration at t = {integ.time:.1f} "
                                      "(equilibration is not checkpointed; it starts again next time)")
                chunk = min(steps, 200)
                t0 = integ.time
                integ.run(chunk)
                steps -= chunk
                if bar is not None:
                    _tick(bar, integ.time - t0)
                    bar.set_postfix_str(f"{n * integ.step_count / (_time.perf_counter() - wall0):.3g} particle-steps/s")

        advance(min(eq["t_strong"], eq["t_max"]))
        integ.damping = eq["damping_weak"]
        while integ.time < eq["t_max"] - 0.5 * dt:
            advance(min(integ.time + eq["check_every"], eq["t_max"]))
            ke = integ.energy()["kinetic"] / n
            rnd = analysis.roundness(drop.positions)
            if integ.time >= eq["t_min"] and ke < eq["kinetic_per_particle"] and rnd < eq["roundness"]:
                settled = True
                break
    finally:
        if bar is not None:
            bar.close()
    if not settled:
        warnings.warn(f"equilibration reached t_max = {eq['t_max']} before settling "
                      f"(kinetic energy per particle {integ.energy()['kinetic'] / n:.3g}, roundness "
                      f"{analysis.roundness(drop.positions):.3g})")
    rho_in, R = interior_density_and_radius(drop, cfg["experiment"]["interior_radius"])
    info = dict(time=integ.time, steps=integ.step_count, settled=settled, kinetic=integ.energy()["kinetic"],
                roundness=analysis.roundness(drop.positions), interior_density=rho_in, radius=R,
                **interior_pressures(drop, cfg, R),
                wall_seconds=_time.perf_counter() - wall0, cached=False)
    if use_cache:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        _save_drop(path, drop, info)
    return drop, info


def interior_density_and_radius(drop, fraction=0.5, iterations=3):
    """Mean density within fraction * R of the centre, with R the equivalent radius of that density."""
    rho = float(np.nanmean(drop.density))
    M = float(drop.mass.sum())
    for _ in range(iterations):
        R = analysis.equivalent_radius(M, rho)
        mask = analysis.interior_mask(drop.positions, fraction * R)
        if mask.sum() == 0:
            break
        rho = float(drop.density[mask].mean())
    return rho, analysis.equivalent_radius(M, rho)


def interior_pressures(drop, cfg, radius) -> dict:
    """Pressures of an equilibrium drop at rest, within experiment.interior_radius * radius of its centre:

    - interior_pressure: the mechanical (virial) pressure, analysis.virial_pressure, with the force
      law that equilibrated the drop (equilibration_model, equilibrate.kgc);
    - interior_pressure_eos: the full vdW EOS p = rho k T / (1 - b rho) - a rho^2 at the SPH density,
      for comparison: it misses the discrete sums the particles feel, and its error is as large as
      the Laplace jump sigma / R.
    """
    cfg = validate_config(cfg)
    drop = drop.copy()
    integ = Integrator(drop, **dict(integrator_kwargs(dict(cfg, model=equilibration_model(cfg))),
                                    kgc=cfg["equilibrate"]["kgc"]))
    inside = analysis.interior_mask(drop.positions, cfg["experiment"]["interior_radius"] * radius)
    p_vir = analysis.virial_pressure(drop.positions, drop.velocities, drop.mass, drop.density, integ.pair_virial(), inside)
    return {"interior_pressure": p_vir, "interior_pressure_eos": float(np.mean(integ.pressure()[inside]))}


def with_interior_pressures(drop, cfg, info) -> dict:
    """``info`` with interior_pressures(drop, ...) filled in where it was made before the virial
    pressure existed (no interior_pressure_eos; its interior_pressure is then the EOS one)."""
    if "interior_pressure_eos" in info:
        return info
    return dict(info, **interior_pressures(drop, cfg, info["radius"]))


def sample(integ, drop, interior_radius) -> dict:
    """One time-series sample (the names of vdwdrop.io.TIMESERIES). Mass-weighted sums as matrix
    products: a sample costs a fraction of a step (scripts/run_overhead.py)."""
    x, u, m = drop.positions, drop.velocities, drop.mass
    M = m.sum()
    c = m @ x / M
    e = integ.energy()
    p = m @ u
    d = x - c
    inside = np.einsum("ij,ij->i", d, d) < interior_radius * interior_radius
    inertia = (d.T * m) @ d / M  # I_kl = sum m d_k d_l / sum m, as analysis.second_moments
    return {
        "time": integ.time, "step": integ.step_count,
        "aspect_ratio_fixed": analysis.aspect_ratio_from_moments(inertia, "fixed"),
        "aspect_ratio_principal": analysis.aspect_ratio_from_moments(inertia, "principal"),
        "com_x": c[0], "com_y": c[1],
        "kinetic": e["kinetic"], "thermal": e["thermal"], "cohesive": e["cohesive"], "total_energy": e["total"],
        "temperature": float(m @ drop.temperature / M),
        "interior_density": float(drop.density[inside].mean()) if inside.any() else math.nan,
        "momentum_x": p[0], "momentum_y": p[1],
        "angular_momentum": float(m @ (d[:, 0] * u[:, 1] - d[:, 1] * u[:, 0])),
    }


@dataclass
class OscillationResult:
    timeseries: dict = field(default_factory=dict)
    frame_times: list = field(default_factory=list)
    frames: list = field(default_factory=list)  # dicts of arrays, kept when no writer is given
    wall_seconds: float = 0.0
    particle_steps_per_second: float = 0.0
    integrator: object = None
    completed: bool = False


def _free_run_integrator(drop, cfg):
    """The free run's Integrator; a summed density that the shear took past 1/b says why."""
    try:
        return Integrator(drop, **integrator_kwargs(cfg))
    except ValueError as err:
        density = cfg["model"]["density"]
        if density == "continuity" or not str(err).startswith("density: particle"):
            raise
        raise ValueError(
            f"{err}. model.density = {density!r} sums the density from the positions, and the kernel sums of "
            f"the sheared drop (experiment.aspect_ratio = {cfg['experiment']['aspect_ratio']:g}) rise though "
            "its area does not; at strong shears they pass 1/beta at any spacing (docs/validation.md, \"Why "
            "the free run does not sum its density\"). model.density = \"continuity\" (the default) carries "
            "such a shear") from None


def oscillate(drop, cfg=None, *, writer=None, progress=False, keep_frames=None, stop=None,
              checkpoint_path=None, resume=None):
    """Free oscillation (no thermostat, no damping) of ``drop`` for cfg['experiment']['t_end'].

    Samples the time series every ``sample_every`` steps and particle frames every ``frame_every``
    time units (and at the start and end). With ``writer`` (a vdwdrop.io.RunWriter) both are
    appended to the run file as they come; ``keep_frames`` keeps them in memory as well (default:
    when there is no writer). ``stop`` is an optional callable checked between chunks; when it
    returns True the run ends early (the data so far are kept, and a checkpoint written).

    With ``checkpoint_path``, a checkpoint is written every ``output.checkpoint_every`` time units
    and ``output.checkpoint_wall`` wall seconds, and when the run stops early. ``resume`` (a dict
    from vdwdrop.checkpoint.load_checkpoint) continues that run bitwise; ``drop`` is then ignored.
    """
    from .checkpoint import restore_integrator, save_checkpoint
    from .config import to_toml

    cfg = validate_config(cfg or default_config())
    ex, out = cfg["experiment"], cfg["output"]
    keep_frames = writer is None if keep_frames is None else keep_frames
    if resume is not None:
        drop, integ = restore_integrator(resume, lambda d: Integrator(d, **integrator_kwargs(cfg)))
        r_in = float(resume["state"]["interior_radius"])
    else:
        integ = _free_run_integrator(drop, cfg)
        rho_in, R = interior_density_and_radius(drop, ex["interior_radius"])
        r_in = ex["interior_radius"] * R
    n = len(drop)
    dt = integ.dt
    total_steps = int(round(ex["t_end"] / dt))
    every = ex["sample_every"]
    frame_steps = int(round(ex["frame_every"] / dt)) if ex["frame_every"] > 0 else total_steps
    frame_steps = max(frame_steps, 1)
    ck_steps = int(round(out["checkpoint_every"] / dt)) if out["checkpoint_every"] > 0 else 0
    result = OscillationResult(integrator=integ)
    buffer = {k: [] for k in TIMESERIES}
    series = {k: [] for k in TIMESERIES}
    written = {"samples": 0, "frames": 0}
    toml_text = to_toml(cfg)

    def flush():
        if writer is not None and buffer["time"]:
            writer.append_samples(buffer)
        written["samples"] += len(buffer["time"])
        for k in TIMESERIES:
            series[k].extend(buffer[k])
            buffer[k].clear()

    def record_sample():
        s = sample(integ, drop, r_in)
        for k in TIMESERIES:
            buffer[k].append(s[k])

    def record_frame():
        result.frame_times.append(integ.time)
        if writer is not None:
            writer.append_frame(integ.time, drop)
        written["frames"] += 1
        if keep_frames:
            result.frames.append({k: np.array(getattr(drop, k)) for k in ("positions", "velocities", "density", "temperature")})

    def checkpoint():
        if checkpoint_path is None:
            return
        flush()
        save_checkpoint(checkpoint_path, integ, drop, cfg, toml_text,
                        {"interior_radius": r_in, "n_samples": written["samples"], "n_frames": written["frames"],
                         "phase": "oscillate"})

    if writer is not None:
        writer.begin_appending()
    bar = _progress(ex["t_end"], "oscillate", progress)
    if bar is not None and resume is not None:
        bar.update(min(integ.time, ex["t_end"]))
    wall0 = _time.perf_counter()
    steps0 = integ.step_count
    if resume is None:
        record_sample()
        record_frame()
    else:
        written["samples"] = int(resume["state"]["n_samples"])
        written["frames"] = int(resume["state"]["n_frames"])
    last_flush = last_ck = _time.perf_counter()
    try:
        while integ.step_count < total_steps:
            s0 = integ.step_count
            bounds = [every - s0 % every, frame_steps - s0 % frame_steps, total_steps - s0]
            if ck_steps:
                bounds.append(ck_steps - s0 % ck_steps)
            t0 = integ.time
            integ.run(min(bounds))
            s1 = integ.step_count
            if s1 % every == 0 or s1 == total_steps:
                record_sample()
            if s1 % frame_steps == 0 or s1 == total_steps:
                record_frame()
            now = _time.perf_counter()
            if (ck_steps and s1 % ck_steps == 0 and s1 < total_steps) or now - last_ck > out["checkpoint_wall"]:
                checkpoint()
                last_ck = now
            elif now - last_flush > 5.0:
                flush()
                last_flush = now
            if bar is not None:
                _tick(bar, integ.time - t0)
                rate = n * (integ.step_count - steps0) / max(_time.perf_counter() - wall0, 1e-9)
                bar.set_postfix_str(f"{rate:.3g} particle-steps/s")
            if stop is not None and stop():
                checkpoint()
                break
    finally:
        flush()
        if bar is not None:
            bar.close()
        result.wall_seconds = _time.perf_counter() - wall0
        result.particle_steps_per_second = n * (integ.step_count - steps0) / max(result.wall_seconds, 1e-9)
        result.timeseries = {k: np.asarray(v, dtype=float) for k, v in series.items()}
        result.completed = integ.step_count >= total_steps
    return result
