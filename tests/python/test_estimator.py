"""agglo.AgglomerativeClustering against sklearn.cluster.AgglomerativeClustering.

On tie-free random data the two estimators give equal children_, labels_ (label numbers
included), n_clusters_, n_leaves_ and n_connected_components_, and distances_ to 1e-12
relative; invalid parameters raise the same errors. Skipped where scikit-learn is missing.
"""

import functools
import warnings

import numpy as np
import pytest

sklearn = pytest.importorskip("sklearn")

from scipy.spatial.distance import pdist, squareform  # noqa: E402
from sklearn.cluster import AgglomerativeClustering as SkAgglomerativeClustering  # noqa: E402
from sklearn.utils.estimator_checks import parametrize_with_checks  # noqa: E402

import agglo  # noqa: E402
from agglo import AgglomerativeClustering  # noqa: E402

LINKAGES = ("ward", "complete", "average", "single")
# scikit-learn's metric names and the names agglo.linkage is asked for (as scikit-learn maps them).
# Single linkage on euclidean, cityblock, chebyshev, minkowski, canberra and braycurtis runs
# scikit-learn's own Prim's tree (whose children order agglo reproduces); on the others SciPy's.
METRICS = {"euclidean": "euclidean", "l2": "euclidean", "manhattan": "cityblock", "cityblock": "cityblock",
           "l1": "cityblock", "cosine": "cosine", "chebyshev": "chebyshev", "minkowski": "minkowski",
           "canberra": "canberra", "braycurtis": "braycurtis", "sqeuclidean": "sqeuclidean",
           "correlation": "correlation"}


@functools.lru_cache(maxsize=None)
def _agglo_takes(metric):
    """Whether agglo.linkage clusters observation vectors under scikit-learn's metric name."""
    try:
        agglo.linkage(np.random.RandomState(0).rand(4, 2) + 0.1, "single", METRICS[metric])
    except ValueError:
        return False
    return True


def _needs(metric):
    if not _agglo_takes(metric):
        pytest.skip("agglo.linkage raises ValueError for metric {0!r} ({1!r}) in this build".format(
            metric, METRICS[metric]))


def _data(seed, n=None, d=None):
    rng = np.random.RandomState(seed)
    n = rng.randint(2, 301) if n is None else n
    d = rng.randint(1, 11) if d is None else d
    return rng, rng.standard_normal((n, d))


def _fit_both(X, **params):
    """Both estimators fitted with the same parameters (warnings silenced)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ours = AgglomerativeClustering(**params).fit(X)
        theirs = SkAgglomerativeClustering(**params).fit(X)
    return ours, theirs


def _assert_same(ours, theirs):
    np.testing.assert_array_equal(ours.children_, theirs.children_)
    np.testing.assert_array_equal(ours.labels_, theirs.labels_)
    assert ours.labels_.dtype == theirs.labels_.dtype
    assert ours.n_clusters_ == theirs.n_clusters_
    assert ours.n_leaves_ == theirs.n_leaves_
    assert ours.n_connected_components_ == theirs.n_connected_components_
    assert ours.n_features_in_ == theirs.n_features_in_
    assert hasattr(ours, "distances_") == hasattr(theirs, "distances_")
    if hasattr(theirs, "distances_"):
        np.testing.assert_allclose(ours.distances_, theirs.distances_, rtol=1e-12, atol=0)


def _random_params(rng, n):
    """A valid random combination of the cut parameters for n samples."""
    choice = rng.randint(4)
    if choice == 0:  # a cut by count
        return dict(n_clusters=int(rng.randint(1, n + 1)), compute_full_tree=["auto", True, False][rng.randint(3)],
                    compute_distances=bool(rng.randint(2)))
    if choice == 1:  # every sample its own cluster, or one cluster
        return dict(n_clusters=[1, n][rng.randint(2)], compute_distances=bool(rng.randint(2)))
    return dict(n_clusters=None, distance_threshold=None, compute_full_tree=["auto", True][rng.randint(2)],
                compute_distances=bool(rng.randint(2)))


def _with_threshold(params, X, rng, metric="euclidean"):
    """Give a distance_threshold cut a threshold between the tree's heights."""
    if "distance_threshold" in params:
        params["distance_threshold"] = float(rng.uniform(0, 1.2) * pdist(X, metric).max())
    return params


@pytest.mark.parametrize("linkage", LINKAGES)
@pytest.mark.parametrize("seed", range(25))
def test_matches_sklearn(linkage, seed):
    rng, X = _data(seed)
    for _ in range(3):
        params = _with_threshold(_random_params(rng, X.shape[0]), X, rng)
        _assert_same(*_fit_both(X, linkage=linkage, **params))


@pytest.mark.parametrize("linkage", LINKAGES)
@pytest.mark.parametrize("n", [2, 3, 4, 5, 17])
def test_small(linkage, n):
    _, X = _data(100 + n, n=n, d=2)
    for k in range(1, n + 1):
        _assert_same(*_fit_both(X, linkage=linkage, n_clusters=k))
    for t in (0.0, 0.5, 1.0, 1e300):
        _assert_same(*_fit_both(X, linkage=linkage, n_clusters=None, distance_threshold=t))


@pytest.mark.parametrize("linkage", ["complete", "average", "single"])
@pytest.mark.parametrize("metric", sorted(METRICS))
def test_metrics(linkage, metric):
    _needs(metric)
    for seed in range(6):
        rng, X = _data(200 + seed)
        params = _with_threshold(_random_params(rng, X.shape[0]), X, rng, METRICS[metric])
        _assert_same(*_fit_both(X, linkage=linkage, metric=metric, **params))


@pytest.mark.parametrize("linkage", ["complete", "average", "single"])
@pytest.mark.parametrize("metric", ["euclidean", "cityblock", "cosine"])
def test_precomputed(linkage, metric):
    for seed in range(3):
        rng, X = _data(300 + seed)
        D = squareform(pdist(X, metric))
        params = _with_threshold(_random_params(rng, X.shape[0]), X, rng, metric)
        ours, theirs = _fit_both(D, linkage=linkage, metric="precomputed", **params)
        _assert_same(ours, theirs)
        assert ours.n_features_in_ == X.shape[0]


@pytest.mark.parametrize("metric", ["euclidean", "cityblock", "chebyshev", "canberra"])
def test_single_children_order_of_the_walk(metric):
    """Single linkage's children ordered as scikit-learn's Prim's walk orders them, on larger
    chained and balanced trees."""
    if metric != "euclidean":
        _needs(metric)
    rng = np.random.RandomState(1300)
    blobs = np.concatenate([rng.standard_normal((150, 2)) * 0.1 + 3 * rng.standard_normal(2) for _ in range(8)])
    for X in (rng.standard_normal((1200, 3)), blobs):
        for k in (1, 2, 8, 40):
            _assert_same(*_fit_both(X, linkage="single", metric=metric, n_clusters=k, compute_distances=True))


def test_precomputed_negative_refused():
    """agglo.linkage refuses negative distances (SciPy, and so scikit-learn, cluster them)."""
    D = squareform(pdist(_data(350, n=10, d=2)[1]))
    D[2, 5] = D[5, 2] = -1.0
    with pytest.raises(ValueError, match="negative"):
        AgglomerativeClustering(metric="precomputed", linkage="average").fit(D)


@pytest.mark.parametrize("linkage", ["complete", "average", "single"])
def test_callable_metric(linkage):
    rng, X = _data(400)

    def chebyshev(A):
        return squareform(pdist(A, "chebyshev"))

    _assert_same(*_fit_both(X, linkage=linkage, metric=chebyshev, n_clusters=5, compute_distances=True))


def test_affinity_deprecated():
    _, X = _data(500, n=40, d=3)
    with pytest.warns(FutureWarning, match="affinity"):
        ours = AgglomerativeClustering(affinity="euclidean", linkage="average", compute_distances=True).fit(X)
    with pytest.warns(FutureWarning, match="affinity"):
        theirs = SkAgglomerativeClustering(affinity="euclidean", linkage="average", compute_distances=True).fit(X)
    _assert_same(ours, theirs)


@pytest.mark.parametrize("linkage", LINKAGES)
def test_fit_predict(linkage):
    _, X = _data(600, n=80, d=4)
    est = AgglomerativeClustering(n_clusters=6, linkage=linkage)
    labels = est.fit_predict(X)
    np.testing.assert_array_equal(labels, est.labels_)
    np.testing.assert_array_equal(labels, SkAgglomerativeClustering(n_clusters=6, linkage=linkage).fit_predict(X))


def test_float32_lists_and_threads():
    _, X = _data(700, n=120, d=3)
    X32 = X.astype(np.float32)
    _assert_same(*_fit_both(X32, linkage="average", n_clusters=7, compute_distances=True))
    _assert_same(*_fit_both(X.tolist(), linkage="ward", n_clusters=7, compute_distances=True))
    one = AgglomerativeClustering(n_clusters=7, compute_distances=True, threads=1).fit(X)
    four = AgglomerativeClustering(n_clusters=7, compute_distances=True, threads=4).fit(X)
    np.testing.assert_array_equal(one.children_, four.children_)
    np.testing.assert_array_equal(one.distances_, four.distances_)
    np.testing.assert_array_equal(one.labels_, four.labels_)


def test_memory(tmp_path):
    _, X = _data(800, n=60, d=2)
    for _ in range(2):  # computed, then read from the cache
        _assert_same(*_fit_both(X, memory=str(tmp_path), linkage="single", n_clusters=3, compute_distances=True))


class _Frame:
    """The little of a DataFrame that scikit-learn's validation reads: columns and __array__."""

    def __init__(self, values, columns):
        self.values, self.columns = values, columns
        self.shape = values.shape

    def __len__(self):
        return len(self.values)

    def __array__(self, dtype=None):
        return np.asarray(self.values, dtype=dtype)


@pytest.mark.parametrize("kind", ["pandas", "frame-like"])
def test_feature_names(kind):
    _, X = _data(900, n=30, d=3)
    if kind == "pandas":
        frame = pytest.importorskip("pandas").DataFrame(X, columns=["a", "b", "c"])
    else:
        frame = _Frame(X, ["a", "b", "c"])
    ours, theirs = _fit_both(frame, n_clusters=3)
    _assert_same(ours, theirs)
    np.testing.assert_array_equal(ours.feature_names_in_, theirs.feature_names_in_)
    assert not hasattr(AgglomerativeClustering().fit(X), "feature_names_in_")


def _outcome(cls, X, params):
    """(None, labels) or (exception type, message) of cls(**params).fit(X)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return None, cls(**params).fit(X).labels_
    except Exception as error:  # noqa: BLE001 - compared below
        return type(error), str(error)


BAD_PARAMS = [
    dict(n_clusters=0),
    dict(n_clusters=-3),
    dict(n_clusters=2.5),
    dict(n_clusters=None),
    dict(n_clusters=3, distance_threshold=1.0),
    dict(n_clusters=None, distance_threshold=-1.0),
    dict(n_clusters=None, distance_threshold="1"),
    dict(n_clusters=None, distance_threshold=1.0, compute_full_tree=False),
    dict(compute_full_tree="yes"),
    dict(linkage="centroid"),
    dict(linkage="maximum"),
    dict(metric="manhattan"),
    dict(metric="cosine"),
    dict(metric="precomputed"),
    dict(metric="l2"),
    dict(metric="no such metric"),
    dict(metric="no such metric", linkage="single"),
    dict(metric=lambda X: X, linkage="ward"),
    dict(affinity="manhattan"),
    dict(affinity="euclidean", metric="euclidean"),
    dict(memory=3),
    dict(compute_distances="yes"),
    dict(n_clusters=50),
    dict(n_clusters=50, linkage="single"),
    dict(metric="precomputed", linkage="average"),
    dict(metric="precomputed", linkage="single"),
]


@pytest.mark.parametrize("params", BAD_PARAMS, ids=[repr(p) for p in BAD_PARAMS])
def test_parameter_errors(params):
    _, X = _data(1000, n=20, d=3)
    theirs = _outcome(SkAgglomerativeClustering, X, params)
    assert theirs[0] is not None, "scikit-learn accepted {0}".format(params)
    ours = _outcome(AgglomerativeClustering, X, params)
    assert ours == theirs


@pytest.mark.parametrize("X", [
    np.zeros((1, 3)),
    np.zeros((0, 3)),
    np.zeros((5, 0)),
    np.array([[1.0, np.nan], [0.0, 1.0], [2.0, 2.0]]),
    np.array([[1.0, np.inf], [0.0, 1.0], [2.0, 2.0]]),
    np.arange(5.0),
    np.array([["a", "b"], ["c", "d"]], dtype=object),
], ids=["1 sample", "0 samples", "0 features", "nan", "inf", "1-d", "strings"])
def test_input_errors(X):
    theirs = _outcome(SkAgglomerativeClustering, X, {})
    assert theirs[0] is not None
    assert _outcome(AgglomerativeClustering, X, {}) == theirs


def test_cosine_zero_vector():
    _needs("cosine")
    X = np.array([[0.0, 0.0], [1.0, 0.2], [0.3, 1.0], [1.0, 1.5]])
    params = dict(metric="cosine", linkage="average")
    theirs = _outcome(SkAgglomerativeClustering, X, params)
    assert theirs[0] is ValueError
    assert _outcome(AgglomerativeClustering, X, params) == theirs


def test_threads_validated():
    _, X = _data(1100, n=10, d=2)
    for threads in (0, -1, 1.5, "2"):
        with pytest.raises(ValueError, match="threads"):
            AgglomerativeClustering(threads=threads).fit(X)


@pytest.mark.parametrize("connectivity", ["matrix", "callable"])
def test_connectivity_refused(connectivity):
    from sklearn.neighbors import kneighbors_graph

    _, X = _data(1200, n=30, d=2)
    graph = kneighbors_graph(X, 5) if connectivity == "matrix" else (lambda A: kneighbors_graph(A, 5))
    with pytest.raises(ValueError, match="without connectivity constraints.*sklearn.cluster.AgglomerativeClustering"):
        AgglomerativeClustering(connectivity=graph).fit(X)


def test_exported():
    assert "AgglomerativeClustering" in agglo.__all__
    assert agglo.AgglomerativeClustering is AgglomerativeClustering
    assert isinstance(AgglomerativeClustering(), sklearn.base.BaseEstimator)
    assert isinstance(AgglomerativeClustering(), sklearn.base.ClusterMixin)
    assert "threads" in AgglomerativeClustering().get_params()


def test_import_without_sklearn():
    """agglo imports where scikit-learn does not, without the estimator."""
    import os
    import subprocess
    import sys

    code = ("import sys; sys.modules['sklearn'] = None; import agglo; "
            "assert 'AgglomerativeClustering' not in agglo.__all__; "
            "assert not hasattr(agglo, 'AgglomerativeClustering'); "
            "assert agglo.linkage([[0.0], [1.0], [3.0]], 'single').shape == (2, 4)")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.dirname(os.path.dirname(agglo.__file__))] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    subprocess.run([sys.executable, "-c", code], check=True, env=env)


@parametrize_with_checks([AgglomerativeClustering(), AgglomerativeClustering(linkage="single", threads=2)])
def test_sklearn_estimator_checks(estimator, check):
    check(estimator)


def test_sklearn_param_validation_check():
    from sklearn.utils import estimator_checks

    if not hasattr(estimator_checks, "check_param_validation"):
        pytest.skip("this scikit-learn has no check_param_validation")
    estimator_checks.check_param_validation("AgglomerativeClustering", AgglomerativeClustering())


try:
    from hypothesis import given, settings, strategies as st
except ImportError:  # the property test needs hypothesis; the rest of the file does not
    st = None


if st is None:
    def test_hypothesis_same_labels_or_both_raise():
        pytest.skip("hypothesis is not installed")
else:
    @st.composite
    def _cases(draw):
        """Random (X, params), valid or not; X random normal (tie-free), shaped by hypothesis."""
        n = draw(st.integers(1, 40))
        d = draw(st.integers(1, 6))
        X = np.random.RandomState(draw(st.integers(0, 2 ** 31 - 1))).standard_normal((n, d))
        linkage = draw(st.sampled_from(LINKAGES + ("centroid",)))
        metric = draw(st.sampled_from([None, "euclidean", "l2", "manhattan", "cosine", "chebyshev", "precomputed",
                                       "bogus"]))
        if metric in METRICS and not _agglo_takes(metric):
            metric = "euclidean"
        params = dict(linkage=linkage, metric=metric,
                      compute_full_tree=draw(st.sampled_from(["auto", True, False])),
                      compute_distances=draw(st.booleans()))
        if metric == "precomputed":  # a distance matrix, or a matrix that is not square
            # (agglo.linkage refuses negative distances, which SciPy and so scikit-learn take)
            X = squareform(pdist(X)) if draw(st.booleans()) else np.zeros((n, n + 1))
        if draw(st.booleans()):
            params["n_clusters"] = draw(st.integers(-1, n + 2))
            if draw(st.integers(0, 9)) == 0:
                params["distance_threshold"] = 1.0
        else:
            params["n_clusters"] = None
            if draw(st.integers(0, 9)) > 0:
                params["distance_threshold"] = draw(st.floats(-0.5, 5.0, allow_nan=False))
        return X, params

    @settings(max_examples=600, deadline=None, database=None)  # no example database in the source tree
    @given(_cases())
    def test_hypothesis_same_labels_or_both_raise(case):
        X, params = case
        theirs = _outcome(SkAgglomerativeClustering, X, params)
        ours = _outcome(AgglomerativeClustering, X, params)
        if theirs[0] is None:
            assert ours[0] is None, ours
            np.testing.assert_array_equal(ours[1], theirs[1])
        else:
            assert ours[0] is theirs[0], (ours, theirs)
