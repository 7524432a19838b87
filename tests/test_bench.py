"""The C++ bench writes the run-file schema with Debian's HDF5; Python tools read it."""

import json
import os
import pathlib
import subprocess
import sys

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
    assert rec["particles"] == 300 and rec["threads"] == 1 and rec["steps"] == 20 and rec["scheme"] == "default"
    for key in ("particle_steps_per_second", "pairs_per_second_short", "pairs_per_second_long",
                "seconds_neighbour_build", "step_over_bare_floor", "seconds_divider_floor", "seconds_energy",
                "seconds_verlet_build"):
        assert rec[key] > 0, key
    assert rec["long_pairs"] > rec["short_pairs"] > 0
    assert sum(rec["phase_share"].values()) == pytest.approx(1.0, abs=0.1)


def test_bench_rejects_bad_options():
    out = subprocess.run([bench_binary(), "--particles", "0"], capture_output=True, text=True)
    assert out.returncode == 2 and "--particles" in out.stderr
    out = subprocess.run([bench_binary(), "--scheme", "fast"], capture_output=True, text=True)
    assert out.returncode == 2 and "--scheme needs default or plain" in out.stderr


def test_bench_run_file_opens_with_info_and_analyze(tmp_path, capsys):
    h5 = tmp_path / "bench.h5"
    subprocess.run([bench_binary(), "--particles", "400", "--steps", "2000", "--repetitions", "1",
                    "--output", str(h5), "--frame-every", "500"], capture_output=True, text=True, check=True)
    run = io.RunFile(h5)
    assert run.attrs["writer"] == "c++" and run.attrs["status"] == "completed"
    # the file records the scheme the bench ran: the default relaxation, capped
    assert (run.config["model"]["interface_relaxation"], run.config["model"]["relaxation_cap"]) == (0.3, True)
    assert set(run.timeseries) == set(io.TIMESERIES)
    assert run.n_frames == 5 and run.frames["positions"].shape == (5, 400, 2)
    assert run.timeseries["aspect_ratio_fixed"][0] == pytest.approx(4.0, rel=0.03)
    assert cli.main(["info", str(h5)]) == 0
    assert "written by vdwdrop" in capsys.readouterr().out
    assert cli.main(["analyze", str(h5)]) == 0
    text = capsys.readouterr().out
    assert "period" in text and "energy drift" in text
    assert abs(io.RunFile(h5).analysis["energy_drift"]) < 1e-4


def run_two_core_ceiling(*args):
    script = pathlib.Path(__file__).parents[1] / "scripts/two_core_ceiling.py"
    return subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True)


def test_two_core_ceiling_ratios_are_those_of_its_runs():
    out = run_two_core_ceiling("--bench", bench_binary(), "--rounds", "1", "--steps", "20", "--particles", "300")
    assert out.returncode == 0, out.stderr
    row, summary = (json.loads(line) for line in out.stdout.strip().splitlines())
    alone = row["alone_particle_steps_per_second"]
    # Each ratio is printed to 1e-4 (a loaded machine can make one as small as 0.006), so it agrees
    # with the quotient of the printed figures to that rounding.
    ratio = {"rel": 1e-3, "abs": 1e-4}
    assert row["pair_speedup"] == pytest.approx(row["pair_particle_steps_per_second"] / alone, **ratio)
    assert row["thread_speedup"] == pytest.approx(row["threads_particle_steps_per_second"] / alone, **ratio)
    quotient = row["thread_speedup"] / row["pair_speedup"]
    assert row["threads_over_pair"] == pytest.approx(quotient, rel=1e-3, abs=1e-4 * (1 + quotient) / row["pair_speedup"])
    # The CPU ratios are those of the runs' CPU times (the times themselves are the machine's, not
    # asserted: two 1-thread processes took 1.4-2.7 times the CPU of one alone in short runs here).
    # The row prints every value to 1e-4, so a ratio of two ~0.03 s times is good to their rounding.
    alone_cpu, pair_cpu, passive_cpu = row["alone_cpu_s"], row["pair_cpu_s"], row["threads_passive_cpu_s"]
    assert alone_cpu > 0 and pair_cpu > 0 and passive_cpu > 0

    def rounding(*times):
        return 5e-5 * sum(1 / t for t in times) + 1e-4

    ratio = pair_cpu / (2 * alone_cpu)
    assert row["pair_cpu_over_alone"] == pytest.approx(ratio, rel=rounding(pair_cpu, alone_cpu))
    ratio = passive_cpu / alone_cpu
    assert row["threads_cpu_over_alone"] == pytest.approx(ratio, rel=rounding(passive_cpu, alone_cpu))
    assert summary["median"]["pair_speedup"] == pytest.approx(row["pair_speedup"], rel=1e-3)
    assert summary["particles"] == 300 and summary["rounds"] == 1


def test_two_core_ceiling_names_a_missing_bench():
    out = run_two_core_ceiling("--bench", "/nonexistent/vdwdrop-bench")
    assert out.returncode == 2 and "--bench" in out.stderr


def test_bench_index_order_permutes_the_same_disc():
    recs = {}
    for order in ("radius", "rows"):
        out = subprocess.run([bench_binary(), "--particles", "300", "--steps", "5", "--repetitions", "1",
                              "--threads", "1", "--index-order", order], capture_output=True, text=True, check=True)
        recs[order] = json.loads(out.stdout)
        assert recs[order]["index_order"] == order
    # The same points in another order: the same pairs within 2h and 2H.
    assert recs["rows"]["short_pairs"] == recs["radius"]["short_pairs"] > 0
    assert recs["rows"]["long_pairs"] == recs["radius"]["long_pairs"] > 0
    bad = subprocess.run([bench_binary(), "--index-order", "spiral"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--index-order" in bad.stderr and "radius or rows" in bad.stderr
