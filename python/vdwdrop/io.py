"""HDF5 run files (h5py) and their XDMF companions; schema in docs/output.md.

Layout of ``RUN.h5`` (schema ``vdwdrop-run/1``)::

    /                 attrs: schema, vdwdrop_version, git_commit, compiler, flags, threads,
                             started, finished, status, config_toml, config_json
    /equilibrium      positions (N,2), velocities (N,2), density (N,), temperature (N,), mass (N,)
                      attrs: time, interior_density, radius, settled, ...
    /timeseries/NAME  (S,) float64, resizable: time, step, aspect_ratio_fixed, ...
    /frames/time      (F,)
    /frames/NAME      (F, N, 2) positions, velocities; (F, N) density, temperature
    /analysis         attrs: period, damping, amplitude (+ _err), sigma_laplace, reynolds, ...
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import re
import subprocess

import h5py
import numpy as np

from ._core import __version__, build_info, get_num_threads
from ._salvage import _read_attrs, _read_group, _read_group_before, _ZeroPaddedFile

SCHEMA = "vdwdrop-run/1"
TIMESERIES = [
    "time", "step", "aspect_ratio_fixed", "aspect_ratio_principal", "com_x", "com_y",
    "kinetic", "thermal", "cohesive", "total_energy", "temperature", "interior_density",
    "momentum_x", "momentum_y", "angular_momentum",
]
FRAME_FIELDS = {"positions": 2, "velocities": 2, "density": 0, "temperature": 0}

__all__ = ["SCHEMA", "TIMESERIES", "RunWriteError", "RunWriter", "RunFile", "open_run", "write_xdmf", "RunFileError", "git_commit"]


class RunFileError(ValueError):
    """A file that is not a readable vdwdrop run file."""


class RunWriteError(OSError):
    """Writing the run file failed (a full disk, a file-size limit, a lost mount)."""


def _guard_writes(method):
    """Turn HDF5 write failures (h5py raises RuntimeError or OSError) into RunWriteError; after one,
    the writer touches the file no more."""

    def wrapped(self, *args, **kwargs):
        if self.failed:
            raise RunWriteError(f"{self.path}: an earlier write failed")
        try:
            return method(self, *args, **kwargs)
        except (RuntimeError, OSError) as err:
            self.failed = True
            raise RunWriteError(f"cannot write {self.path}: {err}".split(", filename")[0]) from None

    wrapped.__name__ = method.__name__
    wrapped.__doc__ = method.__doc__
    return wrapped


def git_commit() -> str:
    """The source tree's git commit, or '' if unknown."""
    here = os.path.dirname(os.path.abspath(__file__))
    for d in (here, os.getcwd()):
        try:
            out = subprocess.run(["git", "-C", d, "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
            if out.returncode == 0:
                return out.stdout.strip()
        except (OSError, subprocess.SubprocessError):
            pass
    return ""


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _open_for_append(path):
    """Open a run file to continue it. A file whose SWMR writer was killed keeps HDF5's 'open for
    writing' flag; it is then rewritten from a SWMR read (what h5clear would clear)."""
    try:
        return h5py.File(path, "a", libver="latest")
    except OSError:
        tmp = path + ".recover"
        with h5py.File(path, "r", swmr=True) as src, h5py.File(tmp, "w", libver="latest") as dst:
            for k, v in src.attrs.items():
                dst.attrs[k] = v
            for name in src:
                src.copy(src[name], dst, name=name)
            # growing datasets must stay resizable: copy keeps maxshape and chunks
        os.replace(tmp, path)
        return h5py.File(path, "a", libver="latest")


def _open_for_read(path):
    """Open for reading: (file, (size, recorded size) if the file is cut short else None, the
    padded file object to close after the file, or None)."""
    try:
        return h5py.File(path, "r"), None, None
    except FileNotFoundError:
        raise
    except OSError as first:
        m = re.search(r"truncated file: eof = (\d+).*stored_eof = (\d+)", str(first))
        if m:
            cut = (int(m.group(1)), int(m.group(2)))
            padded = _ZeroPaddedFile(path, cut[1])
            try:
                return h5py.File(padded, "r"), cut, padded
            except Exception:
                padded.close()
                raise first from None
        if "consistency flags" not in str(first) and "already open" not in str(first):
            raise
        try:
            return h5py.File(path, "r", swmr=True), None, None  # a run file whose SWMR writer was killed
        except (OSError, RuntimeError):
            raise first from None


class RunWriter:
    """Writes one run file incrementally; every append is flushed, so a killed run leaves a file that
    opens and holds what was written before.

    After :meth:`begin_appending` the file is in HDF5's single-writer/multiple-reader mode: only the
    time series and frames grow, and the file stays consistent for readers (and after a SIGKILL)."""

    def __init__(self, path, config_toml: str, config: dict, n_particles: int, mode="w"):
        self.path = os.fspath(path)
        self.n = int(n_particles)
        self.swmr = False
        self.failed = False
        self.f = _open_for_append(self.path) if mode == "a" else h5py.File(self.path, mode, libver="latest")
        if mode == "a" and self.f.attrs.get("schema") != SCHEMA:
            self.f.close()
            raise RunFileError(f"{self.path}: not a vdwdrop run file to continue")
        if mode == "w":
            a = self.f.attrs
            b = build_info()
            a["schema"] = SCHEMA
            a["vdwdrop_version"] = __version__
            a["git_commit"] = git_commit()
            a["compiler"] = b["compiler"]
            a["flags"] = b["flags"]
            a["pair_lanes"] = b["pair_lanes"]
            a["threads"] = get_num_threads()
            a["started"] = _now()
            a["finished"] = ""
            a["status"] = "running"
            a["writer"] = "python"
            a["config_toml"] = config_toml
            a["config_json"] = json.dumps(config)
            ts = self.f.create_group("timeseries")
            for name in TIMESERIES:
                ts.create_dataset(name, shape=(0,), maxshape=(None,), dtype="f8", chunks=(1024,))
            fr = self.f.create_group("frames")
            fr.create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8", chunks=(64,))
            for name, dim in FRAME_FIELDS.items():
                shape = (0, self.n, 2) if dim else (0, self.n)
                fr.create_dataset(name, shape=shape, maxshape=(None,) + shape[1:], dtype="f8",
                                  chunks=(1,) + shape[1:])
            self.f.create_group("analysis")
        self.f.flush()

    @_guard_writes
    def truncate(self, n_samples: int, n_frames: int):
        """Cut the time series and frames back to a checkpoint's counts (restarts)."""
        for name in TIMESERIES:
            self.f["timeseries"][name].resize((n_samples,))
        fr = self.f["frames"]
        for name in ["time", *FRAME_FIELDS]:
            fr[name].resize((n_frames,) + fr[name].shape[1:])
        self.f.attrs["status"] = "running"
        self.f.attrs["finished"] = ""
        self.f.flush()

    @_guard_writes
    def begin_appending(self):
        """Switch to SWMR mode: from here on only append_samples and append_frame."""
        self.f.flush()
        self.f.swmr_mode = True
        self.swmr = True

    @_guard_writes
    def write_equilibrium(self, drop, info: dict):
        g = self.f.require_group("equilibrium")
        for name in ("positions", "velocities", "density", "temperature", "mass"):
            if name in g:
                del g[name]
            g.create_dataset(name, data=np.asarray(getattr(drop, name)))
        for k, v in info.items():
            g.attrs[k] = v
        self.f.flush()

    @_guard_writes
    def append_samples(self, samples: dict):
        """Append equal-length arrays for every TIMESERIES name."""
        ts = self.f["timeseries"]
        k = len(samples["time"])
        for name in TIMESERIES:
            d = ts[name]
            n0 = d.shape[0]
            d.resize((n0 + k,))
            d[n0:] = np.asarray(samples[name], dtype=float)
        self.f.flush()

    @_guard_writes
    def append_frame(self, time: float, drop):
        fr = self.f["frames"]
        n0 = fr["time"].shape[0]
        fr["time"].resize((n0 + 1,))
        fr["time"][n0] = time
        for name in FRAME_FIELDS:
            d = fr[name]
            d.resize((n0 + 1,) + d.shape[1:])
            d[n0] = np.asarray(getattr(drop, name))
        self.f.flush()

    @_guard_writes
    def write_analysis(self, results: dict):
        g = self.f["analysis"]
        for k, v in results.items():
            g.attrs[k] = v
        self.f.flush()

    def close(self, status="completed"):
        if self.failed:  # leave a broken file alone: HDF5 cannot finish it, and trying can crash
            return
        if self.f.id.valid:
            if self.swmr:  # attributes cannot change in SWMR mode: reopen to set them
                self.f.close()
                self.f = h5py.File(self.path, "a", libver="latest")
                self.swmr = False
            self.f.attrs["finished"] = _now()
            self.f.attrs["status"] = status
            self.f.close()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close("completed" if exc_type is None else f"failed: {exc}")
        return False


class RunFile:
    """Read access to a run file: ``config``, ``timeseries`` (dict of arrays), ``frames``, ``analysis``.

    A damaged file (cut short by an interrupted copy or a full disk, or overwritten in part) raises
    :class:`RunFileError` naming the file, the parts that cannot be read and how much of the time
    series and frames can still be read. With ``partial=True`` it opens instead with what can be read:
    ``damage`` lists what cannot, ``salvage`` says what remains."""

    def __init__(self, path, partial=False):
        self.path = os.fspath(path)
        self.partial = partial
        try:
            f, cut, padded = _open_for_read(self.path)
        except FileNotFoundError:
            raise RunFileError(f"{self.path}: no such file") from None
        except (OSError, RuntimeError) as err:
            raise RunFileError(f"{self.path}: not a readable HDF5 file (truncated or foreign?): {err}") from None
        try:
            self._read(f, cut)
        finally:
            f.close()
            if padded is not None:
                padded.close()

    def _read(self, f, cut):
        with f:
            damage = []
            self.attrs = {k: (v.decode() if isinstance(v, bytes) else v)
                          for k, v in _read_attrs(f, None, damage, "file attribute").items()}
            schema = self.attrs.get("schema", None)
            if schema != SCHEMA:
                lost = [d for d in damage if "'schema'" in d]
                what = lost[0] if lost else f"schema {schema!r}, expected {SCHEMA!r}"
                raise RunFileError(f"{self.path}: not a vdwdrop run file ({what})")
            try:
                self.config = json.loads(self.attrs.get("config_json", "{}"))
            except ValueError as err:
                self.config = {}
                damage.append(f"config_json ({err})")
            self.timeseries, self.frames, self.equilibrium, self.equilibrium_info, self.analysis = {}, {}, {}, {}, {}
            if cut:
                # Only what lies before the cut is read: beyond it the padded file reads zeros.
                damage.insert(0, f"the file is cut short at {cut[0]} of {cut[1]} bytes ({100 * cut[0] / cut[1]:.0f} %)")
            for group in ("timeseries", "frames", "equilibrium", "analysis"):
                try:
                    present = group in f
                except Exception as err:  # the root group's index itself is damaged
                    damage.append(f"{group} ({err})")
                    continue
                if group == "analysis":
                    self.analysis = _read_attrs(f, group, damage) if present else {}
                elif not present:
                    if group != "equilibrium":
                        damage.append(f"{group} (missing)")
                elif cut:
                    setattr(self, group, _read_group_before(f, group, cut[0], damage))
                else:
                    setattr(self, group, _read_group(f, group, damage))
                if group == "equilibrium" and present:
                    self.equilibrium_info = _read_attrs(f, group, damage)
            if not cut:
                noted = " ".join(damage)
                damage += [f"{g}/{k} (missing)" for g, keys in (("timeseries", TIMESERIES), ("frames", ["time", *FRAME_FIELDS]))
                           for k in keys if k not in getattr(self, g) and f"{g}/{k}" not in noted and f"{g} (" not in noted]
            self.analysis = {k: (v.item() if hasattr(v, "item") else v) for k, v in self.analysis.items()}
        self.damage = damage
        self.salvage = self._salvage() if damage else ""
        if damage and not self.partial:
            raise RunFileError(f"{self.path}: damaged run file (a copy cut short, a disk that filled, bytes "
                               f"overwritten?): " + "; ".join(damage) + ". " + self.salvage
                               + " (vdwdrop.io.RunFile(path, partial=True) reads it.)")

    def _salvage(self) -> str:
        """What of the time series and frames is still readable, in words."""
        ts, fr = self.timeseries, self.frames
        parts = []
        n_ts = min((len(ts[k]) for k in TIMESERIES if k in ts), default=0)
        if "time" in ts and n_ts > 0:
            parts.append(f"{n_ts} samples of {sum(k in ts for k in TIMESERIES)} of the {len(TIMESERIES)} time series "
                         f"(to t = {ts['time'][n_ts - 1]:.6g})")
        else:
            parts.append("no time series")
        fields = ["time", *FRAME_FIELDS]
        n_fr = min(len(fr[k]) for k in fields) if all(k in fr for k in fields) else 0
        parts.append(f"{n_fr} whole frames (to t = {fr['time'][n_fr - 1]:.6g})" if n_fr else "no whole frame")
        eq = "the equilibrium drop" if all(k in self.equilibrium for k in ("positions", "velocities", "density", "temperature")) \
            else "no equilibrium drop"
        return "Recoverable: " + ", ".join(parts) + f", {eq}."

    @property
    def n_frames(self) -> int:
        return len(self.frames.get("time", []))


def open_run(path) -> RunFile:
    return RunFile(path)


def write_xdmf(h5_path, xdmf_path=None) -> str:
    """An XDMF 3 file beside the run file: the frames as a temporal collection of point clouds."""
    run = RunFile(h5_path)
    xdmf_path = xdmf_path or os.path.splitext(os.fspath(h5_path))[0] + ".xdmf"
    href = os.path.basename(os.fspath(h5_path))
    times = run.frames["time"]
    n = run.frames["positions"].shape[1] if run.n_frames else 0
    F = run.n_frames
    grids = []
    for k, t in enumerate(times):
        def slab(name, cols):
            dims = f"1 {n} {cols}" if cols else f"1 {n}"
            full = f"{F} {n} {cols}" if cols else f"{F} {n}"
            start = f"{k} 0 0" if cols else f"{k} 0"
            stride = "1 1 1" if cols else "1 1"
            return (f'<DataItem ItemType="HyperSlab" Dimensions="{dims}" Type="HyperSlab">'
                    f'<DataItem Dimensions="3 {3 if cols else 2}" Format="XML">{start} {stride} {dims}</DataItem>'
                    f'<DataItem Dimensions="{full}" NumberType="Float" Precision="8" Format="HDF">{href}:/frames/{name}</DataItem>'
                    "</DataItem>")
        attrs = "".join(
            f'<Attribute Name="{name}" AttributeType="Scalar" Center="Node">{slab(name, 0)}</Attribute>'
            for name in ("density", "temperature"))
        attrs += f'<Attribute Name="velocity" AttributeType="Vector" Center="Node">{slab("velocities", 2)}</Attribute>'
        grids.append(f'<Grid Name="frame{k}" GridType="Uniform"><Time Value="{t:.10g}"/>'
                     f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>'
                     f'<Geometry GeometryType="XY">{slab("positions", 2)}</Geometry>{attrs}</Grid>')
    text = ('<?xml version="1.0" ?>\n<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>\n<Xdmf Version="3.0">\n<Domain>\n'
            '<Grid Name="drop" GridType="Collection" CollectionType="Temporal">\n' + "\n".join(grids)
            + "\n</Grid>\n</Domain>\n</Xdmf>\n")
    with open(xdmf_path, "w") as f:
        f.write(text)
    return xdmf_path
