#!/usr/bin/env python3
"""What two cores of this machine give: one 1-thread bench alone, two at once, one 2-thread bench.

Each round runs `vdwdrop-bench --steps K --repetitions 1` four ways:

- ``alone``: one 1-thread process;
- ``pair``: two 1-thread processes at once (as the paper grid's two workers run);
- ``threads``: one 2-thread process (the OpenMP defaults);
- ``threads_passive``: the same under OMP_WAIT_POLICY=passive, where a waiting thread sleeps, so
  that its CPU time counts work only.

It prints, per round and as medians, each way's particle-steps/s, wall time and CPU time
(user plus system), and the ratios ``pair_speedup`` (two processes' summed throughput over one alone: what
the cores allow), ``thread_speedup`` (2 threads over 1) and their quotient
``threads_over_pair``. ``pair_cpu_over_alone`` and ``threads_cpu_over_alone`` (passive) say how
much more CPU time the same work took when both cores were busy.

    scripts/two_core_ceiling.py [--bench build/cpp/bench/vdwdrop-bench] [--rounds 5] [--steps 2000]
                                [--particles 2500] [-- MORE BENCH OPTIONS, e.g. --index-order rows]
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import time


def cpu_seconds():
    """User plus system CPU time of the waited-for children (the sum is exact; its split is by ticks)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def launch(bench, threads, steps, particles, extra, passive=False):
    env = dict(os.environ)
    if passive:
        env["OMP_WAIT_POLICY"] = "passive"
    cmd = [bench, "--threads", str(threads), "--steps", str(steps), "--repetitions", "1", "--particles", str(particles), *extra]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, text=True)


def finish(procs):
    """Wait for the processes; return their bench JSON and CPU time."""
    before = cpu_seconds()
    texts = [p.communicate()[0] for p in procs]
    for p in procs:
        if p.returncode:
            raise SystemExit(f"two_core_ceiling: {' '.join(p.args)} exited with {p.returncode}")
    return [json.loads(t) for t in texts], cpu_seconds() - before


def run_way(bench, way, steps, particles, extra):
    t0 = time.perf_counter()
    if way == "alone":
        procs = [launch(bench, 1, steps, particles, extra)]
    elif way == "pair":
        procs = [launch(bench, 1, steps, particles, extra), launch(bench, 1, steps, particles, extra)]
    else:
        procs = [launch(bench, 2, steps, particles, extra, passive=way == "threads_passive")]
    outs, cpu = finish(procs)
    wall = time.perf_counter() - t0
    return {"particle_steps_per_second": sum(o["particle_steps_per_second"] for o in outs),
            "wall_s": wall, "cpu_s": cpu}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/cpp/bench/vdwdrop-bench")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--particles", type=int, default=2500)
    ap.add_argument("bench_options", nargs="*", help="more vdwdrop-bench options, after --")
    a = ap.parse_args()
    for name in ("rounds", "steps", "particles"):
        if getattr(a, name) < 1:
            ap.error(f"--{name} needs an integer >= 1, got {getattr(a, name)}")
    if not os.access(a.bench, os.X_OK):
        ap.error(f"--bench: no executable at {a.bench} (make cpp builds it)")
    rows = []
    for r in range(a.rounds):
        ways = {w: run_way(a.bench, w, a.steps, a.particles, a.bench_options) for w in ("alone", "pair", "threads", "threads_passive")}
        alone = ways["alone"]
        row = {
            "round": r + 1,
            **{f"{w}_{k}": v for w, d in ways.items() for k, v in d.items()},
            "pair_speedup": ways["pair"]["particle_steps_per_second"] / alone["particle_steps_per_second"],
            "thread_speedup": ways["threads"]["particle_steps_per_second"] / alone["particle_steps_per_second"],
            # The same work's CPU time with both cores busy, over one process alone (the pair did it twice).
            "pair_cpu_over_alone": ways["pair"]["cpu_s"] / (2 * alone["cpu_s"]),
            "threads_cpu_over_alone": ways["threads_passive"]["cpu_s"] / alone["cpu_s"],
        }
        row["threads_over_pair"] = row["thread_speedup"] / row["pair_speedup"]
        rows.append(row)
        print(json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in row.items()}), flush=True)
    keys = ["pair_speedup", "thread_speedup", "threads_over_pair", "pair_cpu_over_alone", "threads_cpu_over_alone",
            "alone_particle_steps_per_second", "threads_particle_steps_per_second"]
    print(json.dumps({"median": {k: round(statistics.median(r[k] for r in rows), 4) for k in keys},
                      "rounds": a.rounds, "steps": a.steps, "particles": a.particles,
                      "bench_options": a.bench_options}))


if __name__ == "__main__":
    main()
