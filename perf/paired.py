#!/usr/bin/env python3
"""Before/after timing of two builds of agglo, interleaved on one machine.

Runs each benchmark of both builds in turn, BASE then NEW in odd rounds and NEW then BASE in
even ones, so that a change in the machine's load falls on both alike; prints per benchmark the
median over every repetition of every round on each side and the ratio NEW / BASE.

  google BENCH FILTER...  one Google Benchmark program (perf/agglo_bench_builders or
                          perf/agglo_bench_parallel), one run per FILTER and side per round; the
                          samples are the program's repetitions (real time, ms), or the median
                          of each run where the program reports aggregates only
  bvh SCENE...            perf/agglo_bench_bvh, one run per scene and side per round; the
                          samples are the per-run medians of every build column (ms)

Usage: python3 perf/paired.py BASE_BUILD NEW_BUILD [--rounds R] [--reps N] google BENCH FILTER...
       python3 perf/paired.py BASE_BUILD NEW_BUILD [--rounds R] [--reps N] bvh SCENE...
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def google_samples(binary, benchmark_filter):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        subprocess.run([binary, f"--benchmark_filter={benchmark_filter}", f"--benchmark_out={out.name}",
                        "--benchmark_out_format=json"], check=True, stdout=subprocess.DEVNULL)
        data = json.load(open(out.name))
    # Each repetition where the program reports them, else (ReportAggregatesOnly) its median.
    runs = [b for b in data["benchmarks"] if b.get("run_type") != "aggregate"]
    if not runs:
        runs = [b for b in data["benchmarks"] if b.get("aggregate_name") == "median"]
    samples = {}
    for b in runs:
        scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
        samples.setdefault(b["run_name"], []).append(b["real_time"] * scale)
    return samples


def bvh_samples(binary, scene, reps, extra):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        subprocess.run([binary, scene, "--reps", str(reps), "--json", out.name, *extra], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        rows = [json.loads(line) for line in open(out.name) if line.strip()]
    samples = {}
    for row in rows:
        for column, ms in row["build_ms"].items():
            if ms is not None:
                samples.setdefault(f"{os.path.basename(row['scene'])} {column}", []).append(ms)
    return samples


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("base")
    parser.add_argument("new")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--reps", type=int, default=5, help="repetitions per agglo_bench_bvh run")
    parser.add_argument("--bvh-args", default="", help="more agglo_bench_bvh options, e.g. '--width 16 --height 16'")
    parser.add_argument("kind", choices=["google", "bvh"])
    parser.add_argument("args", nargs="+")
    a = parser.parse_args()

    if a.kind == "google":
        bench, items = a.args[0], a.args[1:]
        run = lambda build, item: google_samples(os.path.join(build, "perf", bench), item)
    else:
        items = a.args
        run = lambda build, item: bvh_samples(os.path.join(build, "perf", "agglo_bench_bvh"), item, a.reps,
                                              a.bvh_args.split())

    pooled, round_ratios = {}, {}
    for item in items:
        for r in range(a.rounds):
            order = [("base", a.base), ("new", a.new)]
            if r % 2:
                order.reverse()
            this_round = {}
            for side, build in order:
                for name, values in run(build, item).items():
                    pooled.setdefault(name, {"base": [], "new": []})[side] += values
                    this_round.setdefault(name, {})[side] = statistics.median(values)
            for name, sides in this_round.items():
                if len(sides) == 2:
                    round_ratios.setdefault(name, []).append(sides["new"] / sides["base"])
            print(f"done: {item}, round {r + 1}", file=sys.stderr, flush=True)

    # The ratio of the pooled medians, and the median of the per-round ratios (each of two runs
    # back to back, so slow drifts of the machine cancel), with their range.
    print("| benchmark | samples per side | base median ms | new median ms | new / base | median of round ratios (range) |")
    print("|---|---:|---:|---:|---:|---|")
    for name, sides in pooled.items():
        if not sides["base"] or not sides["new"]:
            continue
        b, n = statistics.median(sides["base"]), statistics.median(sides["new"])
        ratios = round_ratios.get(name, [])
        per_round = f"{statistics.median(ratios):.3f} ({min(ratios):.3f}-{max(ratios):.3f})" if ratios else "-"
        print(f"| {name} | {len(sides['base'])} | {b:.2f} | {n:.2f} | {n / b:.3f} | {per_round} |")


if __name__ == "__main__":
    main()
