#!/usr/bin/env python3
"""Clustered points as a CSV file for `agglo cluster` and `agglo time`: K Gaussian blobs in D
dimensions, blob centres uniform in [0, 100)^D, per-blob spread uniform in [1, 5), N points in
all, seeded (the same arguments give the same file on every machine: Python's random module).

Usage: perf/make_points.py N D K SEED OUT.csv
"""

import random
import sys


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__.strip())
    n, d, k, seed = (int(v) for v in sys.argv[1:5])
    rng = random.Random(seed)
    blobs = [([rng.uniform(0, 100) for _ in range(d)], rng.uniform(1, 5)) for _ in range(k)]
    with open(sys.argv[5], "w") as out:
        for _ in range(n):
            centre, spread = blobs[rng.randrange(k)]
            out.write(",".join("%.6f" % rng.gauss(c, spread) for c in centre) + "\n")


if __name__ == "__main__":
    main()
