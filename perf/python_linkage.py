#!/usr/bin/env python3
"""Whole linkage calls side by side in one Python process: agglo.linkage against fastcluster
and scipy.cluster.hierarchy.linkage on the same points, median of --repeat runs each.

    PYTHONPATH=build/apps/python python3 perf/python_linkage.py --sizes 1000,10000 \
        --dims 2,3,8,32,128 --methods single,complete,average,weighted,centroid,median,ward \
        [--kinds normal,blobs,curve] [--sklearn] [--threads 2] [--repeat 5] [--scipy-max 10000] \
        [--matrix-max 20000] [--csv out.csv] [--memory]

The kinds of data are perf/linkage_data.py's (standard normal by default). --sklearn adds
scikit-learn's AgglomerativeClustering(linkage=method).fit against agglo's estimator, for the
methods scikit-learn has.

For observation vectors fastcluster's linkage_vector runs where it has the method (single,
centroid, median, ward: O(N) memory, O(N^2) time, skipped above --fastcluster-max points), its
linkage (the O(N^2) matrix) otherwise; SciPy always computes pdist first. A library is skipped
where the call would need the condensed matrix of more than --matrix-max points (N^2/2 doubles:
1.6 GB at 20,000), and SciPy above --scipy-max points.
Every agglo result is checked against fastcluster's (same clusters, heights to 1e-9); the check
reads the last timed call's result (the same bytes every call), so a call runs --repeat times.
Prints one table row per (kind, method, N, D): seconds per call and the ratios. --memory
instead runs each library's call once in a fresh process and prints the growth of its peak
resident memory over the input's (ru_maxrss), in MiB.
"""
import argparse
import csv
import resource
import statistics
import subprocess
import sys
import time

import fastcluster
import numpy as np
import scipy
import scipy.cluster.hierarchy as sch

import agglo
from linkage_data import KINDS, make

VECTOR_METHODS = ("single", "centroid", "median", "ward")
SKLEARN_METHODS = ("ward", "complete", "average", "single")


def agglo_on_points(method, d):
    """agglo's automatic choice needs no matrix for single linkage (Boruvka or Prim on the
    points) and, beyond 16384 points or up to 48 coordinates, for Ward, centroid and median (the
    k-d builders or the centroid builder, chosen from a sample of the data)."""
    return method in VECTOR_METHODS


def fits(library, method, n, d, args):
    """Whether `library` runs (method, n, d) within --matrix-max and --scipy-max."""
    if library == "scipy":
        return n <= min(args.scipy_max, args.matrix_max)
    if library == "fastcluster" and method in VECTOR_METHODS:
        return n <= args.fastcluster_max
    return n <= args.matrix_max or (library == "agglo" and agglo_on_points(method, d))


def clusters(z):
    """Height of each cluster, the cluster named by the sum of random 64-bit labels of its
    elements (O(N) memory even for the deep trees of single linkage)."""
    n = len(z) + 1
    label = list(np.random.default_rng(0).integers(0, 2**63, size=n, dtype=np.uint64).tolist())
    out = {}
    for a, b, h, _ in z:
        label.append((label[int(a)] + label[int(b)]) % 2**64)
        out[label[-1]] = h
    return out


def check_same(z, reference, what):
    mine, theirs = clusters(z), clusters(reference)
    if mine.keys() != theirs.keys():
        sys.exit(f"{what}: agglo's clusters differ from fastcluster's")
    worst = max(abs(mine[c] - h) / max(abs(h), 1e-300) for c, h in theirs.items())
    if worst > 1e-9:
        sys.exit(f"{what}: heights differ by {worst:.2e} relative")


def peak_growth_mib(library, method, n, d, seed, threads):
    """Peak resident memory a fresh process adds while it runs one call, beyond the input's."""
    child = f"""
import resource, numpy as np, sys
sys.path[:0] = {sys.path!r}
x = np.random.default_rng({seed}).standard_normal(({n}, {d}))
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
if {library!r} == "agglo":
    import agglo; agglo.linkage(x, {method!r}, threads={threads!r})
elif {library!r} == "fastcluster":
    import fastcluster
    (fastcluster.linkage_vector if {method!r} in {VECTOR_METHODS!r} else fastcluster.linkage)(x, {method!r})
else:
    import scipy.cluster.hierarchy as sch; sch.linkage(x, {method!r})
print((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024)
"""
    out = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, check=True)
    return float(out.stdout)


def timed(call, repeat):
    seconds = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = call()
        seconds.append(time.perf_counter() - start)
    return statistics.median(seconds), result


def measure(kind, method, n, d, args):
    """One table row: every library's median call on the same points, agglo checked."""
    x = make(kind, n, d, args.seed)
    vector = method in VECTOR_METHODS
    fast_call = (lambda: fastcluster.linkage_vector(x, method)) if vector else \
        (lambda: fastcluster.linkage(x, method))
    t_agglo = t_fast = t_scipy = t_sk = t_sk_agglo = z_fast = None
    if fits("fastcluster", method, n, d, args):
        t_fast, z_fast = timed(fast_call, args.repeat)
    if fits("agglo", method, n, d, args):
        t_agglo, z = timed(lambda: agglo.linkage(x, method, threads=args.threads), args.repeat)
        if z_fast is not None:
            check_same(z, z_fast, f"{kind} {method} N={n} D={d}")
    if fits("scipy", method, n, d, args):
        t_scipy, _ = timed(lambda: sch.linkage(x, method), args.repeat)
    if args.sklearn and method in SKLEARN_METHODS and fits("scipy", method, n, d, args):
        import sklearn.cluster
        t_sk, _ = timed(lambda: sklearn.cluster.AgglomerativeClustering(linkage=method).fit(x), args.repeat)
        t_sk_agglo, _ = timed(lambda: agglo.AgglomerativeClustering(linkage=method, threads=args.threads).fit(x),
                              args.repeat)
    fmt = lambda t: "-" if t is None else f"{t:.4f}"
    ratio = lambda t, base=t_agglo: "-" if t is None or base is None else f"{t / base:.2f}"
    cells = [kind, method, str(n), str(d), fmt(t_agglo), fmt(t_fast), fmt(t_scipy), ratio(t_fast), ratio(t_scipy)]
    if args.sklearn:
        cells += [fmt(t_sk), ratio(t_sk, t_sk_agglo)]
    print("| " + " | ".join(cells) + " |", flush=True)
    return {"kind": kind, "method": method, "n": n, "d": d, "agglo_s": t_agglo, "fastcluster_s": t_fast,
            "scipy_s": t_scipy, "sklearn_s": t_sk, "agglo_estimator_s": t_sk_agglo}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", default="1000,10000")
    parser.add_argument("--dims", default="2,3,8,32,128")
    parser.add_argument("--methods", default=",".join(agglo.METHODS))
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--scipy-max", type=int, default=10000)
    parser.add_argument("--matrix-max", type=int, default=20000)
    parser.add_argument("--fastcluster-max", type=int, default=200000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--kinds", default="normal", help="comma-separated, of " + ", ".join(KINDS))
    parser.add_argument("--sklearn", action="store_true",
                        help="also time scikit-learn's AgglomerativeClustering against agglo's (ward, "
                             "complete, average, single), up to --scipy-max points")
    parser.add_argument("--csv")
    parser.add_argument("--memory", action="store_true")
    args = parser.parse_args()
    if args.memory:
        print("| method | N | D | agglo MiB | fastcluster MiB | SciPy MiB |")
        print("|---|---:|---:|---:|---:|---:|")
        for method in args.methods.split(","):
            for n in map(int, args.sizes.split(",")):
                for d in map(int, args.dims.split(",")):
                    cells = []
                    for library in ("agglo", "fastcluster", "scipy"):
                        cells.append(f"{peak_growth_mib(library, method, n, d, args.seed, args.threads):.0f}"
                                     if fits(library, method, n, d, args) else "-")
                    print(f"| {method} | {n} | {d} | " + " | ".join(cells) + " |", flush=True)
        return
    print(f"# numpy {np.__version__}, scipy {scipy.__version__}, fastcluster {fastcluster.__version__}, "
          f"agglo threads={args.threads or 'all'}, median of {args.repeat}")
    sk = ["scikit-learn s", "scikit-learn / agglo"] if args.sklearn else []
    header = ["kind", "method", "N", "D", "agglo s", "fastcluster s", "SciPy s", "fastcluster / agglo",
              "SciPy / agglo"] + sk
    print("| " + " | ".join(header) + " |")
    print("|---|---|" + "---:|" * (len(header) - 2))
    rows = []
    for kind in args.kinds.split(","):
        for method in args.methods.split(","):
            for n in map(int, args.sizes.split(",")):
                for d in map(int, args.dims.split(",")):
                    rows.append(measure(kind, method, n, d, args))
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
