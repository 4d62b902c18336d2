#!/usr/bin/env python3
"""The automatic linkage builder against the three it chooses between, and fastcluster: Ward,
centroid and median on three kinds of data, one Python process, 2 threads, seconds per call
(median of --repeat).

    PYTHONPATH=build/apps/python python3 perf/linkage_choice.py [--sizes 1000,4000] \
        [--dims 6,8,12,16] [--methods ward,centroid,median] [--kinds normal,blobs,curve] \
        [--repeat 5] [--matrix-max 10000] [--no-fastcluster]

The kinds of data are perf/linkage_data.py's. Each row: the builder agglo.automatic_builder
names and the k-d sample it weighed (fraction / crossover, from 3 to 16 coordinates),
fastcluster.linkage_vector, agglo's default, the k-d builder (parallel for Ward, heap
otherwise; up to 16 coordinates), builder="vector" and builder="matrix" (up to --matrix-max
points). The default must give the named builder's result bit for bit, and the k-d builder the
vector builder's (tie-free data).
"""
import argparse
import statistics
import sys
import time

import numpy as np

import agglo
from linkage_data import KINDS, make


def timed(call, repeat):
    seconds, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = call()
        seconds.append(time.perf_counter() - start)
    return statistics.median(seconds), result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", default="1000,4000")
    parser.add_argument("--dims", default="6,8,12,16")
    parser.add_argument("--methods", default="ward,centroid,median")
    parser.add_argument("--kinds", default=",".join(KINDS))
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--matrix-max", type=int, default=10000)
    parser.add_argument("--no-fastcluster", action="store_true")
    args = parser.parse_args()
    if not args.no_fastcluster:
        import fastcluster
    print("| kind | N | D | method | sample f / c | default | fastcluster s | default s | k-d s | vector s | matrix s "
          "| fastcluster / default |")
    print("|---|---:|---:|---|---:|---|---:|---:|---:|---:|---:|---:|")
    cell = lambda t: "-" if t is None else f"{t:.4f}"
    for kind in args.kinds.split(","):
        for n in map(int, args.sizes.split(",")):
            for d in map(int, args.dims.split(",")):
                x = make(kind, n, d)
                for method in args.methods.split(","):
                    choice = agglo.automatic_builder(x, method, threads=2)
                    sample = "-" if choice["kd_sample_fraction"] is None else \
                        f"{choice['kd_sample_fraction']:.2f} / {choice['kd_crossover']:.2f}"
                    run = lambda builder: (lambda: agglo.linkage(x, method, threads=2, builder=builder))
                    t_fast = None
                    if not args.no_fastcluster:
                        t_fast, _ = timed(lambda: fastcluster.linkage_vector(x, method), args.repeat)
                    t_auto, z = timed(run("auto"), args.repeat)
                    t_vec, z_vec = timed(run("vector"), args.repeat)
                    t_kd = t_mat = None
                    results = {"vector": z_vec}
                    if d <= 16:
                        t_kd, results["kd"] = timed(run("parallel" if method == "ward" else "heap"), args.repeat)
                        if not np.array_equal(results["kd"], z_vec):
                            sys.exit(f"{kind} N={n} D={d} {method}: the k-d and vector builders differ")
                    if n <= args.matrix_max:
                        t_mat, results["matrix"] = timed(run("matrix"), args.repeat)
                    named = "kd" if choice["builder"] not in ("vector", "matrix") else choice["builder"]
                    if named in results and not np.array_equal(z, results[named]):
                        sys.exit(f"{kind} N={n} D={d} {method}: the default differs from {choice['builder']}")
                    ratio = "-" if t_fast is None else f"{t_fast / t_auto:.2f}"
                    print(f"| {kind} | {n} | {d} | {method} | {sample} | {choice['builder']} | {cell(t_fast)} | "
                          f"{t_auto:.4f} | {cell(t_kd)} | {t_vec:.4f} | {cell(t_mat)} | {ratio} |", flush=True)


if __name__ == "__main__":
    main()
