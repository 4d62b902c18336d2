"""agglo: exact hierarchical clustering, a drop-in for scipy.cluster.hierarchy.linkage.

    import agglo
    Z = agglo.linkage(X, "ward")          # X: (N, D) observations, or pdist's condensed vector
    scipy.cluster.hierarchy.fcluster(Z, 4, "maxclust")   # SciPy takes Z unchanged

Every method gives the greedy tree. builder="matrix" runs SciPy's own algorithms with SciPy's
arithmetic, so Z equals SciPy's bit for bit, ties included; the default (builder=None) picks the
fastest exact algorithm, which on inputs with exactly tied distances may pick another of the
equally greedy trees than SciPy does.
"""

import numpy as _np

from . import _core

__version__ = _core.__version__

__all__ = ["linkage", "METHODS", "__version__"]

#: The methods of scipy.cluster.hierarchy.linkage, all supported.
METHODS = ("single", "complete", "average", "weighted", "centroid", "median", "ward")
_EUCLIDEAN_METHODS = ("centroid", "median", "ward")


def linkage(y, method="single", metric="euclidean", optimal_ordering=False, *, threads=None, builder=None):
    """Hierarchical clustering with SciPy's signature, conventions and result.

    y: a condensed distance vector (as scipy.spatial.distance.pdist returns it) or an (N, D)
    array of N observations in D dimensions (any D >= 1), clustered under `metric`, which must
    be "euclidean" (pass pdist(X, metric) for other metrics).
    method: single, complete, average, weighted, centroid, median or ward.
    optimal_ordering: as in SciPy, the rows are then reordered by SciPy's own
    scipy.cluster.hierarchy.optimal_leaf_ordering (SciPy's cost: O(N^2) memory, O(N^3) time).
    threads: threads of the oneTBB arena the build runs in (all cores when None); the result is
    the same bytes for every count. The GIL is released while it builds.
    builder: None or "auto" (the fastest exact algorithm), "matrix" (SciPy's algorithms: its
    rows bit for bit), "vector" (ward, centroid and median from the clusters' centroids in any
    dimension, O(N D) memory), or one of agglo's k-d point builders for ward, centroid and
    median on up to 16 coordinates ("naive", "heap", "local", "parallel"; "flann" is
    approximate).

    Returns the (N-1) x 4 linkage matrix: ids below N are observations, N+i the cluster of row
    i; then the merge height and the size of the new cluster. Raises ValueError for an unknown
    method, a wrong shape, a length that is not N(N-1)/2, non-finite values, or fewer than 2
    observations.
    """
    if method not in METHODS:
        raise ValueError("Invalid method: {0}".format(method))
    y = _np.asarray(y, order="C", dtype=_np.float64)
    z = _linkage(y, method, metric, threads, builder)
    if optimal_ordering:
        # What SciPy's linkage does with the flag, downstream of the tree: its own function.
        from scipy.cluster.hierarchy import optimal_leaf_ordering
        z = optimal_leaf_ordering(z, y)
    return z


def _linkage(y, method, metric, threads, builder):
    """The linkage matrix of y, checked as SciPy checks it."""
    if y.ndim == 1:
        if builder not in (None, "auto", "matrix"):
            raise ValueError("builder {0!r} clusters observation vectors, not a condensed distance matrix".format(builder))
        _check_finite(y, condensed=True)
        return _core.linkage_condensed(y, method, threads)
    if y.ndim != 2:
        raise ValueError("`y` must be 1 or 2 dimensional.")
    if metric != "euclidean":
        if method in _EUCLIDEAN_METHODS:
            raise ValueError("Method '{0}' requires the distance metric to be Euclidean".format(method))
        raise ValueError("metric {0!r} is not supported: only 'euclidean'; pass "
                         "scipy.spatial.distance.pdist(X, {0!r}) instead".format(metric))
    if y.shape[0] < 2:
        raise ValueError("at least 2 observations are needed, got {0}".format(y.shape[0]))
    if y.shape[1] < 1:
        raise ValueError("observations need at least 1 coordinate, got shape {0}".format(y.shape))
    _check_finite(y, condensed=False)
    return _core.linkage_points(y, method, threads, "auto" if builder is None else builder)


def _check_finite(y, condensed):
    """SciPy's message for NaN or infinity, with the first offending position."""
    bad = ~_np.isfinite(y)
    if not bad.any():
        return
    where = _np.unravel_index(int(_np.argmax(bad)), y.shape)
    value = y[where]
    what = "NaN" if _np.isnan(value) else "infinite"
    position = "entry {0}".format(where[0]) if condensed else "observation {0}, coordinate {1}".format(*where)
    raise ValueError("The condensed distance matrix must contain only finite values ({0} is {1}).".format(position, what))
