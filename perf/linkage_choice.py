#!/usr/bin/env python3
"""The automatic linkage builder against the two it chooses between, and fastcluster: Ward,
centroid and median on three kinds of data in 6 to 16 coordinates, one Python process, 2
threads, seconds per call (median of --repeat).

    PYTHONPATH=build/apps/python python3 perf/linkage_choice.py [--sizes 1000,4000] \
        [--dims 6,8,12,16] [--methods ward,centroid,median] [--repeat 5]

The kinds of data are perf/linkage_data.py's. Each row: fastcluster.linkage_vector, agglo's default, the k-d builder (parallel for
Ward, heap otherwise) and builder="vector"; the default must give the other two's result.
"""
import argparse
import statistics
import sys
import time

import fastcluster
import numpy as np

import agglo
from linkage_data import make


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
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print("| kind | N | D | method | fastcluster s | default s | k-d s | vector s | fastcluster / default |")
    print("|---|---:|---:|---|---:|---:|---:|---:|---:|")
    for kind in ("normal", "blobs", "curve"):
        for n in map(int, args.sizes.split(",")):
            for d in map(int, args.dims.split(",")):
                x = make(kind, n, d)
                for method in args.methods.split(","):
                    kd = "parallel" if method == "ward" else "heap"
                    t_fast, _ = timed(lambda: fastcluster.linkage_vector(x, method), args.repeat)
                    t_auto, z = timed(lambda: agglo.linkage(x, method, threads=2), args.repeat)
                    t_kd, z_kd = timed(lambda: agglo.linkage(x, method, threads=2, builder=kd), args.repeat)
                    t_vec, z_vec = timed(lambda: agglo.linkage(x, method, threads=2, builder="vector"), args.repeat)
                    if not (np.array_equal(z, z_kd) and np.array_equal(z, z_vec)):
                        sys.exit(f"{kind} N={n} D={d} {method}: the builders' results differ")
                    print(f"| {kind} | {n} | {d} | {method} | {t_fast:.4f} | {t_auto:.4f} | {t_kd:.4f} | "
                          f"{t_vec:.4f} | {t_fast / t_auto:.2f} |", flush=True)


if __name__ == "__main__":
    main()
