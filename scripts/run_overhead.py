"""Share of a default run's free-oscillation wall time that goes to anything but the steps.

    .venv/bin/python scripts/run_overhead.py [--t-end 50] [--threads 1] [--set KEY=VALUE ...]

Starts from the equilibrium drop of the default configuration (cached, or equilibrated once), shears
it, and times the same free run twice from the same state: as `vdwdrop run` does it (time-series
samples every experiment.sample_every steps, frames every experiment.frame_every, checkpoints every
output.checkpoint_every, all written to a run file) and as bare Integrator.run calls over the same
steps. Prints both wall times and the overhead share; best of --repetitions each. The two timings
are seconds apart, and this machine's speed drifts by more than the overhead between them, so the
script also times the run's own Integrator.run calls and prints the share of the run's wall time
spent outside them: the overhead measured within one run.
"""

import argparse
import tempfile
import time
from pathlib import Path

import vdwdrop
from vdwdrop import config, experiment
from vdwdrop.experiment import equilibrate, oscillate
from vdwdrop.io import RunWriter


class TimedIntegrator(vdwdrop.Integrator):
    """The Integrator with the wall time of its run calls summed (in `inside`)."""

    inside = 0.0

    def run(self, steps):
        t0 = time.perf_counter()
        out = super().run(steps)
        TimedIntegrator.inside += time.perf_counter() - t0
        return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=50.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repetitions", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="another configuration key (repeatable)")
    args = ap.parse_args()
    vdwdrop.set_num_threads(args.threads)
    cfg = config.load_config(None, [f"experiment.t_end={args.t_end}", "output.plots=false", *args.set])
    eq, _ = equilibrate(cfg, progress=False)
    full, bare, outside = [], [], []
    for _ in range(args.repetitions):
        with tempfile.TemporaryDirectory() as tmp:
            drop = eq.copy()
            drop.deform(cfg["experiment"]["aspect_ratio"])
            with RunWriter(Path(tmp) / "run.h5", config.to_toml(cfg), cfg, len(drop)) as w:
                TimedIntegrator.inside = 0.0
                experiment.Integrator, plain = TimedIntegrator, experiment.Integrator
                try:
                    t0 = time.perf_counter()
                    res = oscillate(drop, cfg, writer=w, checkpoint_path=Path(tmp) / "checkpoint.h5")
                    full.append(time.perf_counter() - t0)
                finally:
                    experiment.Integrator = plain
                outside.append((full[-1] - TimedIntegrator.inside) / full[-1])
            steps = res.integrator.step_count
        drop = eq.copy()
        drop.deform(cfg["experiment"]["aspect_ratio"])
        integ = vdwdrop.Integrator(drop, **config.integrator_kwargs(cfg))
        t0 = time.perf_counter()
        integ.run(steps)
        bare.append(time.perf_counter() - t0)
    f, b = min(full), min(bare)
    print(f"{steps} steps, {len(eq)} particles, {args.threads} thread(s): as a run {f:.2f} s, bare steps {b:.2f} s, "
          f"overhead {100 * (f - b) / f:.1f} % of the run; within the run, outside Integrator.run: "
          f"{100 * min(outside):.1f}-{100 * max(outside):.1f} %")


if __name__ == "__main__":
    main()
