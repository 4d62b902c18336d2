"""agglo: exact hierarchical clustering, a drop-in for scipy.cluster.hierarchy.linkage.

    import agglo
    Z = agglo.linkage(X, "ward")          # X: (N, D) observations, or pdist's condensed vector
    scipy.cluster.hierarchy.fcluster(Z, 4, "maxclust")   # SciPy takes Z unchanged

Every method gives the greedy tree. builder="matrix" runs SciPy's own algorithms with SciPy's
arithmetic, so Z equals SciPy's bit for bit, ties included; the default (builder=None) picks the
fastest exact algorithm, which on inputs with exactly tied distances may pick another of the
equally greedy trees than SciPy does.
"""

import importlib.util as _importlib_util

import numpy as _np

from . import _core

__version__ = _core.__version__

__all__ = ["linkage", "automatic_builder", "release_memory", "METHODS", "__version__"]

#: The methods of scipy.cluster.hierarchy.linkage, all supported.
METHODS = ("single", "complete", "average", "weighted", "centroid", "median", "ward")
_EUCLIDEAN_METHODS = ("centroid", "median", "ward")


def linkage(y, method="single", metric="euclidean", optimal_ordering=False, *, threads=None, builder=None):
    """Hierarchical clustering with SciPy's signature, conventions and result.

    y: a condensed distance vector (as scipy.spatial.distance.pdist returns it) or an (N, D)
    array of N observations in D dimensions (any D >= 1; float32 and C-ordered float64 are read
    in place, float32 widened to float64 as SciPy widens it), clustered under `metric`: any name
    scipy.spatial.distance.pdist accepts (aliases included, with pdist's defaults: p = 2, V the
    variances, VI the inverse covariance), computed in parallel by agglo with SciPy's arithmetic,
    or a callable metric(u, v), called for each pair in pdist's order. As in SciPy, centroid,
    median and ward need metric == "euclidean", the one metric that takes agglo's point builders;
    any other metric is computed into a condensed matrix first.
    method: single, complete, average, weighted, centroid, median or ward.
    optimal_ordering: as in SciPy, the rows are then reordered by SciPy's own
    scipy.cluster.hierarchy.optimal_leaf_ordering (SciPy's cost: O(N^2) memory, O(N^3) time).
    threads: threads of the oneTBB arena the build runs in (all cores when None); the result is
    the same bytes for every count. The GIL is released while it builds.
    builder: None or "auto" (the fastest exact algorithm), "matrix" (SciPy's algorithms: its
    rows bit for bit), "vector" (ward, centroid and median from the clusters' centroids in any
    dimension, O(N D) memory), or one of agglo's k-d point builders for ward, centroid and
    median on up to 16 coordinates ("naive", "heap", "local", "parallel"; "flann", approximate,
    where agglo is built with FLANN: not by pip install, which builds the engine alone).

    Returns the (N-1) x 4 linkage matrix: ids below N are observations, N+i the cluster of row
    i; then the merge height and the size of the new cluster. Raises ValueError for an unknown
    method, a wrong shape, a length that is not N(N-1)/2, non-finite values, or fewer than 2
    observations; MemoryError, before allocating, where a distance matrix the call needs would
    not fit in the machine's memory (it says how much it needs).
    """
    if method not in METHODS:
        raise ValueError("Invalid method: {0}".format(method))
    y = _np.asarray(y)
    y = _observations(y) if y.ndim == 2 and metric == "euclidean" else _np.asarray(y, order="C", dtype=_np.float64)
    z, distances = _linkage(y, method, metric, threads, builder)
    if optimal_ordering:
        # What SciPy's linkage does with the flag, downstream of the tree: its own function, on
        # the distances the tree was built from (observations it measures as Euclidean itself).
        from scipy.cluster.hierarchy import optimal_leaf_ordering
        z = optimal_leaf_ordering(z, distances)
    return z


def automatic_builder(X, method="ward", *, threads=None):
    """The builder linkage(X, method, threads=threads) runs by default for ward, centroid or median
    on (N, D) observations under the Euclidean metric, and what it weighed:

        {"builder": "parallel" | "local" | "heap" | "vector" | "matrix",
         "kd_sample_fraction": f, "kd_crossover": c}

    builder is the name linkage's `builder` argument takes, so that linkage(X, method,
    builder=name) gives the default's result bit for bit ("parallel" or "local" is Ward's k-d
    builder, by the thread count; "heap" centroid's and median's). From 3 to 16 coordinates and
    256 rows on, the choice runs the k-d heap builder on 128 stride-sampled rows: f is its
    distance evaluations per query as a fraction of the sample, and the k-d tree is taken where
    f < c, the fraction at which the two cost the same on standard normal data at N rows; both
    are None where it ran no sample. Raises ValueError for another method or observations
    linkage refuses.
    """
    if method not in _EUCLIDEAN_METHODS:
        raise ValueError("automatic_builder: method must be one of {0}, got {1!r}".format(_EUCLIDEAN_METHODS, method))
    X = _observations(_np.asarray(X))
    if X.ndim != 2 or X.shape[0] < 2 or X.shape[1] < 1:
        raise ValueError("automatic_builder: X must be an (N, D) array with N >= 2, D >= 1, got shape {0}".format(X.shape))
    _check_finite(X, condensed=False)
    return _core.automatic_builder(X, method, threads)


def release_memory():
    """Frees the memory agglo keeps between calls and returns how many bytes that was (0 if none).

    complete, average and weighted linkage (and builder="matrix") keep the largest distance
    matrix they used for the next call, so that repeated calls skip the kernel's page faults on
    fresh memory (at 10^4 observations a third of the call). Its pages are lazily freed: the
    kernel takes them back whenever it needs memory, but until then they count in the process's
    resident memory. Call this to give them back at once.
    """
    return _core.release_memory()


def _observations(X):
    """X as C-ordered float32 or float64: float32 observations are read in place by the engine,
    which widens each coordinate as SciPy's conversion to float64 does, so they need no float64
    copy; every other type is converted to float64 as SciPy converts it."""
    if X.dtype == _np.float32:
        return _np.ascontiguousarray(X)
    return _np.ascontiguousarray(X, dtype=_np.float64)


def _linkage(y, method, metric, threads, builder):
    """The linkage matrix of y, checked as SciPy checks it, and what its distances come from: y
    itself (a condensed matrix, or observations under the Euclidean metric) or pdist's matrix."""
    if y.ndim == 1:
        if builder not in (None, "auto", "matrix"):
            raise ValueError("builder {0!r} clusters observation vectors, not a condensed distance matrix".format(builder))
        _check_finite(y, condensed=True)
        return _core.linkage_condensed(y, method, threads), y
    if y.ndim != 2:
        raise ValueError("`y` must be 1 or 2 dimensional.")
    if metric != "euclidean":
        # SciPy's test, verbatim: an alias of euclidean or a callable is refused here too.
        if method in _EUCLIDEAN_METHODS:
            raise ValueError("Method '{0}' requires the distance metric to be Euclidean".format(method))
        if builder not in (None, "auto", "matrix"):
            raise ValueError("builder {0!r} clusters Euclidean observations; metric {1!r} goes through "
                             "a condensed distance matrix".format(builder, metric))
        d = _pdist(y, metric, threads=threads)  # first, as in SciPy: its errors come first
        if y.shape[0] < 2:
            raise ValueError("at least 2 observations are needed, got {0}".format(y.shape[0]))
        _check_finite(d, condensed=True)
        return _core.linkage_condensed(d, method, threads), d
    if y.shape[0] < 2:
        raise ValueError("at least 2 observations are needed, got {0}".format(y.shape[0]))
    if y.shape[1] < 1:
        raise ValueError("observations need at least 1 coordinate, got shape {0}".format(y.shape))
    _check_finite(y, condensed=False)
    return _core.linkage_points(y, method, threads, "auto" if builder is None else builder), y


#: The metrics SciPy converts observations to booleans for (MetricInfo.types == ['bool']).
_BOOLEAN_METRICS = ("dice", "kulczynski1", "kulsinski", "rogerstanimoto", "russellrao", "sokalmichener",
                    "sokalsneath", "yule")


def _pdist(X, metric="euclidean", *, p=None, w=None, V=None, VI=None, threads=None):
    """scipy.spatial.distance.pdist(X, metric, **kwargs) of SciPy 1.10, computed by agglo.

    A metric name (any case, any alias) runs agglo._core.pdist with SciPy's defaults for V
    and VI, computed here with NumPy as SciPy computes them; a callable is called for each
    pair in pdist's order, with the conversions and keyword arguments pdist gives a callable
    whose __name__ is a metric's alias; "test_<metric>" runs SciPy's Python function of that
    metric the same way. Raises what pdist raises: ValueError for an unknown name, TypeError
    for a metric that is neither a name nor a callable.
    """
    X = _np.asarray(X, order="C", dtype=_np.float64)
    if X.ndim != 2:
        raise ValueError("A 2-dimensional array must be passed.")
    kwargs = {k: v for k, v in (("p", p), ("w", w), ("V", V), ("VI", VI)) if v is not None}
    if callable(metric):
        return _pdist_callable(X, metric, getattr(metric, "__name__", "UnknownCustomMetric"), kwargs)
    if not isinstance(metric, str):
        raise TypeError("2nd argument metric must be a string identifier or a function.")
    name = metric.lower()
    canonical = _core.PDIST_METRICS.get(name)
    if canonical is None and name.startswith("test_"):
        if name[5:] not in _core.PDIST_METRICS.values():
            raise ValueError('Unknown "Test" Distance Metric: {0}'.format(name[5:]))
        from scipy.spatial import distance  # SciPy's reference functions, as pdist runs them
        return _pdist_callable(X, getattr(distance, name[5:]), name[5:], kwargs)
    if canonical is not None:
        _metric_defaults(X, canonical, kwargs)
    return _core.pdist(X, metric, threads=threads, **kwargs)


def _metric_defaults(X, canonical, kwargs):
    """SciPy's defaults of V (seuclidean) and VI (mahalanobis), as its validators compute them."""
    m, n = X.shape
    if canonical == "seuclidean" and kwargs.get("V") is None:
        kwargs["V"] = _np.var(X.astype(_np.double, copy=False), axis=0, ddof=1)
    elif canonical == "mahalanobis" and kwargs.get("VI") is None:
        if m <= n:
            raise ValueError("The number of observations (%d) is too small; the covariance matrix is "
                             "singular. For observations with %d dimensions, at least %d observations "
                             "are required." % (m, n, n + 1))
        cv = _np.atleast_2d(_np.cov(X.astype(_np.double, copy=False).T))
        kwargs["VI"] = _np.linalg.inv(cv).T.copy()


def _pdist_callable(X, metric, name, kwargs):
    """pdist's loop over a callable: metric(X[i], X[j], **kwargs) for i < j in order, X and the
    keyword arguments prepared as pdist prepares them when `name` is a metric's alias."""
    canonical = _core.PDIST_METRICS.get(name)
    if canonical in _BOOLEAN_METRICS:
        X = _np.ascontiguousarray(X, dtype=bool)
    if canonical == "hamming":
        kwargs.setdefault("w", _np.ones((X.shape[1],), dtype="double"))
    elif canonical == "minkowski":
        kwargs.setdefault("p", 2.)
    elif canonical is not None:
        _metric_defaults(X, canonical, kwargs)
    n = X.shape[0]
    dm = _np.empty((n * (n - 1)) // 2, dtype=_np.double)
    k = 0
    for i in range(n - 1):
        for j in range(i + 1, n):
            dm[k] = metric(X[i], X[j], **kwargs)
            k += 1
    return dm


def _check_finite(y, condensed):
    """SciPy's message for NaN or infinity, with the first offending position."""
    if _np.isfinite(y).all():  # the common case, without keeping a mask as large as y
        return
    bad = ~_np.isfinite(y)
    where = _np.unravel_index(int(_np.argmax(bad)), y.shape)
    value = y[where]
    what = "NaN" if _np.isnan(value) else "infinite"
    position = "entry {0}".format(where[0]) if condensed else "observation {0}, coordinate {1}".format(*where)
    raise ValueError("The condensed distance matrix must contain only finite values ({0} is {1}).".format(position, what))


# scikit-learn's AgglomerativeClustering estimator on agglo's trees (agglo._estimator), exported
# only where scikit-learn is installed (agglo itself does not require it), and loaded when first
# asked for: importing scikit-learn takes about 0.3 s, which `import agglo` alone should not pay.
def _sklearn_installed():
    try:
        return _importlib_util.find_spec("sklearn") is not None
    except (ImportError, ValueError):
        return False


if _sklearn_installed():
    __all__.append("AgglomerativeClustering")


def __getattr__(name):
    if name == "AgglomerativeClustering":
        try:
            from ._estimator import AgglomerativeClustering
        except ModuleNotFoundError as error:
            if not (error.name or "").startswith("sklearn"):
                raise
            raise AttributeError("agglo.AgglomerativeClustering needs scikit-learn, which is not installed "
                                 "(Debian: python3-sklearn)") from error
        globals()[name] = AgglomerativeClustering
        return AgglomerativeClustering
    raise AttributeError("module {0!r} has no attribute {1!r}".format(__name__, name))
