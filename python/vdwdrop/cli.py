"""The vdwdrop command line: run, analyze, plot, info, config."""

from __future__ import annotations

import argparse
import math
import os
import sys

__all__ = ["main"]


def _cmd_run(args):
    import signal

    from .config import ConfigError, default_config, load_config
    from .runner import run_experiment

    if args.resume:
        if args.config or args.set or args.initial:
            raise ConfigError("--resume continues a run with its stored configuration; give no CONFIG, --set or --initial")
        cfg = default_config()
        outdir = args.resume
    else:
        cfg = load_config(args.config, args.set or [])
        outdir = args.output
    if args.threads is not None:
        cfg["output"]["threads"] = args.threads
    received = []

    def on_signal(signum, frame):
        received.append(signum)

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        out = run_experiment(cfg, outdir, progress=not args.quiet, log=(lambda *a: None) if args.quiet else print,
                             stop=lambda: bool(received), resume=bool(args.resume), initial=args.initial)
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
    if out["status"] == "interrupted":
        print(f"vdwdrop run: stopped by signal at t = {out['time']:.2f}; {out['h5']} is closed and valid, "
              f"checkpoint {out['checkpoint']}.\nresume with: vdwdrop run --resume {outdir}", file=sys.stderr)
        return 128 + received[0] if received else 130
    print(out["summary"])
    print(f"wrote: {', '.join(out['files'])}")
    return 0


def _cmd_analyze(args):
    from .io import RunFile
    from .runner import analyze_run, summary_text

    res = analyze_run(args.file, write=not args.no_write and args.t_max is None, t_max=args.t_max)
    print(summary_text(res, RunFile(args.file)))
    return 0


def _cmd_plot(args):
    from .io import RunFile
    from .plots import animate, plot_all

    files = plot_all(args.file, args.output)
    if args.animate:
        base = os.path.join(args.output, os.path.splitext(os.path.basename(args.file))[0]) if args.output else None
        files.append(animate(RunFile(args.file), base, field=args.field))
    print("wrote: " + ", ".join(files))
    return 0


def _cmd_info(args):
    from .io import RunFile

    run = RunFile(args.file)
    a = run.attrs
    ts = run.timeseries
    print(f"{run.path}: {a.get('schema')} written by vdwdrop {a.get('vdwdrop_version')} ({a.get('writer', 'python')})")
    print(f"  status {a.get('status')}, started {a.get('started')}, finished {a.get('finished') or '-'}")
    print(f"  git {a.get('git_commit') or 'unknown'}, {a.get('compiler')}, threads {a.get('threads')}")
    print(f"  flags {a.get('flags')}, pair arithmetic {a.get('pair_lanes', 'unknown')}")
    n = run.frames['positions'].shape[1] if run.n_frames else (len(run.equilibrium.get('mass', [])) or '?')
    t = ts.get("time", [])
    print(f"  particles {n}, samples {len(t)}" + (f" (t = {t[0]:.3g} .. {t[-1]:.3g})" if len(t) else ""))
    print(f"  frames {run.n_frames}, timeseries: {', '.join(sorted(ts))}")
    if run.analysis:
        shown = {k: v for k, v in run.analysis.items() if isinstance(v, (int, float)) and math.isfinite(v)}
        print("  analysis: " + ", ".join(f"{k}={v:.4g}" for k, v in sorted(shown.items())))
    return 0


def _cmd_sweep(args):
    from .sweep import run_sweep

    out = run_sweep(args.file, args.output, workers=args.workers, scheduler=args.scheduler, progress=not args.quiet)
    failed = [r for r in out["rows"] if r["status"] == "failed"]
    print(f"{len(out['rows'])} runs, {len(failed)} failed; table: {out['csv']}, {out['h5']}")
    return 1 if failed else 0


def _cmd_paper(args):
    from .paper import reproduce

    report = reproduce(args.output, quick=args.quick, workers=args.workers)
    print(f"report: {report}")
    return 0


def _cmd_config(args):
    from .config import config_markdown, default_config, load_config, to_toml

    if args.markdown:
        print(config_markdown())
    else:
        cfg = load_config(args.config, args.set or []) if (args.config or args.set) else default_config()
        print(to_toml(cfg), end="")
    return 0


def build_parser():
    p = argparse.ArgumentParser(prog="vdwdrop", description="Modified SPH simulation of oscillating 2D van der Waals drops.")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="equilibrate, shear and oscillate a drop; write HDF5, XDMF, plots and a summary",
                       description="Run the drop experiment. Defaults are the paper's flagship case "
                                   "(hyperbolic kernel, lambda = 4, eta = 1, 2500 particles, t = 400).")
    r.add_argument("config", nargs="?", help="TOML configuration (see `vdwdrop config` and docs/config.md)")
    r.add_argument("--set", action="append", metavar="KEY=VALUE", help="override one key, e.g. model.eta=0.1 (repeatable)")
    r.add_argument("-o", "--output", default="out", help="output directory (default: out)")
    r.add_argument("--threads", type=int, help="OpenMP threads")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    r.add_argument("--resume", metavar="OUTDIR", help="continue the run in OUTDIR from its last checkpoint")
    r.add_argument("--initial", metavar="RUN.h5",
                   help="start from the equilibrium drop stored in this run file instead of equilibrating "
                        "(same drop, other model or experiment settings: a time-step study, another eta); "
                        "the drop.* settings must be those of the run that made it")
    r.set_defaults(func=_cmd_run)

    a = sub.add_parser("analyze", help="fit lambda(t) of a run file and print the summary")
    a.add_argument("file", help="RUN.h5")
    a.add_argument("--no-write", action="store_true", help="do not store the results in the file")
    a.add_argument("--t-max", type=float, default=None, metavar="T",
                   help="fit lambda(t) only up to time T of the free run (> 0); the file's /analysis keeps the full fit")
    a.set_defaults(func=_cmd_analyze)

    pl = sub.add_parser("plot", help="drop shapes, lambda(t) with its fit and the energy budget as PNG")
    pl.add_argument("file", help="RUN.h5")
    pl.add_argument("-o", "--output", help="directory for the figures (default: beside the file)")
    pl.add_argument("--animate", action="store_true", help="also write an animation (MP4 with ffmpeg, else GIF)")
    pl.add_argument("--field", default="temperature", choices=["temperature", "density", "speed"],
                    help="particle colour in the animation")
    pl.set_defaults(func=_cmd_plot)

    i = sub.add_parser("info", help="what a run file holds and how it was made")
    i.add_argument("file", help="RUN.h5")
    i.set_defaults(func=_cmd_info)

    sw = sub.add_parser("sweep", help="run a grid or list of runs over config keys; one table of results",
                        description="Run the sweep of SWEEP.toml (see vdwdrop.sweep) in parallel processes, or "
                                    "on a Dask distributed cluster with --scheduler. Completed runs are skipped.")
    sw.add_argument("file", help="SWEEP.toml")
    sw.add_argument("-o", "--output", default="sweep", help="output directory (default: sweep)")
    sw.add_argument("--workers", type=int, help="local worker processes (default: one per core, at most one per run)")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address, e.g. tcp://127.0.0.1:8786")
    sw.add_argument("-q", "--quiet", action="store_true")
    sw.set_defaults(func=_cmd_sweep)

    pp = sub.add_parser("paper", help="regenerate the paper's results and check its claims (REPORT.md)")
    pp.add_argument("-o", "--output", default="paper", help="output directory (default: paper)")
    pp.add_argument("--quick", action="store_true", help="reduced version: 400 particles, t = 150 (minutes)")
    pp.add_argument("--workers", type=int, help="local worker processes")
    pp.set_defaults(func=_cmd_paper)

    c = sub.add_parser("config", help="print the resolved configuration as TOML (or the reference as Markdown)")
    c.add_argument("config", nargs="?")
    c.add_argument("--set", action="append", metavar="KEY=VALUE")
    c.add_argument("--markdown", action="store_true", help="print docs/config.md")
    c.set_defaults(func=_cmd_config)
    return p


def _is_entry_point() -> bool:
    """True when this process is the `vdwdrop` command (python -m vdwdrop or the script)."""
    main_mod = sys.modules.get("__main__")
    spec = getattr(main_mod, "__spec__", None)
    return (spec is not None and spec.name.startswith("vdwdrop")) or os.path.basename(sys.argv[0]) == "vdwdrop"


def main(argv=None) -> int:
    from ._core import NumericalError
    from .checkpoint import CheckpointError
    from .config import ConfigError
    from .experiment import Interrupted
    from .io import RunFileError, RunWriteError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except Interrupted as err:
        print(f"vdwdrop {args.command}: {err}", file=sys.stderr)
        return 130
    except (ConfigError, RunFileError, CheckpointError) as err:
        print(f"vdwdrop {args.command}: error: {err}", file=sys.stderr)
        return 2
    except ValueError as err:
        print(f"vdwdrop {args.command}: error: {err}", file=sys.stderr)
        return 2
    except NumericalError as err:
        outdir = (getattr(args, "resume", None) or getattr(args, "output", None)) if args.command == "run" else None
        ck = os.path.join(outdir, "checkpoint.h5") if outdir else ""
        where = f"; the last good checkpoint is {ck} (vdwdrop run --resume {outdir})" if ck and os.path.exists(ck) else ""
        print(f"vdwdrop {args.command}: numerical failure: {err}{where}", file=sys.stderr)
        return 3
    except OSError as err:
        print(f"vdwdrop {args.command}: cannot write output: {err}; the last good checkpoint is kept "
              f"(vdwdrop run --resume DIR once there is space)", file=sys.stderr)
        if isinstance(err, RunWriteError) and __name__ != "__main__" and _is_entry_point():
            # HDF5 cannot close a file whose writes failed and may crash trying at interpreter exit
            sys.stderr.flush()
            sys.stdout.flush()
            os._exit(4)
        return 4
    except KeyboardInterrupt:
        print(f"vdwdrop {args.command}: interrupted", file=sys.stderr)
        return 130
