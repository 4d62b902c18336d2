"""The three kinds of observation vectors the linkage reports run on, seeded (numpy's default
generator): the same arguments give the same array on every machine.

normal: standard normal. blobs: ten blobs, centres uniform in [-10, 10)^D, spread 1. curve: a
3-dimensional curved manifold (z uniform in [-1, 1)^m, m = min(D, 3); its features z, sin 3z,
cos 2z mapped into D by a standard normal matrix) plus 1e-6 noise, so that no distance ties.
"""
import numpy as np

KINDS = ("normal", "blobs", "curve")


def make(kind, n, d, seed=1):
    rng = np.random.default_rng(seed)
    if kind == "normal":
        return rng.standard_normal((n, d))
    if kind == "blobs":
        return rng.uniform(-10, 10, (10, d))[rng.integers(0, 10, n)] + rng.standard_normal((n, d))
    if kind == "curve":
        m = min(d, 3)
        z = rng.uniform(-1, 1, (n, m))
        features = np.hstack([z, np.sin(3 * z), np.cos(2 * z)])
        return features @ rng.standard_normal((3 * m, d)) + 1e-6 * rng.standard_normal((n, d))
    raise ValueError(f"unknown kind {kind!r} (expected {', '.join(KINDS)})")
