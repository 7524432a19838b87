"""Run configuration: one table of every key, its type, default, unit, range and meaning.

The same table validates configurations, fills defaults and generates ``docs/config.md``, so the
documentation cannot drift from the code. The [model] defaults are read from the C++ Parameters
(``vdwdrop._core.default_parameters()``), so ``vdwdrop.Integrator(drop)``, ``vdwdrop run`` and
vdwdrop-bench run one scheme. Defaults are the paper's flagship case (hyperbolic kernel,
lambda = 4, eta = 1, 2500 particles, to t = 400) with the density treatment (the continuity density
relaxed in the interface), the work pairing and the paper's kernel gradient correction (on) chosen
by measurement (docs/validation.md).
"""

from __future__ import annotations

import copy
import difflib
import json
import math
import sys
from dataclasses import dataclass
from typing import Any, Callable, Optional

from ._core import default_parameters

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["Option", "OPTIONS", "ConfigError", "default_config", "load_config", "apply_overrides", "set_values",
           "validate_config", "to_toml", "config_markdown", "integrator_kwargs"]


class ConfigError(ValueError):
    """A configuration key or value that is not allowed; the message names the key."""


@dataclass(frozen=True)
class Option:
    key: str  # "section.name"
    type: type
    default: Any
    unit: str
    doc: str
    allowed: str = ""  # human description of the range
    check: Optional[Callable[[Any], bool]] = None
    choices: tuple = ()
    nullable: bool = False


def _pos(v):
    return v > 0 and math.isfinite(v)


def _nonneg(v):
    return v >= 0 and math.isfinite(v)


def _frac(v):
    return 0 <= v <= 1


# The model's defaults are the C++ Parameters' own, so the configuration, vdwdrop.Integrator and
# vdwdrop-bench run one scheme.
_MODEL = default_parameters()

OPTIONS: list[Option] = [
    # model: every parameter of the SPH scheme (physics.md sections 1-6)
    Option("model.kernel", str, _MODEL["kernel"], "-", "Smoothing kernel for both h and H.", choices=("hyperbolic", "cubic", "wendland_c2")),
    Option("model.h", float, _MODEL["h"], "length", "Short smoothing length (support 2h); the paper's 1.8 d0.", "> 0", _pos),
    Option("model.H", float, _MODEL["H"], "length", "Long (cohesive) smoothing length (support 2H); the paper's 2h.", ">= h", _pos),
    Option("model.alpha", float, _MODEL["alpha"], "energy length^2 / mass^2", "vdW attraction a.", ">= 0", _nonneg),
    Option("model.beta", float, _MODEL["beta"], "length^2 / mass", "vdW excluded volume b; densities stay below 1/b.", "> 0", _pos),
    Option("model.k", float, _MODEL["k"], "energy / (mass temperature)", "Boltzmann constant per unit mass.", "> 0", _pos),
    Option("model.xi", float, _MODEL["xi"], "-", "Degrees of freedom; eps = (xi k / 2) T.", "> 0", _pos),
    Option("model.kappa", float, _MODEL["kappa"], "reduced", "Heat conductivity.", ">= 0", _nonneg),
    Option("model.eta", float, _MODEL["eta"], "reduced", "Shear viscosity (1: the paper's 'Re ~ 6'; 0.1: 'Re ~ 60').", ">= 0", _nonneg),
    Option("model.zeta", float, _MODEL["zeta"], "reduced", "Bulk viscosity.", ">= 0", _nonneg),
    Option("model.kgc", bool, _MODEL["kgc"], "-", "Kernel gradient correction on the short-range terms (the paper's scheme, on by default with model.interface_relaxation: it removes the short-range sums' shear rigidity, so small oscillations follow the exact normal mode; without the relaxation a motion grows in its free run that warms a resting drop; false with model.interface_relaxation = 0: the plain scheme, whose small-amplitude damping is 30-63 % above the exact normal mode's at the default resolution; docs/validation.md)."),
    Option("model.kgc_cohesive", bool, _MODEL["kgc_cohesive"], "-", "Kernel gradient correction on the cohesive force too (L from the long kernel, same blend; its extra work goes into the thermal energy, so energy stays conserved; needs cohesive_every = 1; it applies while the lattice condenses too). A diagnostic: it removes the cohesive sum's shear rigidity but rescales the attraction at the free surface, and sigma falls to 1.28 (measured with kgc_form = mean; docs/validation.md)."),
    Option("model.kgc_form", str, _MODEL["kgc_form"], "-", "How KGC's L enters each pair's terms: 'variational' (Bonet & Lok 1999: each particle's own L_i grad_i W_ij, pair force m_j (P_i L_i + P_j L_j) grad_i W_ij, the continuity rate with L_i; no torque where fully corrected) or 'mean' (G_ij = (L_i + L_j)/2 grad_i W_ij in every term; its torque spins a condensing drop up, and at eta = 1 that drop does not settle where the variational one does). Both conserve momentum and energy exactly; kgc_cohesive's term is of the mean form with either (docs/validation.md).", choices=("variational", "mean")),
    Option("model.kgc_none", float, _MODEL["kgc_none"], "-", "KGC blend: no correction where the smaller eigenvalue of A_i is below this. The blend sets sigma at the default h (3.18 to 4.30 on drops of one size for thresholds 0.7-0.9 to 0.25-0.4; docs/validation.md).", "in [0, kgc_full)", _nonneg),
    Option("model.kgc_full", float, _MODEL["kgc_full"], "-", "KGC blend: full correction where the smaller eigenvalue of A_i is above this.", "> kgc_none", _pos),
    Option("model.density", str, _MODEL["density"], "-", "Density treatment: the summation density sum_j m_j W_ij (a function of the positions), that sum normalised by the kernel's volume sum, or the continuity equation (paper eq. 13; remembers its initial field; see docs/physics.md and docs/validation.md).", choices=("summation", "normalised_summation", "continuity")),
    Option("model.work", str, _MODEL["work"], "-", "Pairing of the thermal energy's work term: 'own' (particle i's stress, the first law with the continuity rate) or 'symmetric' (half the pair's work to each). Both conserve energy exactly.", choices=("own", "symmetric")),
    Option("model.shepard_every", int, _MODEL["shepard_every"], "steps", "Shepard density filter period (0 = off; density = continuity only). The paper-style filter: it inflates the free surface (docs/validation.md).", ">= 0", lambda v: v >= 0),
    Option("model.shepard_none", float, _MODEL["shepard_none"], "-", "Shepard blend: no filter where the kernel's volume sum is below this (0 with shepard_full = 0: filter everywhere).", ">= 0", _nonneg),
    Option("model.shepard_full", float, _MODEL["shepard_full"], "-", "Shepard blend: full filter where the kernel's volume sum is above this.", "> shepard_none, or 0", _nonneg),
    Option("model.delta", float, _MODEL["delta"], "-", "delta-SPH density diffusion coefficient (Molteni & Colagrossi; 0 = off; density = continuity only).", ">= 0", _nonneg),
    Option("model.delta_sound_speed", float, _MODEL["delta_sound_speed"], "velocity", "Sound speed c0 of the density diffusion delta h c0.", "> 0", _pos),
    Option("model.interface_relaxation", float, _MODEL["interface_relaxation"], "time", "Interface relaxation time tau of the continuity density (0 = off; a summed density, the positions' own, has none): drho_i/dt gains w_i (rho^T_i - rho_i) / tau, rho^T the normalised summation density of the positions rho^N (capped: model.relaxation_cap), w_i = min(1, |a_coh_i| / model.interface_acceleration) with the cohesive acceleration a_coh, zero in the bulk: the interface's density follows its positions, the bulk's keeps the continuity equation (docs/physics.md section 4). With too little viscosity for the spacing a slower relaxation lets the particles pair up: tau = 1 does at eta = 0.1 and h/d0 = 2.5 and 3.6 and without viscosity at h/d0 = 1.8, where 0.3 holds them over t = 400; at eta = 1 they agree on the paper's runs within 0.6 % in the period and 2.1 % in the damping (docs/validation.md, \"The relaxation time\").", "0 or >= model.dt", _nonneg),
    Option("model.interface_acceleration", float, _MODEL["interface_acceleration"], "length / time^2", "Cohesive acceleration at which the interface relaxation's weight reaches 1 (about 0.001 in a resting drop's bulk, 1-2 at its surface).", "> 0", _pos),
    Option("model.relaxation_cap", bool, _MODEL["relaxation_cap"], "-", "Cap the interface relaxation's target at the densest continuity density within 2h of each particle, itself included: the target is min(rho^N_i, max_j rho_j), and the relaxation makes no new density maximum. A shear keeps every area but raises the kernel sums of the sheared arrangement; uncapped, tau = 0.3 carries the density of the paper's cubic-spline lambda0 = 4 drop to 1/b at its tips by t = 0.18. A drop whose density is its positions' normalised sum is left as it is (docs/physics.md section 4; docs/validation.md, \"The relaxation time\")."),
    Option("model.scheme", str, _MODEL["scheme"], "-", "Time integration scheme.", choices=("leapfrog", "predictor_corrector")),
    Option("model.dt", float, _MODEL["dt"], "time", "Time step.", "> 0, below the stability limits", _pos),
    Option("model.force_dt", bool, False, "-", "Run even when dt exceeds the stability limits of physics.md section 6 at the liquid density of drop.temperature (otherwise refused)."),
    Option("model.heat_regulariser", float, _MODEL["heat_regulariser"], "-", "eps in the heat-conduction denominator r^2 + eps h^2.", "> 0", _pos),
    Option("model.skin", float, _MODEL["skin"], "length", "Skin of the long Verlet list, for speed (it changes results at round-off only; the short list's is min(0.2, skin)).", ">= 0", _nonneg),
    Option("model.cohesive_every", int, _MODEL["cohesive_every"], "steps", "Multiple time stepping: sum the cohesive force every this many steps, extrapolated linearly between (1 = every step, the exact scheme; leapfrog only). At lambda0 = 4 it keeps the period and damping within round-off for k up to 20, but the energy drifts 6-270 times faster than with the exact force (docs/validation.md).", ">= 1", lambda v: v >= 1),
    # drop: the initial lattice
    Option("drop.nx", int, 50, "particles", "Lattice columns.", ">= 2", lambda v: v >= 2),
    Option("drop.ny", int, 50, "particles", "Lattice rows.", ">= 2", lambda v: v >= 2),
    Option("drop.spacing", float, 0.75, "length", "Lattice spacing d0.", "> 0", _pos),
    Option("drop.temperature", float, 0.2, "temperature", "Initial and equilibration temperature T0.", "> 0", _pos),
    Option("drop.mass", float, 1.0, "mass", "Particle mass.", "> 0", _pos),
    # equilibrate: lattice -> quasi-equilibrium circular drop (physics.md section 7.1)
    Option("equilibrate.damping_strong", float, 1.0, "1/time", "Velocity damping rate through the first collapse.", ">= 0", _nonneg),
    Option("equilibrate.t_strong", float, 10.0, "time", "Duration of the strong damping.", ">= 0", _nonneg),
    Option("equilibrate.damping_weak", float, 0.1, "1/time", "Velocity damping rate afterwards.", ">= 0", _nonneg),
    Option("equilibrate.density", str, "normalised_summation", "-", "Density treatment while the lattice condenses. The normalised summation density is a function of the positions, so the equilibrium drop and its surface tension do not depend on the lattice's initial density field; the free run continues from its density with model.density (docs/validation.md).", choices=("normalised_summation", "summation", "continuity")),
    Option("equilibrate.kgc", bool, _MODEL["kgc"], "-", "KGC while the lattice condenses (on by default, as model.kgc). Set it with model.kgc: the drop then settles in equilibrium with the force law of its free run (docs/validation.md)."),
    Option("equilibrate.dt", float, 0.0, "time", "Time step of the equilibration (0 = model.dt): a time-step study can start every run from one equilibrium drop.", ">= 0, below the stability limits", _nonneg),
    Option("equilibrate.shepard_every", int, -1, "steps", "Shepard filter period of the equilibration in steps (-1 = model.shepard_every where equilibrate.density is continuity, off otherwise; 0 = off): with equilibrate.dt, set it to keep the filter's interval in time, on which the drop depends (docs/validation.md).", ">= -1", lambda v: v >= -1),
    Option("equilibrate.cohesive_every", int, 0, "steps", "Multiple time stepping of the equilibration (0 = model.cohesive_every, 1 = exact). With equilibrate.dt = 0.005, a fast configuration starts from the drop the defaults make.", ">= 0", lambda v: v >= 0),
    Option("equilibrate.t_min", float, 50.0, "time", "Earliest time the settled test may stop equilibration.", ">= 0", _nonneg),
    Option("equilibrate.t_max", float, 300.0, "time", "Equilibration stops here even if not settled (with a warning).", "> 0", _pos),
    Option("equilibrate.check_every", float, 10.0, "time", "Interval between settled tests.", "> 0", _pos),
    Option("equilibrate.kinetic_per_particle", float, 2e-5, "energy", "Settled when kinetic energy per particle is below this ...", "> 0", _pos),
    Option("equilibrate.roundness", float, 0.005, "-", "... and the boundary radius varies by less than this fraction.", "> 0", _pos),
    Option("equilibrate.cache", bool, True, "-", "Reuse an equilibrium drop cached for the same parameters."),
    Option("equilibrate.cache_dir", str, "", "-", "Cache directory ('' = $VDWDROP_CACHE or ~/.cache/vdwdrop)."),
    # experiment: shear and free oscillation (physics.md sections 7.2-7.4)
    Option("experiment.aspect_ratio", float, 4.0, "-", "Initial aspect ratio lambda = a/b = (1 + e)^2 of the pure shear.", "> 0", _pos),
    Option("experiment.t_end", float, 400.0, "time", "Duration of the free oscillation.", "> 0", _pos),
    Option("experiment.sample_every", int, 20, "steps", "Time-series sampling interval.", ">= 1", lambda v: v >= 1),
    Option("experiment.frame_every", float, 5.0, "time", "Particle-frame interval (0 = first and last only).", ">= 0", _nonneg),
    Option("experiment.shape_times", list, [0.0, 15.0, 50.0, 80.0, 120.0, 200.0, 300.0, 400.0], "time", "Times of the drop-shape plot (as the paper's Fig. 3)."),
    Option("experiment.interior_radius", float, 0.5, "-", "Interior = particles within this fraction of the equivalent radius of the centre.", "in (0, 1]", lambda v: 0 < v <= 1),
    # output
    Option("output.name", str, "run", "-", "Base name of the HDF5, XDMF and plot files."),
    Option("output.plots", bool, True, "-", "Write the PNG plots after the run."),
    Option("output.xdmf", bool, True, "-", "Write an XDMF file so ParaView opens the frames."),
    Option("output.checkpoint_every", float, 20.0, "time", "Checkpoint interval in simulated time (0 = off).", ">= 0", _nonneg),
    Option("output.checkpoint_wall", float, 600.0, "s", "Also checkpoint after this much wall time.", "> 0", _pos),
    Option("output.threads", int, 0, "-", "OpenMP threads (0 = the default).", ">= 0", lambda v: v >= 0),
]

_BY_KEY = {o.key: o for o in OPTIONS}


def default_config() -> dict:
    """Nested dict of every section and key with its default."""
    cfg: dict = {}
    for o in OPTIONS:
        sec, name = o.key.split(".")
        cfg.setdefault(sec, {})[name] = copy.deepcopy(o.default)
    return cfg


def _suggest(key: str) -> str:
    close = difflib.get_close_matches(key, list(_BY_KEY), n=1, cutoff=0.5)
    if not close:
        name = key.split(".")[-1]
        close = [k for k in _BY_KEY if k.split(".")[-1] == name][:1]
    return f"; did you mean '{close[0]}'?" if close else ""


def _coerce(o: Option, value):
    if o.type is bool:
        if isinstance(value, bool):
            return value
        raise ConfigError(f"'{o.key}' must be true or false, got {value!r}")
    if o.type is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise ConfigError(f"'{o.key}' must be an integer, got {value!r}")
        return value
    if o.type is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"'{o.key}' must be a number, got {value!r}")
        return float(value)
    if o.type is list:
        if not isinstance(value, list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise ConfigError(f"'{o.key}' must be a list of numbers, got {value!r}")
        return [float(v) for v in value]
    if not isinstance(value, str):
        raise ConfigError(f"'{o.key}' must be a string, got {value!r}")
    return value


def validate_config(cfg: dict) -> dict:
    """Check every key and value; returns a new, complete, coerced config. Raises ConfigError."""
    out = default_config()
    if not isinstance(cfg, dict):
        raise ConfigError("a configuration must be a table of sections")
    for sec, table in cfg.items():
        if not isinstance(table, dict):
            raise ConfigError(f"unknown key '{sec}'{_suggest(sec)}" if sec not in out else f"'{sec}' must be a table")
        for name, value in table.items():
            key = f"{sec}.{name}"
            o = _BY_KEY.get(key)
            if o is None:
                raise ConfigError(f"unknown key '{key}'{_suggest(key)}")
            v = _coerce(o, value)
            if o.choices and v not in o.choices:
                raise ConfigError(f"'{key}' = {v!r} is not allowed; choose one of {', '.join(map(repr, o.choices))}")
            if o.check is not None and not o.check(v):
                raise ConfigError(f"'{key}' = {v!r} is not allowed; it must be {o.allowed}")
            out[sec][name] = v
    m = out["model"]
    if m["H"] < m["h"]:
        raise ConfigError(f"'model.H' = {m['H']} is not allowed; it must be >= model.h = {m['h']}")
    if not m["kgc_none"] < m["kgc_full"]:
        raise ConfigError("'model.kgc_none' must be smaller than 'model.kgc_full'")
    eq_shepard = out["equilibrate"]["shepard_every"]
    for phase, density, checks in (
            ("model.density", m["density"], (("model.shepard_every", m["shepard_every"]), ("model.delta", m["delta"]))),
            ("equilibrate.density", out["equilibrate"]["density"],
             (("equilibrate.shepard_every", eq_shepard),))):
        if density == "continuity":
            continue
        for key, v in checks:
            if v > 0:
                raise ConfigError(f"'{key}' = {v} is not allowed with {phase} = {density!r}; the Shepard filter "
                                  f"and density diffusion correct an evolved density (set {phase} = 'continuity')")
    eq_dt = out["equilibrate"]["dt"] if out["equilibrate"]["density"] == "continuity" else 0.0
    if 0 < m["interface_relaxation"] < max(m["dt"], eq_dt):
        raise ConfigError(f"'model.interface_relaxation' = {m['interface_relaxation']} is not allowed; it must be 0 (off) "
                          f"or a relaxation time >= model.dt = {m['dt']} (and >= equilibrate.dt with a continuity "
                          f"equilibration)")
    if not (m["shepard_full"] > m["shepard_none"] or m["shepard_full"] == m["shepard_none"] == 0):
        raise ConfigError("'model.shepard_full' must be larger than 'model.shepard_none', or both 0")
    for key, k in (("model.cohesive_every", m["cohesive_every"]),
                   ("equilibrate.cohesive_every", out["equilibrate"]["cohesive_every"])):
        if k > 1 and m["kgc_cohesive"]:
            raise ConfigError(f"'{key}' = {k} is not allowed with model.kgc_cohesive = true; "
                              "the corrected cohesive force is summed every step")
        if k > 1 and m["scheme"] != "leapfrog":
            raise ConfigError(f"'{key}' = {k} is not allowed with model.scheme = {m['scheme']!r}; "
                              "multiple time stepping needs the leapfrog")
    b = m["beta"]
    d = out["drop"]
    if d["mass"] / d["spacing"] ** 2 >= 1.0 / b:
        raise ConfigError(f"'drop.spacing' = {d['spacing']} packs the lattice at density mass/spacing^2 >= 1/beta = {1 / b}")
    if not m["force_dt"]:
        from . import theory

        T0 = d["temperature"]
        Tc, rho_c, _ = theory.critical_point(m["alpha"], m["beta"], m["k"])
        try:
            rho_ref = theory.coexistence(T0, m["alpha"], m["beta"], m["k"])[0] if T0 < 0.98 * Tc else rho_c
        except RuntimeError:
            rho_ref = 0.99 / m["beta"]
        lim = theory.stability_limits(rho_ref, T0, m["h"], m["alpha"], m["beta"], m["k"], m["xi"], m["kappa"], m["eta"])
        for key, dt in (("model.dt", m["dt"]), ("equilibrate.dt", out["equilibrate"]["dt"])):
            if dt > lim["dt_max"]:
                raise ConfigError(
                    f"'{key}' = {dt} is above the stability limit {lim['dt_max']:.4g} at the liquid density "
                    f"{rho_ref:.4g} and T = {T0} (acoustic {lim['acoustic']:.4g}, viscous {lim['viscous']:.4g}, "
                    f"conduction {lim['conduction']:.4g}); lower it or set model.force_dt = true")
    for t in out["experiment"]["shape_times"]:
        if t < 0:
            raise ConfigError(f"'experiment.shape_times' must hold times >= 0, got {t}")
    return out


def _parse_value(text: str):
    """A --set value in TOML syntax, with bare words taken as strings."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def set_values(cfg: dict, values: dict) -> dict:
    """A copy of ``cfg`` with ``{"model.eta": 0.1, ...}`` set (values as TOML would give them)."""
    cfg = copy.deepcopy(cfg)
    for key, value in values.items():
        if key not in _BY_KEY:
            raise ConfigError(f"unknown key '{key}'{_suggest(key)}")
        sec, name = key.split(".")
        cfg.setdefault(sec, {})[name] = copy.deepcopy(value)
    return cfg


def apply_overrides(cfg: dict, overrides: list[str]) -> dict:
    """Apply ``key=value`` overrides (``model.eta=0.1``, ``experiment.shape_times=[0, 10]``)."""
    values = {}
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set needs key=value, got {item!r}")
        key, text = item.split("=", 1)
        values[key.strip()] = _parse_value(text.strip())
    return set_values(cfg, values)


def load_config(path=None, overrides=()) -> dict:
    """Defaults, then the TOML file at ``path`` (if any), then the overrides; validated."""
    cfg: dict = {}
    if path is not None:
        try:
            with open(path, "rb") as f:
                cfg = tomllib.load(f)
        except tomllib.TOMLDecodeError as err:
            raise ConfigError(f"{path}: not valid TOML: {err}") from None
        except OSError as err:
            raise ConfigError(f"cannot read config {path}: {err.strerror}") from None
    return validate_config(apply_overrides(cfg, list(overrides)))


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def to_toml(cfg: dict) -> str:
    """The config as TOML text (round-trips through load_config)."""
    lines = []
    for sec, table in cfg.items():
        lines.append(f"[{sec}]")
        for name, v in table.items():
            lines.append(f"{name} = {_toml_value(v)}")
        lines.append("")
    return "\n".join(lines)


def config_markdown() -> str:
    """docs/config.md, generated from OPTIONS."""
    out = ["# Configuration reference", "",
           "Generated from `vdwdrop.config.OPTIONS` by `vdwdrop config --markdown`; the same table validates",
           "every run. A TOML file holds any subset of these keys by section; `--set key=value` overrides one.",
           "Units are reduced (m = 1, k = 1, d0 = 0.75).", ""]
    section = None
    for o in OPTIONS:
        sec = o.key.split(".")[0]
        if sec != section:
            section = sec
            out += [f"## [{sec}]", "", "| key | default | unit | allowed | meaning |", "|---|---|---|---|---|"]
        allowed = o.allowed or (", ".join(o.choices) if o.choices else ("true/false" if o.type is bool else "any"))
        out.append(f"| `{o.key}` | `{_toml_value(o.default)}` | {o.unit} | {allowed} | {o.doc} |")
        nxt = OPTIONS.index(o) + 1
        if nxt == len(OPTIONS) or OPTIONS[nxt].key.split(".")[0] != sec:
            out.append("")
    return "\n".join(out)


def integrator_kwargs(cfg: dict) -> dict:
    """Keyword arguments of vdwdrop.Integrator from the [model] section."""
    return {k: v for k, v in cfg["model"].items() if k != "force_dt"}
