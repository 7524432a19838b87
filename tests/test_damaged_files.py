"""Damaged run files (cut short, bytes overwritten): a clear error naming the file, exit 2, no traceback."""

import random
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

from vdwdrop import cli, config, io
from vdwdrop.runner import run_experiment

SMALL = ["drop.nx=12", "drop.ny=12", "equilibrate.t_min=4", "equilibrate.t_max=8", "experiment.t_end=10",
         "experiment.frame_every=2", "output.plots=false"]


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    base = tmp_path_factory.mktemp("damage")
    cfg = config.load_config(None, SMALL + [f"equilibrate.cache_dir='{base / 'cache'}'"])
    out = run_experiment(cfg, base / "run", progress=False, log=lambda *a: None)
    return out["h5"]


def _cut(src, dst, fraction):
    data = open(src, "rb").read()
    open(dst, "wb").write(data[: int(len(data) * fraction)])
    return dst


@pytest.mark.parametrize("command", [["info"], ["analyze", "--no-write"], ["plot"]])
def test_file_cut_at_half_exits_2_naming_the_file_and_what_is_recoverable(run_file, tmp_path, capsys, command):
    bad = _cut(run_file, tmp_path / "half.h5", 0.5)
    args = command[:1] + [str(bad)] + command[1:]
    if command[0] == "plot":
        args += ["-o", str(tmp_path / "figs")]
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "damaged run file" in err
    assert "Recoverable:" in err and "Traceback" not in err


def test_recoverable_part_is_what_the_intact_file_holds(run_file, tmp_path):
    intact = io.RunFile(run_file)
    # Cut inside the last frame's positions: every frame before it stays whole.
    with h5py.File(run_file, "r") as f:
        ds = f["frames/positions"]
        last = max((ds.id.get_chunk_info(i) for i in range(ds.id.get_num_chunks())), key=lambda c: c.chunk_offset[0])
    data = open(run_file, "rb").read()
    bad = tmp_path / "cut.h5"
    bad.write_bytes(data[: last.byte_offset + last.size // 2])
    with pytest.raises(io.RunFileError, match="Recoverable:"):
        io.RunFile(bad)
    part = io.RunFile(bad, partial=True)
    assert part.damage[0].startswith("the file is cut short")
    assert len(part.frames["positions"]) == intact.n_frames - 1
    assert f"{intact.n_frames - 1} whole frames" in part.salvage
    # What is read is a leading part of the intact file's arrays, never the zeros beyond the cut.
    for group in ("timeseries", "frames", "equilibrium"):
        for k, v in getattr(part, group).items():
            whole = getattr(intact, group)[k]
            assert len(v) <= len(whole) and np.array_equal(v, whole[: len(v)]), (group, k)


def test_fuzzed_truncations_and_byte_flips_end_in_a_clear_answer(run_file, tmp_path):
    # Each case in its own process, so that a loop in HDF5 would show as a timeout, not a hung suite.
    data = open(run_file, "rb").read()
    rng = random.Random(20261215)
    codes = []
    for n in range(24):
        damaged = bytearray(data[: rng.randrange(1, len(data))] if n % 2 == 0 else data)
        if n % 2 == 1:
            for _ in range(rng.choice([1, 8, 64])):
                damaged[rng.randrange(len(damaged))] ^= 1 << rng.randrange(8)
        path = tmp_path / f"fuzz{n}.h5"
        path.write_bytes(bytes(damaged))
        proc = subprocess.run([sys.executable, "-m", "vdwdrop", "info", str(path)], capture_output=True, text=True,
                              timeout=120)
        assert proc.returncode in (0, 2), proc.stderr
        assert "Traceback" not in proc.stderr
        if proc.returncode == 2:
            assert str(path) in proc.stderr
        codes.append(proc.returncode)
    assert codes[::2] == [2] * 12  # every truncation is caught, none read as if whole


def test_intact_copy_still_reads(run_file, tmp_path):
    copy = tmp_path / "copy.h5"
    shutil.copy(run_file, copy)
    run = io.RunFile(copy)
    assert run.n_frames >= 2 and len(run.timeseries["time"]) > 10
    assert cli.main(["info", str(copy)]) == 0
