#!/usr/bin/env python3
"""Compare vdwdrop-bench builds in alternating rounds: per build, the minimum and the median of
seconds per step (the machines' speed drifts by 20-50 % between minutes, so one round of each
says little; bench/README.md).

    scripts/bench_compare.py OLD_BENCH NEW_BENCH --rounds 10 -- --threads 1 --steps 200

Copy a build's build/cpp/bench/vdwdrop-bench aside before changing it to keep it as OLD_BENCH.
"""
import argparse
import json
import statistics
import subprocess
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("benches", nargs="+", help="vdwdrop-bench executables")
    parser.add_argument("--rounds", type=int, default=10, help="rounds; each runs every build once (default 10)")
    argv = sys.argv[1:]
    split = argv.index("--") if "--" in argv else len(argv)
    args = parser.parse_args(argv[:split])
    bench_args = argv[split + 1 :]  # after --: arguments for every bench
    if args.rounds < 1:
        parser.error("--rounds must be at least 1")
    times = {b: [] for b in args.benches}
    for r in range(args.rounds):
        for b in args.benches:
            out = subprocess.run([b, *bench_args], check=True, capture_output=True, text=True).stdout
            times[b].append(json.loads(out.strip().splitlines()[-1])["seconds_per_step"])
        print(f"round {r + 1}: " + "  ".join(f"{1e3 * times[b][-1]:.3f}" for b in args.benches), file=sys.stderr)
    base = statistics.median(times[args.benches[0]])
    print("| build | ms per step, min | median | median over the first |")
    print("|---|---|---|---|")
    for b in args.benches:
        med = statistics.median(times[b])
        print(f"| {b} | {1e3 * min(times[b]):.3f} | {1e3 * med:.3f} | {med / base:.3f} |")


if __name__ == "__main__":
    main()
