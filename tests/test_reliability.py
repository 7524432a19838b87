"""Checkpoint and restart, signals, SIGKILL, bad input, evaporation, full disk."""

import json
import os
import resource
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

import vdwdrop
from vdwdrop import cli, config, io
from vdwdrop.runner import run_experiment

SMALL = ["drop.nx=14", "drop.ny=14", "equilibrate.t_min=5", "equilibrate.t_max=10", "experiment.t_end=12",
         "experiment.frame_every=2", "output.checkpoint_every=1", "output.plots=false"]


def small_cfg(cache, extra=()):
    return config.load_config(None, SMALL + [f"equilibrate.cache_dir='{cache}'"] + list(extra))


def read_all(h5):
    run = io.RunFile(h5)
    return run.timeseries, run.frames


# cohesive_every = 7 does not divide the sampling interval (20 steps): checkpoints fall inside the
# multiple time stepping's blocks, whose cohesive samples the checkpoint must carry.
@pytest.mark.parametrize("extra", [[], ["model.cohesive_every=7"]])
def test_stopped_and_resumed_run_is_bitwise_the_uninterrupted_one(tmp_path, extra):
    cache = tmp_path / "cache"
    full = run_experiment(small_cfg(cache, extra), tmp_path / "full", progress=False, log=lambda *a: None)
    assert full["status"] == "completed" and not (tmp_path / "full" / "checkpoint.h5").exists()
    calls = []

    def stop_after_a_while():
        calls.append(1)
        return len(calls) > 57  # in the middle of the free run (a call per sample), between checkpoints

    part = run_experiment(small_cfg(cache, extra), tmp_path / "part", progress=False, log=lambda *a: None,
                          stop=stop_after_a_while)
    assert part["status"] == "interrupted"
    with h5py.File(part["h5"], "r") as f:
        assert f.attrs["status"] == "interrupted"
        n_part = f["timeseries/time"].shape[0]
    done = run_experiment(None, tmp_path / "part", progress=False, log=lambda *a: None, resume=True)
    assert done["status"] == "completed"
    ts_a, fr_a = read_all(full["h5"])
    ts_b, fr_b = read_all(done["h5"])
    assert 0 < n_part < len(ts_a["time"])
    for k in io.TIMESERIES:
        assert np.array_equal(ts_a[k], ts_b[k]), k
    for k in fr_a:
        assert np.array_equal(fr_a[k], fr_b[k]), k


def _cli_args(out, cache, t_end=60):
    args = [sys.executable, "-m", "vdwdrop", "run", "-q", "-o", str(out)]
    for s in SMALL[:-3] + [f"experiment.t_end={t_end}", "experiment.frame_every=1", "output.checkpoint_every=1",
                           "output.plots=false", f"equilibrate.cache_dir='{cache}'"]:
        args += ["--set", s]
    return args


def _wait_for(path, proc, timeout=120):
    t0 = time.time()
    while not os.path.exists(path):
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < timeout, f"{path} did not appear"
        time.sleep(0.2)


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_ends_the_run_cleanly_with_a_checkpoint(tmp_path, sig, code):
    out = tmp_path / "out"
    proc = subprocess.Popen(_cli_args(out, tmp_path / "cache"), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(out / "checkpoint.h5", proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert f"resume with: vdwdrop run --resume {out}" in err
    with h5py.File(out / "run.h5", "r") as f:
        assert f.attrs["status"] == "interrupted" and f["frames/time"].shape[0] >= 1
    assert cli.main(["run", "-q", "--resume", str(out)]) == 0
    with h5py.File(out / "run.h5", "r") as f:
        assert f.attrs["status"] == "completed" and f["timeseries/time"][-1] == pytest.approx(60.0)
    # The resumed run is bitwise the run that was never interrupted (same cached equilibrium drop).
    whole = tmp_path / "whole"
    assert cli.main(_cli_args(whole, tmp_path / "cache")[3:]) == 0
    ts_a, fr_a = read_all(whole / "run.h5")
    ts_b, fr_b = read_all(out / "run.h5")
    for k in io.TIMESERIES:
        assert np.array_equal(ts_a[k], ts_b[k]), k
    for k in fr_a:
        assert np.array_equal(fr_a[k], fr_b[k]), k


def test_sigkill_leaves_a_readable_file_and_a_checkpoint_to_resume(tmp_path):
    out = tmp_path / "out"
    # A free run long enough that the kill comes before it ends (a completed run removes its checkpoint).
    proc = subprocess.Popen(_cli_args(out, tmp_path / "cache", t_end=200), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    _wait_for(out / "checkpoint.h5", proc)
    time.sleep(0.5)
    assert proc.poll() is None
    proc.kill()
    proc.communicate()
    run = io.RunFile(out / "run.h5")  # opens, with every frame flushed before the kill
    assert run.n_frames >= 2
    assert np.all(np.isfinite(run.frames["positions"]))
    # A copy of the killed run's file cut short (still marked open for writing) is salvaged too.
    data = (out / "run.h5").read_bytes()
    (tmp_path / "cut.h5").write_bytes(data[: len(data) // 2])
    with pytest.raises(io.RunFileError, match="Recoverable:"):
        io.RunFile(tmp_path / "cut.h5")
    part = io.RunFile(tmp_path / "cut.h5", partial=True)
    assert np.array_equal(part.equilibrium["positions"], run.equilibrium["positions"])
    ck = vdwdrop.checkpoint.load_checkpoint(out / "checkpoint.h5")
    assert ck["time"] > 0
    assert cli.main(["run", "-q", "--resume", str(out)]) == 0
    run = io.RunFile(out / "run.h5")
    assert run.attrs["status"] == "completed"
    t = run.timeseries["time"]
    assert np.all(np.diff(t) > 0) and t[-1] == pytest.approx(200.0)


def test_numerical_failure_exits_3_naming_step_and_particle(tmp_path, capsys):
    # dt far above the acoustic limit: the free run blows up after some checkpoints
    args = ["run", "-q", "-o", str(tmp_path / "out")]
    for s in SMALL + [f"equilibrate.cache_dir='{tmp_path}'", "model.dt=0.1", "model.force_dt=true",
                      "equilibrate.t_max=10"]:
        args += ["--set", s]
    code = cli.main(args)
    err = capsys.readouterr().err
    assert code == 3 and "numerical failure" in err and "particle" in err


def test_dt_above_stability_limit_is_refused_unless_forced(tmp_path):
    with pytest.raises(config.ConfigError, match="model.dt.*stability limit"):
        config.load_config(None, ["model.dt=0.05"])
    cfg = config.load_config(None, ["model.dt=0.05", "model.force_dt=true"])
    assert cfg["model"]["dt"] == 0.05
    lim = vdwdrop.theory.stability_limits(1.894, 0.2)
    assert lim["acoustic"] == pytest.approx(0.25 * 1.35 / 11.7, rel=0.05)
    assert lim["viscous"] == pytest.approx(0.125 * 1.35**2 * 1.894 / 1.0, rel=1e-6)


def test_evaporating_particles_do_not_blow_up_memory_or_time():
    d = vdwdrop.Drop.lattice(20, 20)
    r = np.linalg.norm(d.positions, axis=1)
    edge = np.argsort(r)[-3:]
    out = d.positions[edge] / r[edge, None]
    d.velocities[edge] = 40.0 * out  # far above the escape speed of this small drop
    gone = np.argsort(r)[-6:-3]
    d.positions[gone] = out * 1e6  # already evaporated, far away
    d.velocities[gone] = out * 1e3
    integ = vdwdrop.Integrator(d)
    integ.run(1000)  # a dense cell grid over this extent would need ~1e11 cells
    rest = np.setdiff1d(np.arange(len(d)), np.concatenate([edge, gone]))
    rr = np.linalg.norm(d.positions[rest] - d.positions[rest].mean(axis=0), axis=1)
    assert np.all(np.linalg.norm(d.positions[edge], axis=1) > 100)
    assert np.all(np.linalg.norm(d.positions[gone], axis=1) > 1e6)
    assert np.all(np.isfinite(d.positions)) and integ.long_pairs > 0
    assert np.percentile(rr, 90) < 20  # the drop itself holds together


def test_full_disk_ends_the_run_with_a_clear_message_and_a_valid_checkpoint(tmp_path):
    # RLIMIT_FSIZE caps every file the run writes; the run file outgrows it first.
    out = tmp_path / "out"
    cache = tmp_path / "cache"
    vdwdrop.equilibrate(small_cfg(cache))  # cache the drop so that only the free run writes

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (400_000, 400_000))

    args = [sys.executable, "-m", "vdwdrop", "run", "-q", "-o", str(out)]
    for s in SMALL[:-3] + ["experiment.t_end=60", "experiment.frame_every=0.5", "output.checkpoint_every=1",
                           "output.plots=false", f"equilibrate.cache_dir='{cache}'"]:
        args += ["--set", s]
    proc = subprocess.run(args, capture_output=True, text=True, preexec_fn=limit, timeout=300)
    assert proc.returncode == 4, proc.stderr
    assert "cannot write output" in proc.stderr
    ck = vdwdrop.checkpoint.load_checkpoint(out / "checkpoint.h5")
    assert ck["time"] > 0
