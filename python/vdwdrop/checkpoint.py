"""Checkpoints: everything needed to continue a free run bitwise, written atomically.

A checkpoint (schema ``vdwdrop-checkpoint/1``, HDF5) holds the particle state, the integrator
state (time, step, the derivatives the leapfrog's next kick uses, the Verlet-list reference
positions, the cohesive samples of multiple time stepping; the Shepard schedule follows from the
step count), the resolved configuration, and the
analysis state of the run (interior radius, samples and frames already in the run file).
"""

from __future__ import annotations

import json
import os

import h5py
import numpy as np

from ._core import Drop, __version__, build_info

SCHEMA = "vdwdrop-checkpoint/1"

__all__ = ["SCHEMA", "save_checkpoint", "load_checkpoint", "restore_integrator", "CheckpointError"]


class CheckpointError(ValueError):
    """A checkpoint that cannot be read."""


def save_checkpoint(path, integ, drop, config: dict, config_toml: str, state: dict):
    """Write ``path`` atomically: a temporary file beside it, flushed and fsynced, then renamed."""
    path = os.fspath(path)
    tmp = path + ".tmp"
    acc, drho, dT = integ.derivatives()
    with h5py.File(tmp, "w") as f:
        f.attrs["schema"] = SCHEMA
        f.attrs["vdwdrop_version"] = __version__
        f.attrs["compiler"] = build_info()["compiler"]
        f.attrs["flags"] = build_info()["flags"]
        f.attrs["config_json"] = json.dumps(config)
        f.attrs["config_toml"] = config_toml
        g = f.create_group("drop")
        for name in ("positions", "velocities", "density", "temperature", "mass"):
            g[name] = np.asarray(getattr(drop, name))
        g = f.create_group("integrator")
        g.attrs["time"] = integ.time
        g.attrs["step"] = integ.step_count
        g["acceleration"], g["density_rate"], g["temperature_rate"] = acc, drho, dT
        g["verlet_reference"] = integ.verlet_reference
        last_step, last, previous_step, previous = integ.cohesive_history
        c = g.create_group("cohesive_history")
        c.attrs["last_step"], c.attrs["previous_step"] = last_step, previous_step
        c["last"], c["previous"] = last, previous
        s = f.create_group("state")
        for k, v in state.items():
            s.attrs[k] = v
    with open(tmp, "rb+") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    dirfd = os.open(os.path.dirname(os.path.abspath(path)), os.O_RDONLY)
    try:
        os.fsync(dirfd)
    finally:
        os.close(dirfd)


def load_checkpoint(path) -> dict:
    path = os.fspath(path)
    try:
        f = h5py.File(path, "r")
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no checkpoint there") from None
    except OSError as err:
        raise CheckpointError(f"{path}: not a readable checkpoint: {err}") from None
    with f:
        if f.attrs.get("schema") != SCHEMA:
            raise CheckpointError(f"{path}: not a vdwdrop checkpoint (schema {f.attrs.get('schema')!r})")
        try:
            return {
                "config": json.loads(f.attrs["config_json"]),
                "config_toml": f.attrs["config_toml"],
                "drop": {k: f["drop"][k][()] for k in f["drop"]},
                "time": float(f["integrator"].attrs["time"]),
                "step": int(f["integrator"].attrs["step"]),
                "derivatives": tuple(f["integrator"][k][()] for k in ("acceleration", "density_rate", "temperature_rate")),
                "verlet_reference": f["integrator/verlet_reference"][()],
                "cohesive_history": _cohesive_history(f["integrator"]),
                "state": {k: (v.item() if hasattr(v, "item") else v) for k, v in f["state"].attrs.items()},
            }
        except KeyError as err:
            raise CheckpointError(f"{path}: incomplete checkpoint: {err}") from None


def _cohesive_history(g):
    """(last_step, last, previous_step, previous), or None in checkpoints written before the option."""
    if "cohesive_history" not in g:
        return None
    c = g["cohesive_history"]
    return (int(c.attrs["last_step"]), c["last"][()], int(c.attrs["previous_step"]), c["previous"][()])


def restore_integrator(ck: dict, integrator_factory):
    """(drop, integrator) with the checkpoint's state; ``integrator_factory(drop)`` makes the Integrator."""
    d = ck["drop"]
    drop = Drop(d["positions"], velocities=d["velocities"], temperature=d["temperature"], mass=d["mass"],
                density=d["density"])
    integ = integrator_factory(drop)
    integ.set_clock(ck["time"], ck["step"])
    integ.verlet_reference = ck["verlet_reference"]
    integ.set_derivatives(*ck["derivatives"])
    if ck.get("cohesive_history") is not None:
        integ.cohesive_history = ck["cohesive_history"]
    return drop, integ
