#!/usr/bin/env python3
"""Ratios of medians from one run of agglo_bench_parallel (--benchmark_format=json).

Prints, per input, the median wall time of the sequential locally-ordered builder and of the
parallel one at each thread count, the speedup of T threads over 1 thread, and parallel-1T
over sequential; the parallel builder's 2T/1T with the volume and Ward metrics; and, where
the run has it, the machine's ceiling: the sequential builder on the two halves of the input
one after the other and at once (bm_ceiling); and Ward on normal points, the spatial parts against
the chain rounds (bm_normal_ward_d*). Usage: python3 perf/parallel_ratios.py RESULT.json
"""
import json
import re
import sys


def medians(path):
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        name = b["run_name"]
        w = re.match(r"bm_normal_ward_d(\d+)/N:(\d+)/threads:(\d+)/rounds:(\d)", name)
        if w:
            dim, n, threads, rounds = (int(g) for g in w.groups())
            out[(n, ("ward", dim, rounds), threads)] = b["real_time"]
            continue
        m = re.match(r"bm_(sequential|parallel|ceiling|metric_volume|metric_ward)/N:(\d+)(?:/threads:(\d+))?", name)
        if not m:
            continue
        kind, n, threads = m.group(1), int(m.group(2)), int(m.group(3) or 1)
        out[(n, kind, threads)] = b["real_time"]
    return out


def main():
    med = medians(sys.argv[1])
    sizes = sorted({k[0] for k in med if k[1] in ("sequential", "parallel")})
    print("| input | sequential ms | parallel 1T ms | 2T ms | 4T ms | 2T/1T speedup | 4T/1T speedup | parallel 1T / sequential |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for n in sizes:
        seq = med.get((n, "sequential", 1))
        p = {t: med.get((n, "parallel", t)) for t in (1, 2, 4)}
        name = "default scene" if n == 0 else f"random {n:,}"
        cell = lambda v: f"{v:.1f}" if v else "-"
        ratio = lambda a, b: f"{a / b:.2f}x" if a and b else "-"
        print(f"| {name} | {cell(seq)} | {cell(p[1])} | {cell(p[2])} | {cell(p[4])} | "
              f"{ratio(p[1], p[2])} | {ratio(p[1], p[4])} | {ratio(p[1], seq)} |")
    metrics = sorted({(k[1], k[0]) for k in med if isinstance(k[1], str) and k[1].startswith("metric_")})
    if metrics:
        print("\n| parallel builder, other metrics | parallel 1T ms | 2T ms | 2T/1T speedup |")
        print("|---|---:|---:|---:|")
        for kind, n in metrics:
            one, two = med.get((n, kind, 1)), med.get((n, kind, 2))
            if one and two:
                print(f"| {kind[len('metric_'):]}, random {n:,} | {one:.1f} | {two:.1f} | {one / two:.2f}x |")
    ward = {k: v for k, v in med.items() if isinstance(k[1], tuple)}
    if ward:
        print("\n| Ward, normal points | one chain, 1T ms | parts 2T ms | rounds 2T ms | rounds / parts | "
              "parts 2T/1T | rounds 2T/1T |")
        print("|---|---:|---:|---:|---:|---:|---:|")
        for n, dim in sorted({(k[0], k[1][1]) for k in ward}):
            one = ward.get((n, ("ward", dim, 0), 1))
            parts, rounds = ward.get((n, ("ward", dim, 0), 2)), ward.get((n, ("ward", dim, 1), 2))
            cell = lambda v: f"{v:.1f}" if v else "-"
            ratio = lambda a, b: f"{a / b:.2f}" if a and b else "-"
            print(f"| {n:,} in {dim} coordinates | {cell(one)} | {cell(parts)} | {cell(rounds)} | "
                  f"{ratio(rounds, parts)} | {ratio(one, parts)} | {ratio(one, rounds)} |")
    for n in sorted({k[0] for k in med if k[1] == "ceiling"}):
        one, two = med.get((n, "ceiling", 1)), med.get((n, "ceiling", 2))
        if one and two:
            print(f"\nMachine ceiling at {n:,} (two independent halves): 1T {one:.1f} ms, 2T {two:.1f} ms, "
                  f"2T/1T {one / two:.2f}x")


if __name__ == "__main__":
    main()
