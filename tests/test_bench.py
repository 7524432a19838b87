"""The C++ bench writes the run-file schema with Debian's HDF5; Python tools read it."""

import json
import os
import pathlib
import subprocess

import pytest

from vdwdrop import cli, io


def bench_binary():
    path = os.environ.get("VDWDROP_BENCH") or str(pathlib.Path(__file__).parents[1] / "build/cpp/bench/vdwdrop-bench")
    assert os.path.exists(path), f"vdwdrop-bench not built at {path} (run `make cpp`)"
    return path


def test_bench_prints_one_json_line_with_its_figures():
    out = subprocess.run([bench_binary(), "--particles", "300", "--steps", "20", "--repetitions", "2", "--threads", "1"],
                         capture_output=True, text=True, check=True)
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 1
    rec = json.loads(lines[0])
    assert rec["particles"] == 300 and rec["threads"] == 1 and rec["steps"] == 20
    for key in ("particle_steps_per_second", "pairs_per_second_short", "pairs_per_second_long",
                "seconds_neighbour_build", "step_over_bare_floor", "seconds_divider_floor", "seconds_energy",
                "seconds_verlet_build"):
        assert rec[key] > 0, key
    assert rec["long_pairs"] > rec["short_pairs"] > 0
    assert sum(rec["phase_share"].values()) == pytest.approx(1.0, abs=0.1)


def test_bench_rejects_bad_options():
    out = subprocess.run([bench_binary(), "--particles", "0"], capture_output=True, text=True)
    assert out.returncode == 2 and "--particles" in out.stderr


def test_bench_run_file_opens_with_info_and_analyze(tmp_path, capsys):
    h5 = tmp_path / "bench.h5"
    subprocess.run([bench_binary(), "--particles", "400", "--steps", "2000", "--repetitions", "1",
                    "--output", str(h5), "--frame-every", "500"], capture_output=True, text=True, check=True)
    run = io.RunFile(h5)
    assert run.attrs["writer"] == "c++" and run.attrs["status"] == "completed"
    assert set(run.timeseries) == set(io.TIMESERIES)
    assert run.n_frames == 5 and run.frames["positions"].shape == (5, 400, 2)
    assert run.timeseries["aspect_ratio_fixed"][0] == pytest.approx(4.0, rel=0.03)
    assert cli.main(["info", str(h5)]) == 0
    assert "written by vdwdrop" in capsys.readouterr().out
    assert cli.main(["analyze", str(h5)]) == 0
    text = capsys.readouterr().out
    assert "period" in text and "energy drift" in text
    assert abs(io.RunFile(h5).analysis["energy_drift"]) < 1e-4
