"""Sweeps in local processes and on a Dask LocalCluster (loopback), with a failing run."""

import csv
import math
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from vdwdrop import cli, config, sweep

SWEEP = """
[sweep]
name = "small"
set = ["drop.nx=12", "drop.ny=12", "equilibrate.t_min=4", "equilibrate.t_max=8", "experiment.t_end=40",
       "experiment.frame_every=20", "output.plots=false", "output.xdmf=false", "equilibrate.cache_dir='{cache}'"]

[grid]
"experiment.aspect_ratio" = [1.5, 2.5]

[[runs]]
"experiment.aspect_ratio" = 2.0
"model.dt" = 0.2
"model.force_dt" = true
"""


@pytest.fixture
def sweep_file(tmp_path):
    p = tmp_path / "sweep.toml"
    p.write_text(SWEEP.replace("{cache}", str(tmp_path / "cache")))
    return p


def check_table(out, n=3):
    with open(out / "small.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == n
    status = {r["run"]: r["status"] for r in rows}
    assert status["aspect_ratio=1.5"] in ("completed", "done (skipped)")
    assert status["aspect_ratio=2.5"] in ("completed", "done (skipped)")
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1 and "NumericalError" in failed[0]["error"]
    good = {r["run"]: float(r["period"]) for r in rows if r["status"] != "failed"}
    assert all(np.isfinite(v) and v > 0 for v in good.values())
    with h5py.File(out / "small.h5", "r") as f:
        assert f.attrs["schema"] == "vdwdrop-sweep/1" and f["period"].shape == (n,)
    return good


def test_sweep_in_local_processes_records_failure_and_skips_done_runs(sweep_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["sweep", str(sweep_file), "-o", str(out), "--workers", "2", "-q"]) == 1  # one run failed
    first = check_table(out)
    assert (out / "aspect_ratio=2.0,dt=0.2,force_dt=True" / "error.txt").exists()
    res = sweep.run_sweep(sweep_file, out, workers=1, progress=False)
    skipped = [r for r in res["rows"] if r["status"] == "done (skipped)"]
    assert len(skipped) == 2
    assert check_table(out) == first  # the same results, read back from the run files


def test_sweep_on_a_dask_local_cluster(sweep_file, tmp_path):
    import distributed  # installed by make test
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=None) as cluster:
        res = sweep.run_sweep(sweep_file, tmp_path / "dask", scheduler=cluster.scheduler_address, progress=False)
    assert len(res["rows"]) == 3
    check_table(tmp_path / "dask")


def test_bad_sweep_files(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('[grid]\n"model.eat" = [1, 2]\n')
    with pytest.raises(config.ConfigError, match="did you mean 'model.eta'"):
        sweep.load_sweep(p)
    p.write_text('[grid]\n"model.eta" = 1\n')
    with pytest.raises(config.ConfigError, match="non-empty list"):
        sweep.load_sweep(p)
    p.write_text('[sweep]\nname = "x"\n')
    with pytest.raises(config.ConfigError, match="no runs"):
        sweep.load_sweep(p)


def test_paper_kernel_claim_is_judged_at_rest_and_at_the_end():
    from vdwdrop.paper import _kernel_verdict

    # (equilibrium drop, end of the free run) for each kernel
    assert _kernel_verdict([0.0, 0.001], [0.4, 0.75]) == "holds here"
    assert _kernel_verdict([0.0, 0.3], [0.0, 0.1]) == "does not hold here"
    assert _kernel_verdict([0.0, 0.3], [0.2, 0.1]) == "holds in part here"
    assert _kernel_verdict([0.0, 0.001], [math.nan, math.nan]) == "is not judged: the cubic run failed or is missing"
    assert _kernel_verdict([math.nan, math.nan], [0.4, 0.7]) == "is not judged: the hyperbolic run failed or is missing"


def test_paper_claims_are_judged_from_the_table():
    from vdwdrop.paper import GRID_LAMBDA, _claims

    table = {}
    for k, lam in enumerate(GRID_LAMBDA):
        for eta in (1.0, 0.1):
            table[(lam, eta)] = {"amplitude": 0.4 * (k + 1) + (0.1 if eta == 0.1 else 0.0),
                                 "damping": 0.04 if eta == 1.0 else 0.01,
                                 "period": 50 + k - (1 if eta == 0.1 and k == 0 else 0)}
    verdicts = {c: v for c, _, v in _claims(table)}
    assert verdicts["larger Re (eta 0.1 vs 1) gives a larger amplitude"] == "holds"
    assert verdicts["larger Re gives weaker damping"] == "holds"
    assert verdicts["larger Re gives a longer period"] == "does not hold"
    assert verdicts["larger lambda0 gives a longer period (eta = 1.0)"] == "holds"
    assert _claims({})[0][2] == "not measurable"


def _children(pid):
    kids = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                        kids.append(int(d))
            except (OSError, IndexError, ValueError):
                pass
    return kids


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc to find the worker processes")
def test_sigterm_to_a_sweep_stops_its_workers(tmp_path):
    p = tmp_path / "long.toml"
    p.write_text(SWEEP.split("[[runs]]")[0].replace("experiment.t_end=40", "experiment.t_end=100000")
                 .replace("{cache}", str(tmp_path / "cache")))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "vdwdrop", "sweep", str(p), "-o", str(out), "--workers", "2", "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while len(list(out.glob("*/run.h5"))) < 2:  # both workers inside their runs
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < 120, "the runs did not start"
        time.sleep(0.2)
    workers = _children(proc.pid)
    assert len(workers) >= 2
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM
    t0 = time.time()
    while any(_alive(w) for w in workers) and time.time() - t0 < 30:
        time.sleep(0.2)
    assert not any(_alive(w) for w in workers), "worker processes outlived the sweep"
