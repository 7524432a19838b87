"""Matplotlib figures of a run file: drop shapes (paper Fig. 1-3), lambda(t) with its fit (Fig. 4-5),
the energy budget, and an animation of the frames."""

from __future__ import annotations

import os
import shutil

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import analysis  # noqa: E402
from .io import RunFile  # noqa: E402

FIELDS = {"temperature": "temperature", "density": "density", "speed": None}

def _save(fig, path, tight=True):
    if tight:
        fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


__all__ = ["plot_shapes", "plot_aspect_ratio", "plot_energy", "animate", "plot_all"]


def _field(run, k, field):
    if field == "speed":
        return np.linalg.norm(run.frames["velocities"][k], axis=1)
    if field not in FIELDS:
        raise ValueError(f"field must be one of {', '.join(FIELDS)}, got {field!r}")
    return run.frames[field][k]


def plot_shapes(run: RunFile, path, times=None, field="density"):
    """Particle positions at the frames nearest ``times`` (default: config experiment.shape_times)."""
    ft = run.frames["time"]
    if len(ft) == 0:
        raise ValueError(f"{run.path}: no frames to plot")
    times = times if times is not None else run.config.get("experiment", {}).get("shape_times", list(ft[:8]))
    idx = sorted({int(np.argmin(np.abs(ft - t))) for t in times})
    n = len(idx)
    cols = min(4, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows), squeeze=False)
    allx = run.frames["positions"][idx]
    c = allx.reshape(-1, 2).mean(axis=0)
    lim = np.abs(allx.reshape(-1, 2) - c).max() * 1.05
    values = np.concatenate([_field(run, k, field) for k in idx])
    vmin, vmax = np.percentile(values, [1, 99])
    for ax, k in zip(axes.ravel(), idx):
        x = run.frames["positions"][k]
        sc = ax.scatter(x[:, 0], x[:, 1], s=1.5, c=_field(run, k, field), vmin=vmin, vmax=vmax, cmap="viridis",
                        linewidths=0)
        ax.set_xlim(c[0] - lim, c[0] + lim)
        ax.set_ylim(c[1] - lim, c[1] + lim)
        ax.set_aspect("equal")
        ax.set_title(f"t = {ft[k]:.0f}")
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8, label=field)
    return _save(fig, path, tight=False)


def plot_aspect_ratio(run: RunFile, path):
    """lambda_fixed and lambda_principal over time, with the damped-cosine fit of ln lambda."""
    ts = run.timeseries
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(ts["time"], ts["aspect_ratio_fixed"], label=r"$\lambda = (I_{yy}/I_{xx})^{1/2}$")
    ax.plot(ts["time"], ts["aspect_ratio_principal"], lw=0.8, alpha=0.7, label=r"$\lambda$ principal")
    a = run.analysis
    if np.isfinite(a.get("period", np.nan)):
        y = analysis.damped_cosine(ts["time"], a["amplitude"], a["damping"], a["omega"], a["phase"], a["offset"])
        ax.plot(ts["time"], np.exp(y), "k--", lw=1,
                label=f"fit: T = {a['period']:.1f} ± {a['period_err']:.1f}, γ = {a['damping']:.4f}")
    ax.axhline(1.0, color="0.6", lw=0.5)
    ax.set_xlabel("t (reduced units)")
    ax.set_ylabel("aspect ratio a/b")
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_energy(run: RunFile, path):
    """Kinetic, thermal, cohesive and total energy relative to their start."""
    ts = run.timeseries
    fig, ax = plt.subplots(figsize=(7, 4))
    for name in ("kinetic", "thermal", "cohesive", "total_energy"):
        ax.plot(ts["time"], ts[name] - ts[name][0], label=name.replace("_energy", ""))
    ax.set_xlabel("t (reduced units)")
    ax.set_ylabel("E(t) - E(0)")
    drift = (ts["total_energy"][-1] - ts["total_energy"][0]) / abs(ts["total_energy"][0])
    ax.set_title(f"energy budget (relative total drift {drift:.2e})", fontsize=9)
    ax.legend(fontsize=8)
    return _save(fig, path)


def animate(run: RunFile, path=None, field="temperature", fps=12):
    """MP4 through ffmpeg when it is installed, else a GIF through Pillow. Returns the file written."""
    from matplotlib import animation

    if run.n_frames == 0:
        raise ValueError(f"{run.path}: no frames to animate")
    use_mp4 = shutil.which("ffmpeg") is not None and animation.FFMpegWriter.isAvailable()
    base = path or os.path.splitext(run.path)[0]
    base = os.path.splitext(base)[0]
    out = base + (".mp4" if use_mp4 else ".gif")
    pos = run.frames["positions"]
    c = pos.reshape(-1, 2).mean(axis=0)
    lim = np.abs(pos.reshape(-1, 2) - c).max() * 1.05
    values = np.concatenate([_field(run, k, field) for k in range(run.n_frames)])
    vmin, vmax = np.percentile(values, [1, 99])
    fig, ax = plt.subplots(figsize=(5, 5))
    sc = ax.scatter(pos[0][:, 0], pos[0][:, 1], s=2, c=_field(run, 0, field), vmin=vmin, vmax=vmax, linewidths=0)
    ax.set_xlim(c[0] - lim, c[0] + lim)
    ax.set_ylim(c[1] - lim, c[1] + lim)
    ax.set_aspect("equal")
    fig.colorbar(sc, ax=ax, shrink=0.8, label=field)
    title = ax.set_title("")

    def update(k):
        sc.set_offsets(pos[k])
        sc.set_array(_field(run, k, field))
        title.set_text(f"t = {run.frames['time'][k]:.1f}")
        return sc, title

    anim = animation.FuncAnimation(fig, update, frames=run.n_frames, blit=False)
    writer = animation.FFMpegWriter(fps=fps) if use_mp4 else animation.PillowWriter(fps=fps)
    anim.save(out, writer=writer, dpi=80)
    plt.close(fig)
    return out


def plot_all(h5_path, outdir=None, name=None):
    """The three PNG figures of a run file; returns their paths."""
    run = RunFile(h5_path)
    outdir = outdir or os.path.dirname(os.path.abspath(h5_path))
    name = name or os.path.splitext(os.path.basename(h5_path))[0]
    os.makedirs(outdir, exist_ok=True)
    return [
        plot_shapes(run, os.path.join(outdir, f"{name}_shapes.png")),
        plot_aspect_ratio(run, os.path.join(outdir, f"{name}_aspect_ratio.png")),
        plot_energy(run, os.path.join(outdir, f"{name}_energy.png")),
    ]
