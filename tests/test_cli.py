"""A small run through the command line, and what analyze, plot and info make of it."""

import os
import re
import subprocess
import sys

import h5py
import numpy as np
import pytest

import vdwdrop
from vdwdrop import analysis, cli, io

SMALL = ["drop.nx=16", "drop.ny=16", "equilibrate.t_min=5", "equilibrate.t_max=20", "experiment.t_end=30",
         "experiment.frame_every=5", "experiment.shape_times=[0, 10, 20, 30]"]


def small_run(tmp_path, extra=()):
    out = tmp_path / "out"
    args = ["run", "-q", "-o", str(out)]
    for s in SMALL + [f"equilibrate.cache_dir='{tmp_path / 'cache'}'"] + list(extra):
        args += ["--set", s]
    assert cli.main(args) == 0
    return out


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return small_run(tmp_path_factory.mktemp("cli"))


def test_run_writes_every_documented_dataset(run_dir):
    h5 = run_dir / "run.h5"
    for name in ("run.h5", "run.xdmf", "run_shapes.png", "run_aspect_ratio.png", "run_energy.png", "summary.txt"):
        assert (run_dir / name).stat().st_size > 0, name
    with h5py.File(h5, "r") as f:
        assert f.attrs["schema"] == io.SCHEMA and f.attrs["status"] == "completed"
        for key in ("vdwdrop_version", "git_commit", "compiler", "flags", "pair_lanes", "threads", "started", "finished", "config_toml"):
            assert key in f.attrs
        for name in io.TIMESERIES:
            assert f["timeseries"][name].shape[0] >= 30 // 0.1, name
        n = f["equilibrium/positions"].shape[0]
        assert n == 256
        assert f["frames/positions"].shape == (7, n, 2) and f["frames/density"].shape == (7, n)
        for key in ("period", "damping", "amplitude", "energy_drift", "interior_density", "radius"):
            assert key in f["analysis"].attrs
        T_last, x_last, m = f["frames/temperature"][-1], f["frames/positions"][-1], f["equilibrium/mass"][:]
        core = np.linalg.norm(x_last - (m[:, None] * x_last).sum(0) / m.sum(), axis=1) < 0.5 * f["analysis"].attrs["radius"]
        assert f["analysis"].attrs["core_temperature_end"] == pytest.approx(T_last[core].mean(), rel=1e-12)
        assert f["analysis"].attrs["temperature_end"] == f["timeseries/temperature"][-1]
        equilibrium, last = f["equilibrium/positions"][:], f["frames/positions"][-1]
        assert f["analysis"].attrs["clustering_equilibrium"] == analysis.clustering_index(equilibrium)
        assert f["analysis"].attrs["clustering_end"] == analysis.clustering_index(last)
    run = io.RunFile(h5)
    ts = run.timeseries
    assert ts["aspect_ratio_fixed"][0] == pytest.approx(4.0, rel=0.05)
    assert abs(run.analysis["energy_drift"]) < 1e-4
    assert np.all(np.diff(ts["time"]) > 0)
    xdmf = (run_dir / "run.xdmf").read_text()
    assert xdmf.count("<Grid Name=\"frame") == 7 and "run.h5:/frames/positions" in xdmf


def test_analyze_plot_info_on_the_run(run_dir, capsys, tmp_path):
    h5 = str(run_dir / "run.h5")
    assert cli.main(["analyze", h5]) == 0
    assert "period" in capsys.readouterr().out
    assert cli.main(["info", h5]) == 0
    text = capsys.readouterr().out
    assert "vdwdrop-run/1" in text and "particles 256" in text and "frames 7" in text
    assert cli.main(["plot", h5, "-o", str(tmp_path), "--animate", "--field", "speed"]) == 0
    made = os.listdir(tmp_path)
    assert "run_shapes.png" in made and any(m in made for m in ("run.mp4", "run.gif"))


def test_analyze_fits_a_window_without_touching_the_file(run_dir, tmp_path, capsys):
    # lambda(t) rewritten as ln lambda = 0.2 e^(-0.05 t) cos(2 pi t / 8) up to t = 20 and a faster
    # oscillation after it: the window t <= 20 recovers the first, and the file's /analysis stays.
    import shutil

    from vdwdrop.runner import analyze_run

    h5 = str(tmp_path / "window.h5")
    shutil.copy(run_dir / "run.h5", h5)
    with h5py.File(h5, "a") as f:
        t = f["timeseries/time"][:]
        y = np.where(t <= 20, 0.2 * np.exp(-0.05 * t) * np.cos(2 * np.pi * t / 8), 0.05 * np.cos(2 * np.pi * t / 3))
        f["timeseries/aspect_ratio_fixed"][:] = np.exp(y)
        stored = dict(f["analysis"].attrs)
    window = analyze_run(h5, write=False, t_max=20.0)
    full = analyze_run(h5, write=False)
    assert window["fit_t_max"] == 20.0 and "fit_t_max" not in full
    assert window["period"] == pytest.approx(8.0, rel=1e-6) and window["damping"] == pytest.approx(0.05, rel=1e-4)
    assert full.get("period") != pytest.approx(8.0, rel=1e-3)
    assert window["energy_drift"] == full["energy_drift"] and window["temperature_end"] == full["temperature_end"]
    # The sigma the fitted frequency implies: the exact viscous mode with it has that frequency, and
    # viscosity slows the mode, so it lies above Rayleigh's omega^2 rho R^3 / 6.
    from vdwdrop import theory
    from vdwdrop.io import RunFile
    eta = RunFile(h5).config["model"]["eta"]
    omega = theory.viscous_normal_mode(window["sigma_from_mode"], window["interior_density"], window["radius"], eta)[1]
    assert omega == pytest.approx(2 * np.pi / 8, rel=1e-6)
    assert window["sigma_from_mode"] > window["sigma_from_frequency"]
    assert cli.main(["analyze", h5, "--t-max", "20"]) == 0
    assert "(fitted over t <= 20)" in capsys.readouterr().out
    with h5py.File(h5, "r") as f:
        assert dict(f["analysis"].attrs).keys() == stored.keys()
    with pytest.raises(ValueError, match="t_max"):
        analyze_run(h5, write=False, t_max=-1.0)


def test_analyze_recomputes_the_virial_pressure_of_older_files(run_dir, tmp_path):
    # Files from before the virial estimator hold the EOS pressure as interior_pressure and no
    # interior_pressure_eos; analyze recomputes the mechanical pressure from the stored drop.
    import shutil

    from vdwdrop.runner import analyze_run

    fresh = analyze_run(str(run_dir / "run.h5"), write=False)
    old = tmp_path / "old.h5"
    shutil.copy(run_dir / "run.h5", old)
    with h5py.File(old, "a") as f:
        eos = f["equilibrium"].attrs["interior_pressure_eos"]
        del f["equilibrium"].attrs["interior_pressure_eos"]
        f["equilibrium"].attrs["interior_pressure"] = eos
    redone = analyze_run(str(old), write=False)
    assert fresh["interior_pressure"] != pytest.approx(eos)
    assert redone["interior_pressure"] == pytest.approx(fresh["interior_pressure"], rel=1e-12)
    assert redone["sigma_laplace"] == pytest.approx(fresh["sigma_laplace"], rel=1e-12)


def test_run_from_the_equilibrium_drop_of_another_run(run_dir, tmp_path, capsys):
    # --initial starts from the stored equilibrium drop (a time-step or viscosity study on one drop)
    out = tmp_path / "again"
    args = ["run", "-q", "-o", str(out), "--initial", str(run_dir / "run.h5")]
    for s in SMALL + ["experiment.t_end=5", "model.eta=0.5", f"equilibrate.cache_dir='{tmp_path / 'empty'}'"]:
        args += ["--set", s]
    assert cli.main(args) == 0
    assert not (tmp_path / "empty").exists()  # nothing was equilibrated
    with h5py.File(run_dir / "run.h5") as a, h5py.File(out / "run.h5") as b:
        assert np.array_equal(a["equilibrium/positions"][()], b["equilibrium/positions"][()])
        assert b["equilibrium"].attrs["initial_from"] == str((run_dir / "run.h5").resolve())
    capsys.readouterr()
    # a drop other than the configuration's is refused, naming the setting
    for setting, name in (("drop.nx=10", "drop.nx"), ("drop.mass=0.25", "drop.mass"), ("drop.spacing=0.8", "drop.spacing")):
        bad = ["run", "-q", "-o", str(tmp_path / "bad"), "--initial", str(run_dir / "run.h5")]
        for s in SMALL + [setting]:
            bad += ["--set", s]
        assert cli.main(bad) == 2
        err = capsys.readouterr().err
        assert "initial" in err and name in err


def test_equilibrium_is_cached(tmp_path):
    cfg = vdwdrop.config.load_config(None, SMALL + [f"equilibrate.cache_dir='{tmp_path}'"])
    a, info_a = vdwdrop.equilibrate(cfg)
    b, info_b = vdwdrop.equilibrate(cfg)
    assert not info_a["cached"] and info_b["cached"]
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.density, b.density)
    other = vdwdrop.config.load_config(None, SMALL + [f"equilibrate.cache_dir='{tmp_path}'", "model.eta=0.5"])
    assert vdwdrop.experiment.equilibrium_key(other) != vdwdrop.experiment.equilibrium_key(cfg)


@pytest.mark.parametrize(
    "args, message",
    [
        (["run", "--set", "model.eat=1"], "did you mean 'model.eta'"),
        (["run", "--set", "model.dt=-1"], "'model.dt'"),
        (["info", "/nonexistent.h5"], "no such file"),
    ],
)
def test_errors_exit_2_with_a_clear_message(args, message, capsys):
    assert cli.main(args) == 2
    assert message in capsys.readouterr().err


def test_foreign_and_truncated_files(tmp_path, capsys):
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = 1
    assert cli.main(["info", str(foreign)]) == 2
    assert "not a vdwdrop run file" in capsys.readouterr().err
    trunc = tmp_path / "trunc.h5"
    trunc.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    assert cli.main(["analyze", str(trunc)]) == 2
    assert "not a readable HDF5 file" in capsys.readouterr().err


def test_help_for_every_command():
    for cmd in ([], ["run"], ["analyze"], ["plot"], ["info"], ["config"]):
        out = subprocess.run([sys.executable, "-m", "vdwdrop", *cmd, "--help"], capture_output=True, text=True)
        assert out.returncode == 0 and "usage: vdwdrop" in out.stdout


def test_readme_python_example_runs_as_written(tmp_path, monkeypatch):
    readme = open(os.path.join(os.path.dirname(__file__), "..", "README.md")).read()
    blocks = re.findall(r"```python\n(.*?)```", readme, flags=re.S)
    assert blocks, "README has a Python example"
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("VDWDROP_CACHE", str(tmp_path / "cache"))
    exec(compile(blocks[0], "README.md", "exec"), {})
    assert (tmp_path / "lambda.png").exists()


def test_summary_says_when_linear_theory_does_not_apply():
    from vdwdrop.runner import LINEAR_AMPLITUDE, summary_text

    small = summary_text({"period": 180.0, "amplitude": 0.19})
    large = summary_text({"period": 222.0, "amplitude": 1.47})
    assert "note:" not in small
    assert "note: linear theory" in large and "1.47" in large and str(LINEAR_AMPLITUDE) in large


def test_summary_gives_the_temperatures_and_says_when_kgc_warms_the_drop():
    from types import SimpleNamespace

    from vdwdrop.runner import summary_text

    def run(kgc, density):
        config = {"model": {"h": 1.35, "kgc": kgc, "kernel": "hyperbolic", "density": density},
                  "drop": {"spacing": 0.75}, "experiment": {"aspect_ratio": 4.0}}
        return SimpleNamespace(config=config, equilibrium={"positions": np.zeros((4, 2))})

    res = {"period": 209.0, "amplitude": 1.41, "temperature_start": 0.2, "temperature_end": 0.2735,
           "core_temperature_end": 0.2741}
    text = summary_text(res, run(True, "continuity"))
    assert "temperature: mean 0.2000 at the start of the free run, 0.2735 at its end (0.2741 within R/2)" in text
    assert "grows beneath the surface" in text
    assert "grows beneath the surface" not in summary_text(res, run(True, "normalised_summation"))
    assert "grows beneath the surface" not in summary_text(res, run(False, "continuity"))
    relaxed = run(True, "continuity")
    relaxed.config["model"]["interface_relaxation"] = 1.0
    assert "grows beneath the surface" not in summary_text(res, relaxed)
    assert "kgc=True interface_relaxation=1 lambda0=4.0" in summary_text(res, relaxed)
    relaxed.config["model"]["relaxation_cap"] = True
    assert "kgc=True interface_relaxation=1 (capped) lambda0=4.0" in summary_text(res, relaxed)


def test_summary_says_when_the_corrected_schemes_gain_matters_to_the_damping():
    from types import SimpleNamespace

    from vdwdrop.runner import KGC_DAMPING_DEFICIT, summary_text

    def run(kgc):
        config = {"model": {"h": 1.35, "kgc": kgc, "kernel": "hyperbolic", "interface_relaxation": 1.0},
                  "drop": {"spacing": 0.75}, "experiment": {"aspect_ratio": 1.2}}
        return SimpleNamespace(config=config, equilibrium={"positions": np.zeros((4, 2))})

    eta01 = {"period": 177.0, "amplitude": 0.18, "damping": 0.00025, "mode_damping": 0.00048}
    text = summary_text(eta01, run(True))
    assert "lower estimate" in text and f"{KGC_DAMPING_DEFICIT:g}" in text and "42%" in text
    assert "lower estimate" not in summary_text({**eta01, "mode_damping": 0.00423}, run(True))  # eta = 1, N = 2500
    assert "lower estimate" not in summary_text(eta01, run(False))
    assert "lower estimate" not in summary_text({**eta01, "amplitude": 1.4}, run(True))


def test_summary_says_when_the_arrangement_rigidity_raises_the_damping():
    from types import SimpleNamespace

    from vdwdrop.runner import RIGID_H_OVER_D0, summary_text

    def run(h, spacing, kgc=False):
        config = {"model": {"h": h, "kgc": kgc, "kernel": "hyperbolic"}, "drop": {"spacing": spacing},
                  "experiment": {"aspect_ratio": 1.2}}
        return SimpleNamespace(config=config, equilibrium={"positions": np.zeros((4, 2))})

    small = {"period": 180.0, "amplitude": 0.19}
    default = summary_text(small, run(1.35, 0.75))
    assert "h/d0 = 1.80" in default and "rigidity" in default and str(RIGID_H_OVER_D0) in default
    assert "rigidity" not in summary_text(small, run(1.35, 0.375))  # h/d0 = 3.6
    assert "rigidity" not in summary_text(small, run(1.35, 0.75, kgc=True))
    cubic = run(1.35, 0.75)
    cubic.config["model"]["kernel"] = "cubic"
    assert "rigidity" not in summary_text(small, cubic)  # measured with the hyperbolic kernel only
    assert "rigidity" not in summary_text({"period": 222.0, "amplitude": 1.47}, run(1.35, 0.75))


def test_summary_says_when_the_particles_pair_up():
    from vdwdrop.runner import CLUSTERING_NOTE, summary_text

    liquid = summary_text({"period": 80.0, "amplitude": 0.18, "clustering_equilibrium": 0.0, "clustering_end": 0.0})
    paired = summary_text({"period": 80.0, "amplitude": 0.18, "clustering_equilibrium": 0.0, "clustering_end": 0.037})
    assert "paired particles (nearest neighbour within half the mean spacing): fraction 0.000 in the equilibrium drop, 0.000 at the end of the free run" in liquid
    assert "note:" not in liquid
    assert "note: 3.7% of the particles have paired up" in paired and "normalised_summation" in paired
    assert 0 < CLUSTERING_NOTE < 0.037
    assert "paired" not in summary_text({"period": 80.0, "amplitude": 0.18})  # a run file without frames
