"""Are two run files bitwise equal? The check behind every "results unchanged" speed-up.

    .venv/bin/python scripts/bitwise_compare.py REFERENCE.h5 OTHER.h5 [OTHER.h5 ...]

Compares every frame array (positions, velocities, density, temperature) and every time series of
each OTHER with REFERENCE exactly (NaN equal to NaN). Typical use: `vdwdrop-bench --steps 1500
--output run.h5` with two builds, at 1 and 2 threads. Exits 1 if any file differs.
"""

import sys

import h5py
import numpy as np


def contents(path):
    with h5py.File(path, "r") as h:
        frames = {k: v[()] for k, v in h["frames"].items() if isinstance(v, h5py.Dataset) and v.ndim >= 2}
        series = {k: v[()] for k, v in h["timeseries"].items()}
    return frames, series


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    ref_frames, ref_series = contents(sys.argv[1])
    differ = False
    for path in sys.argv[2:]:
        frames, series = contents(path)
        bad = [k for k in ref_frames if k not in frames or not np.array_equal(ref_frames[k], frames[k])]
        bad += [k for k in ref_series if k not in series or not np.array_equal(ref_series[k], series[k], equal_nan=True)]
        differ |= bool(bad)
        print(f"{path}: " + ("bitwise equal" if not bad else "DIFFERENT in " + ", ".join(bad)))
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
