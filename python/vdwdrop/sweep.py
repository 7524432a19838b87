"""Sweeps: a grid (or list) of runs over any config keys, in local processes or on a Dask cluster.

SWEEP.toml::

    [sweep]
    name = "lambda-re"            # optional; the table is <outdir>/<name>.csv and .h5
    config = "base.toml"          # optional base configuration (relative to the sweep file)
    set = ["experiment.t_end=200"]  # optional overrides of the base

    [grid]                        # every combination of these values ...
    "experiment.aspect_ratio" = [1.5, 2, 3, 4]
    "model.eta" = [1.0, 0.1]

    # ... or an explicit list instead of (or after) the grid:
    # [[runs]]
    # "experiment.aspect_ratio" = 5.0

Each run goes to <outdir>/<run id>/ as `vdwdrop run` writes it. A run that fails is recorded with
its error and does not stop the others; a run whose directory already holds a completed run file is
not run again.
"""

from __future__ import annotations

import contextlib
import csv
import datetime
import itertools
import math
import os
import re
import signal
import sys
import threading
import time
import traceback

import h5py
import numpy as np

from .config import ConfigError, load_config, set_values, tomllib, validate_config

__all__ = ["load_sweep", "expand_runs", "run_one", "run_sweep", "RESULT_KEYS"]

RESULT_KEYS = ["period", "period_err", "damping", "damping_err", "amplitude", "amplitude_err", "reynolds",
               "reynolds_from_frequency", "sigma_from_frequency", "sigma_from_mode", "interior_density", "radius", "energy_drift",
               "temperature_end", "core_temperature_end", "clustering_end"]


def load_sweep(path) -> dict:
    """Parse and check a sweep file: returns {name, base (config dict), runs: [overrides dict]}."""
    try:
        with open(path, "rb") as f:
            spec = tomllib.load(f)
    except OSError as err:
        raise ConfigError(f"cannot read sweep {path}: {err.strerror}") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{path}: not valid TOML: {err}") from None
    unknown = set(spec) - {"sweep", "grid", "runs"}
    if unknown:
        raise ConfigError(f"{path}: unknown table(s) {sorted(unknown)}; allowed: [sweep], [grid], [[runs]]")
    meta = spec.get("sweep", {})
    bad = set(meta) - {"name", "config", "set"}
    if bad:
        raise ConfigError(f"{path}: unknown key(s) in [sweep]: {sorted(bad)}; allowed: name, config, set")
    base_file = meta.get("config")
    if base_file is not None and not os.path.isabs(base_file):
        base_file = os.path.join(os.path.dirname(os.path.abspath(path)), base_file)
    base = load_config(base_file, meta.get("set", []))
    runs = expand_runs(spec.get("grid", {}), spec.get("runs", []))
    if not runs:
        raise ConfigError(f"{path}: no runs: give a [grid] or [[runs]]")
    for r in runs:  # every run must be a valid configuration before anything starts
        make_config(base, r)
    return {"name": meta.get("name", os.path.splitext(os.path.basename(path))[0]), "base": base, "runs": runs}


def expand_runs(grid: dict, runs: list) -> list:
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ConfigError(f"[grid] '{key}' must be a non-empty list of values")
    keys = list(grid)
    out = [dict(zip(keys, combo)) for combo in itertools.product(*(grid[k] for k in keys))] if keys else []
    out += [dict(r) for r in runs]
    return out


def make_config(base: dict, overrides: dict) -> dict:
    return validate_config(set_values(base, overrides))


def run_id(overrides: dict) -> str:
    parts = [f"{k.split('.')[-1]}={v}" for k, v in overrides.items()]
    return re.sub(r"[^A-Za-z0-9=._,-]", "_", ",".join(parts)) or "base"


def _completed(h5) -> bool:
    try:
        with h5py.File(h5, "r") as f:
            return f.attrs.get("status") == "completed"
    except (OSError, RuntimeError):
        return False


def run_one(base: dict, overrides: dict, outdir: str, threads: int = 1) -> dict:
    """One run of a sweep (in a worker process); never raises: failures come back as a status."""
    from .io import RunFile
    from .runner import run_experiment

    rid = run_id(overrides)
    rdir = os.path.join(outdir, rid)
    row = {"run": rid, **overrides, "status": "", "error": "", "wall_seconds": math.nan}
    cfg = make_config(base, overrides)
    h5 = os.path.join(rdir, f"{cfg['output']['name']}.h5")
    t0 = time.perf_counter()
    try:
        if _completed(h5):
            row["status"] = "done (skipped)"
            run = RunFile(h5)
            analysis = run.analysis
            row["wall_seconds"] = _recorded_wall(run)
        else:
            if threads > 0:
                cfg["output"]["threads"] = threads
            out = run_experiment(cfg, rdir, progress=False, log=lambda *a: None)
            row["status"] = out["status"]
            analysis = out["analysis"]
        for k in RESULT_KEYS:
            v = analysis.get(k, math.nan)
            row[k] = float(v) if isinstance(v, (int, float, np.floating)) else math.nan
    except Exception as err:  # noqa: BLE001 - a failed run is a result
        row["status"] = "failed"
        row["error"] = f"{type(err).__name__}: {err}"
        with open(os.path.join(os.makedirs(rdir, exist_ok=True) or rdir, "error.txt"), "w") as f:
            f.write(traceback.format_exc())
    if row["status"] != "done (skipped)":
        row["wall_seconds"] = time.perf_counter() - t0
    for k in RESULT_KEYS:
        row.setdefault(k, math.nan)
    return row


def _recorded_wall(run) -> float:
    """Wall seconds of a finished run from its started/finished attributes (NaN if absent)."""
    try:
        t0, t1 = (datetime.datetime.fromisoformat(run.attrs[k]) for k in ("started", "finished"))
        return (t1 - t0).total_seconds()
    except (KeyError, ValueError, TypeError):
        return math.nan


def _write_table(rows, keys, outdir, name):
    cols = ["run", *keys, *RESULT_KEYS, "wall_seconds", "status", "error"]
    csv_path = os.path.join(outdir, f"{name}.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({c: r.get(c, "") for c in cols})
    h5_path = os.path.join(outdir, f"{name}.h5")
    with h5py.File(h5_path, "w") as f:
        f.attrs["schema"] = "vdwdrop-sweep/1"
        for c in cols:
            vals = [r.get(c, "") for r in rows]
            if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
                f[c] = np.asarray(vals, dtype=float)
            else:
                f[c] = np.asarray([str(v) for v in vals], dtype=h5py.string_dtype())
    return csv_path, h5_path


@contextlib.contextmanager
def _workers_stop_with_the_sweep(pool):
    """While the block runs, SIGTERM to the sweep also stops the pool's worker processes (which would
    otherwise go on as orphans) and exits with 128 + 15. Their run files stay readable (every frame
    is flushed as it is written); a rerun of the sweep redoes the runs that did not complete."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        workers = list((getattr(pool, "_processes", None) or {}).values())
        for proc in workers:
            proc.terminate()
        for proc in workers:
            proc.join(timeout=30)
        sys.stderr.write(f"vdwdrop sweep: stopped by signal {signum}; rerun the sweep to redo the unfinished runs\n")
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_sweep(path, outdir, *, workers=None, scheduler=None, progress=True, log=print) -> dict:
    """Run every run of the sweep file; returns {rows, csv, h5}."""
    spec = load_sweep(path)
    os.makedirs(outdir, exist_ok=True)
    runs = spec["runs"]
    keys = list(dict.fromkeys(k for r in runs for k in r))
    ncpu = os.cpu_count() or 1
    rows: list = [None] * len(runs)

    def done(i, row):
        rows[i] = row
        if progress:
            log(f"[{sum(r is not None for r in rows)}/{len(runs)}] {row['run']}: {row['status']}"
                + (f" ({row['error']})" if row["error"] else "")
                + (f", period {row['period']:.4g}" if np.isfinite(row.get("period", math.nan)) else ""))

    if scheduler:
        from distributed import Client, as_completed

        with Client(scheduler) as client:
            futures = {client.submit(run_one, spec["base"], r, os.path.abspath(outdir), 1, pure=False): i
                       for i, r in enumerate(runs)}
            for fut in as_completed(futures):
                done(futures[fut], fut.result())
    else:
        workers = workers or min(len(runs), ncpu)
        threads = max(1, ncpu // workers)
        if workers == 1:
            for i, r in enumerate(runs):
                done(i, run_one(spec["base"], r, outdir, threads))
        else:
            from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
            import multiprocessing

            ctx = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
                with _workers_stop_with_the_sweep(pool):
                    futures = {pool.submit(run_one, spec["base"], r, outdir, threads): i for i, r in enumerate(runs)}
                    pending = set(futures)
                    while pending:
                        # Wake every second: a signal handler only runs when the main thread does.
                        finished, pending = wait(pending, timeout=1.0, return_when=FIRST_COMPLETED)
                        for fut in finished:
                            done(futures[fut], fut.result())
    csv_path, h5_path = _write_table(rows, keys, outdir, spec["name"])
    return {"rows": rows, "csv": csv_path, "h5": h5_path}
