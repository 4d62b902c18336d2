"""agglo.AgglomerativeClustering: scikit-learn's AgglomerativeClustering estimator on agglo's trees.

    from agglo import AgglomerativeClustering
    labels = AgglomerativeClustering(n_clusters=4, linkage="average").fit_predict(X)

A drop-in for sklearn.cluster.AgglomerativeClustering (the scikit-learn 1.2 interface: the same
parameters, attributes, validation and error messages), whose tree is built by agglo.linkage
instead of SciPy's linkage. Without a connectivity graph scikit-learn builds the tree with
scipy.cluster.hierarchy (ward, complete, average, and single on a precomputed or callable
metric) or with its own Prim's minimum spanning tree (single linkage on a named metric), then
cuts it; this estimator builds the same exact greedy tree with agglo and cuts it the same way,
so children_, distances_ and labels_ equal scikit-learn's, label numbers included, wherever the
data has no tied distances (distances_ to rounding). Where distances tie exactly, agglo.linkage
may pick another of the equally greedy trees than SciPy does, and the labels can differ too.

How it differs from scikit-learn's estimator:

* connectivity must be None: greedy clustering under a connectivity graph is another algorithm,
  which agglo does not implement (ValueError; use scikit-learn's estimator for that).
* metric: whatever agglo.linkage accepts for observation vectors ("l2" is passed on as
  "euclidean", "l1" and "manhattan" as "cityblock", as scikit-learn does), plus "precomputed"
  (a square distance matrix, whose upper triangle is clustered; agglo.linkage refuses negative
  entries with a ValueError, where scikit-learn clusters them) and a callable returning the
  square distance matrix of X. A metric that scikit-learn's validation accepts but
  agglo.linkage does not raises agglo.linkage's ValueError. As in scikit-learn, single linkage
  on a metric of scikit-learn's DistanceMetric other than euclidean, cityblock, chebyshev and
  minkowski (canberra, braycurtis, ...) uses DistanceMetric's distances (for braycurtis on
  negative data not SciPy's), computed into an N x N matrix first.
* threads: the number of oneTBB threads agglo.linkage builds the tree with (all cores when
  None); the result does not depend on it.
* memory caches the tree as scikit-learn's does (the computation cached is agglo's).
* compute_full_tree is validated and otherwise ignored: without connectivity scikit-learn also
  always builds the full tree.

Complexity: that of agglo.linkage for the linkage and metric (see agglo.linkage: for ward on
observation vectors far below the O(N^2) time of SciPy's algorithm, which scikit-learn runs),
plus O(N log N) to cut the tree. Single linkage on a metric of scikit-learn's DistanceMetric
runs scikit-learn's own algorithm in agglo's engine: Prim's walk from sample 0, whose edges
order each merge's two children as scikit-learn orders them (O(N^2 D) time, O(N D) memory for
euclidean; the condensed matrix for the other metrics).

This module needs scikit-learn: `import agglo` exports AgglomerativeClustering only where
scikit-learn is importable, and works without it.
"""

import warnings
from heapq import heappush, heappushpop
from numbers import Integral, Real

import numpy as np

from sklearn.base import BaseEstimator, ClusterMixin
from sklearn.metrics import DistanceMetric
from sklearn.utils.validation import check_memory

try:  # scikit-learn >= 1.6: a function; before: BaseEstimator._validate_data
    from sklearn.utils.validation import validate_data as _validate_data
except ImportError:
    _validate_data = None

try:  # scikit-learn >= 1.2
    from sklearn.utils._param_validation import HasMethods, Hidden, Interval, StrOptions
except ImportError:  # older: validated by hand in _check_params
    Interval = None

try:
    from sklearn.metrics.pairwise import _VALID_METRICS
except ImportError:
    _VALID_METRICS = ["euclidean", "l2", "l1", "manhattan", "cityblock", "cosine"]

# The metrics for which scikit-learn's single linkage runs its own Prim's spanning tree
# (DistanceMetric's names) instead of SciPy's linkage.
try:  # scikit-learn >= 1.3
    from sklearn.metrics._dist_metrics import METRIC_MAPPING64 as _PRIM_METRICS
except ImportError:
    try:
        from sklearn.metrics._dist_metrics import METRIC_MAPPING as _PRIM_METRICS
    except ImportError:
        _PRIM_METRICS = {"euclidean", "l2", "cityblock", "l1", "manhattan", "chebyshev", "infinity",
                         "minkowski", "p"}

__all__ = ["AgglomerativeClustering"]

LINKAGES = ("ward", "complete", "average", "single")

# DistanceMetric's names of the metrics that scipy.spatial.distance.cdist computes as it does.
_CDIST_NAMES = {"euclidean": "euclidean", "l2": "euclidean", "cityblock": "cityblock", "l1": "cityblock",
                "manhattan": "cityblock", "chebyshev": "chebyshev", "infinity": "chebyshev",
                "minkowski": "minkowski", "p": "minkowski"}

class AgglomerativeClustering(ClusterMixin, BaseEstimator):
    """Agglomerative clustering: scikit-learn's estimator, agglo's exact greedy tree.

    Recursively merges the pair of clusters that minimally increases the linkage distance, as
    sklearn.cluster.AgglomerativeClustering (scikit-learn 1.2) does without a connectivity
    graph, with the tree built by agglo.linkage. On data without tied distances children_,
    distances_ (to rounding) and labels_ (label numbers included) equal scikit-learn's.

    Differences from scikit-learn's estimator: connectivity must be None (ValueError
    otherwise: greedy clustering under a connectivity graph is another algorithm; use
    scikit-learn's estimator for it); metric is any metric agglo.linkage accepts (plus
    "precomputed" and callables); threads sets agglo's thread count; compute_full_tree is
    validated and otherwise ignored (the full tree is always built, as scikit-learn does
    without connectivity).

    Complexity: that of agglo.linkage for the method and metric, plus O(N log N) to cut the
    tree; single linkage on a DistanceMetric metric runs Prim's walk as scikit-learn does
    (O(N^2 D)), whose edges order each merge's children as scikit-learn's.

    Parameters
    ----------
    n_clusters : int or None, default=2
        The number of clusters to find. It must be None if distance_threshold is not None.
    affinity : str or callable, default="deprecated"
        Deprecated alias of metric, as in scikit-learn 1.2 (FutureWarning).
    metric : str or callable, default=None
        "euclidean" when None; "l2" means "euclidean", "l1" and "manhattan" mean "cityblock";
        any other name is passed to agglo.linkage. "precomputed": X is a square distance
        matrix (its upper triangle is used). A callable maps X to its square distance matrix.
        Ward requires "euclidean".
    memory : str or object with the joblib.Memory interface, default=None
        Caches the tree (the output of agglo.linkage, converted), as scikit-learn does.
    connectivity : None
        Must be None; anything else raises ValueError.
    compute_full_tree : "auto" or bool, default="auto"
        Must be True (or "auto") when distance_threshold is set; the full tree is always built.
    linkage : {"ward", "complete", "average", "single"}, default="ward"
        The linkage criterion.
    distance_threshold : float, default=None
        The linkage distance at or above which clusters are not merged. If not None,
        n_clusters must be None.
    compute_distances : bool, default=False
        Store distances_ also when distance_threshold is None.
    threads : int, default=None
        Threads of the oneTBB arena agglo.linkage builds in (all cores when None).

    Attributes
    ----------
    n_clusters_ : int
        The number of clusters found.
    labels_ : ndarray of shape (n_samples,)
        Cluster labels, numbered as scikit-learn's tree cut numbers them.
    n_leaves_ : int
        Number of leaves of the tree (n_samples).
    n_connected_components_ : int
        Always 1 (no connectivity graph).
    n_features_in_ : int
        Number of features seen during fit.
    feature_names_in_ : ndarray of shape (n_features_in_,)
        Names of the features seen during fit, when X has string column names.
    children_ : ndarray of shape (n_samples - 1, 2)
        children_[i] are the nodes merged at step i: ids below n_samples are samples, id
        n_samples + i the cluster formed at step i (SciPy's Z[:, :2], in scikit-learn's
        order within each pair).
    distances_ : ndarray of shape (n_samples - 1,)
        The merge heights (SciPy's Z[:, 2]; for ward sqrt(2 * the increase of the sum of
        squares), as scikit-learn reports it). Only when distance_threshold is set or
        compute_distances is True.

    Examples
    --------
    >>> import numpy as np
    >>> from agglo import AgglomerativeClustering
    >>> X = np.array([[1, 2], [1.5, 4], [1, 0], [4, 2.5], [4.5, 4], [4, 0]])
    >>> AgglomerativeClustering().fit(X).labels_
    array([0, 1, 0, 1, 1, 0])
    """

    if Interval is not None:
        _parameter_constraints: dict = {
            "n_clusters": [Interval(Integral, 1, None, closed="left"), None],
            "affinity": [
                Hidden(StrOptions({"deprecated"})),
                StrOptions(set(_VALID_METRICS) | {"precomputed"}),
                callable,
            ],
            "metric": [StrOptions(set(_VALID_METRICS) | {"precomputed"}), callable, None],
            "memory": [str, HasMethods("cache"), None],
            "connectivity": ["array-like", callable, None],
            "compute_full_tree": [StrOptions({"auto"}), "boolean"],
            "linkage": [StrOptions(set(LINKAGES))],
            "distance_threshold": [Interval(Real, 0, None, closed="left"), None],
            "compute_distances": ["boolean"],
            "threads": [Interval(Integral, 1, None, closed="left"), None],
        }

    def __init__(
        self,
        n_clusters=2,
        *,
        affinity="deprecated",
        metric=None,
        memory=None,
        connectivity=None,
        compute_full_tree="auto",
        linkage="ward",
        distance_threshold=None,
        compute_distances=False,
        threads=None,
    ):
        self.n_clusters = n_clusters
        self.distance_threshold = distance_threshold
        self.memory = memory
        self.connectivity = connectivity
        self.compute_full_tree = compute_full_tree
        self.linkage = linkage
        self.affinity = affinity
        self.metric = metric
        self.compute_distances = compute_distances
        self.threads = threads

    def fit(self, X, y=None):
        """Fit the hierarchical clustering from features, or from a distance matrix.

        X : array-like of shape (n_samples, n_features), or (n_samples, n_samples) when
            metric="precomputed".
        y : ignored.

        Returns self.
        """
        self._check_params()
        if _validate_data is not None:
            X = _validate_data(self, X, ensure_min_samples=2)
        else:
            X = self._validate_data(X, ensure_min_samples=2)
        return self._fit(X)

    def fit_predict(self, X, y=None):
        """Fit and return labels_ (ndarray of shape (n_samples,))."""
        return super().fit_predict(X, y)

    def _check_params(self):
        if Interval is not None:
            self._validate_params()
            return
        if self.n_clusters is not None and (not isinstance(self.n_clusters, Integral) or self.n_clusters < 1):
            raise ValueError("n_clusters should be an integer greater than 0. %s was provided." % str(self.n_clusters))
        if self.linkage not in LINKAGES:
            raise ValueError("Unknown linkage type %s. Valid options are %s" % (self.linkage, LINKAGES))
        if self.threads is not None and (not isinstance(self.threads, Integral) or self.threads < 1):
            raise ValueError("threads should be None or an integer greater than 0. %r was provided." % (self.threads,))

    def _fit(self, X):
        memory = check_memory(self.memory)

        metric = self.metric
        if self.affinity != "deprecated":
            if self.metric is not None:
                raise ValueError(
                    "Both `affinity` and `metric` attributes were set. Attribute"
                    " `affinity` was deprecated in version 1.2 and will be removed in"
                    " 1.4. To avoid this error, only set the `metric` attribute."
                )
            warnings.warn(
                "Attribute `affinity` was deprecated in version 1.2 and will be removed"
                " in 1.4. Use `metric` instead",
                FutureWarning,
            )
            metric = self.affinity
        elif self.metric is None:
            metric = "euclidean"
        self._metric = metric

        if not ((self.n_clusters is None) ^ (self.distance_threshold is None)):
            raise ValueError(
                "Exactly one of n_clusters and "
                "distance_threshold has to be set, and the other "
                "needs to be None."
            )
        if self.distance_threshold is not None and not self.compute_full_tree:
            raise ValueError("compute_full_tree must be True if distance_threshold is set.")
        if self.linkage == "ward" and metric != "euclidean":
            raise ValueError(
                f"{metric} was provided as metric. Ward can only work with euclidean distances."
            )
        if self.connectivity is not None:
            raise ValueError(
                "agglo.AgglomerativeClustering clusters without connectivity constraints: "
                "connectivity must be None (exact greedy clustering under a connectivity graph "
                "is a different algorithm, which agglo does not implement); use "
                "sklearn.cluster.AgglomerativeClustering for connectivity-constrained clustering."
            )

        children, distances = memory.cache(_tree)(X, self.linkage, metric, self.threads)
        self.children_ = children
        self.n_connected_components_ = 1
        self.n_leaves_ = X.shape[0]
        if self.distance_threshold is not None or self.compute_distances:
            self.distances_ = distances
        if self.distance_threshold is not None:
            self.n_clusters_ = int(np.count_nonzero(distances >= self.distance_threshold)) + 1
        else:
            self.n_clusters_ = self.n_clusters
        self.labels_ = _hc_cut(self.n_clusters_, self.children_, self.n_leaves_)
        return self


def _tree(X, linkage, metric, threads):
    """scikit-learn's (children, distances) for X, built by agglo.linkage."""
    from . import _check_finite, _core, _observations, _pdist  # the package's, defined before it imports this module
    from . import linkage as agglo_linkage

    X = np.asarray(X)
    if X.ndim == 1:
        X = X.reshape(-1, 1)
    if linkage == "ward":
        z = agglo_linkage(X, "ward", "euclidean", threads=threads)
        return z[:, :2].astype(np.intp), z[:, 2].copy()

    if metric == "cosine" and np.any(~np.any(X, axis=1)):
        raise ValueError("Cosine affinity cannot be used when X contains zero vectors")
    if metric == "precomputed":
        if X.shape[0] != X.shape[1]:
            raise ValueError(f"Distance matrix should be square, got matrix of shape {X.shape}")
        z = agglo_linkage(_condensed(X), linkage, threads=threads)
    elif callable(metric):
        z = agglo_linkage(_condensed(np.asarray(metric(X))), linkage, threads=threads)
    else:
        name = {"l2": "euclidean", "l1": "cityblock", "manhattan": "cityblock"}.get(metric, metric)
        if linkage == "single" and name in _PRIM_METRICS:
            # scikit-learn's own Prim's walk from sample 0, whose edges order each merge's
            # children, under its DistanceMetric: the same distances as SciPy's for the metrics
            # in _CDIST_NAMES, others (braycurtis on negative data) not.
            X = _observations(X)
            if _CDIST_NAMES.get(name) == "euclidean":  # X is finite: fit validated it
                z = _core.single_linkage_walk_points(X, threads)
            else:
                if name in _CDIST_NAMES:
                    y = _pdist(X, _CDIST_NAMES[name], threads=threads)
                else:
                    y = _condensed(DistanceMetric.get_metric(name).pairwise(X))
                _check_finite(y, condensed=True)
                z = _core.single_linkage_walk_condensed(y, threads)
            return z[:, :2].astype(np.intp), z[:, 2].copy()
        z = agglo_linkage(X, linkage, name, threads=threads)
    return z[:, :2].astype(np.intp), z[:, 2].copy()


def _condensed(D):
    """The upper triangle of a square matrix, row by row: pdist's condensed form."""
    from scipy.spatial.distance import squareform

    return squareform(np.ascontiguousarray(D, dtype=np.float64), checks=False)


def _hc_cut(n_clusters, children, n_leaves):
    """The labels of the n_clusters-cluster cut, numbered as scikit-learn's _hc_cut does.

    The cut's nodes are found as scikit-learn finds them, on a heap of negated ids (splitting
    the most recent merge each time); cluster i is the i-th node in the heap's list.
    """
    if n_clusters > n_leaves:
        raise ValueError(
            "Cannot extract more clusters than samples: "
            "%s clusters where given for a tree with %s leaves." % (n_clusters, n_leaves)
        )
    nodes = [-(max(children[-1]) + 1)]
    for _ in range(n_clusters - 1):
        these_children = children[-nodes[0] - n_leaves]
        heappush(nodes, -these_children[0])
        heappushpop(nodes, -these_children[1])
    n_nodes = 2 * n_leaves - 1
    label = np.full(n_nodes, -1, dtype=np.intp)
    label[-np.asarray(nodes, dtype=np.intp)] = np.arange(len(nodes))
    # Each sample takes the label of its nearest labelled ancestor: pointer jumping, with the
    # labelled nodes (and the root) as fixed points.
    up = np.arange(n_nodes, dtype=np.intp)
    up[children[:, 0]] = np.arange(n_leaves, n_nodes)
    up[children[:, 1]] = np.arange(n_leaves, n_nodes)
    fixed = label >= 0
    up[fixed] = np.flatnonzero(fixed)
    while True:
        nxt = up[up]
        if np.array_equal(nxt, up):
            break
        up = nxt
    return label[up[:n_leaves]]
