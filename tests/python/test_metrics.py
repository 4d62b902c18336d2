"""agglo's pdist metrics (agglo._core.pdist, through agglo._pdist, which adds SciPy's defaults)
against scipy.spatial.distance.pdist, and agglo.linkage(X, method, metric) against
scipy.cluster.hierarchy.linkage: every metric name of SciPy 1.10, 60 seeded sets each (2 to 80
observations in 1 to 30 dimensions: continuous, integer grids with ties, duplicates, boolean
data), with weights and p where pdist takes them; a callable metric; the errors SciPy raises;
and a hypothesis search over shapes, magnitudes and NaN/inf."""

import warnings

import numpy as np
import pytest
import scipy.cluster.hierarchy as sch
import scipy.spatial.distance as ssd
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import agglo

SETS_PER_METRIC = 60
BOOLEAN = ("dice", "kulczynski1", "kulsinski", "rogerstanimoto", "russellrao", "sokalmichener", "sokalsneath", "yule")
NUMERIC = ("braycurtis", "canberra", "chebyshev", "cityblock", "correlation", "cosine", "euclidean", "hamming",
           "jaccard", "jensenshannon", "mahalanobis", "minkowski", "seuclidean", "sqeuclidean")
METRICS = NUMERIC + BOOLEAN
#: Metrics whose weighted form SciPy evaluates in Python with NumPy's pairwise sums: agglo sums
#: in order, so these agree to rounding, not bit for bit.
WEIGHTED_IN_PYTHON = ("correlation", "cosine", "jaccard") + BOOLEAN
#: Metrics pdist takes no weights for.
UNWEIGHTED = ("jensenshannon", "mahalanobis", "seuclidean")
LINKAGE_METHODS = ("single", "complete", "average", "weighted")


@pytest.fixture(autouse=True)
def quiet():
    """SciPy's own warnings (kulsinski's deprecation, 0/0 in NumPy) are not under test."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with np.errstate(all="ignore"):
            yield


def random_set(metric, seed):
    """An (N, D) float64 array for `metric`: boolean-valued for the boolean metrics (and some of
    hamming's and jaccard's), non-negative for jensenshannon, N > D for mahalanobis."""
    rng = np.random.default_rng([seed, METRICS.index(metric)])
    n = int(rng.integers(2, 81)) if seed % 3 else int(rng.integers(2, 12))
    d = int(rng.integers(1, 31)) if seed % 4 == 0 else int(rng.integers(1, 8))
    if metric == "mahalanobis":
        n = max(n, d + 2)
    kind = 3 if metric == "mahalanobis" else seed % 4  # a singular covariance has no VI
    if metric in BOOLEAN or (metric in ("hamming", "jaccard") and kind < 2):
        x = (rng.random((n, d)) < rng.uniform(0.2, 0.8)).astype(float)
        if kind == 1 and metric not in BOOLEAN:
            x *= rng.integers(-2, 3, size=(n, d))  # numeric hamming and jaccard: values, not bits
    elif kind == 1:
        x = rng.integers(0, 4, size=(n, d)).astype(float)  # a grid: tied distances
    elif kind == 2:
        base = rng.standard_normal((max(1, n // 3), d))
        x = base[rng.integers(0, len(base), size=n)]  # duplicated rows
    else:
        x = rng.standard_normal((n, d)) * rng.uniform(0.01, 100)
    if metric == "jensenshannon":
        x = np.abs(x) + (rng.random((n, d)) < 0.5)  # non-negative, no zero row
    if metric == "sokalsneath" or (metric in ("cosine", "correlation", "dice", "yule", "kulczynski1") and kind != 3):
        x[:, 0] = 1.0 + rng.random(n)  # no zero (or constant) rows: SciPy gives NaN there, tested below
    return x


def same(mine, theirs, exact):
    assert mine.shape == theirs.shape
    if exact:
        assert np.array_equal(mine, theirs, equal_nan=True), np.flatnonzero(mine != theirs)[:5]
    else:
        np.testing.assert_allclose(mine, theirs, rtol=1e-12, atol=0, equal_nan=True)


@pytest.mark.parametrize("metric", METRICS)
def test_pdist_is_scipys(metric):
    for seed in range(SETS_PER_METRIC):
        x = random_set(metric, seed)
        same(agglo._pdist(x, metric), ssd.pdist(x, metric), exact=True)


@pytest.mark.parametrize("metric", [m for m in METRICS if m not in UNWEIGHTED])
def test_weighted_pdist_is_scipys(metric):
    for seed in range(SETS_PER_METRIC):
        x = random_set(metric, seed)
        rng = np.random.default_rng(seed)
        w = rng.uniform(0.1, 3.0, size=x.shape[1])
        if seed % 5 == 0 and len(w) > 1 and metric != "sokalsneath":
            w[rng.integers(0, len(w))] = 0.0  # a zero weight (not all: SciPy divides by their sum)
        same(agglo._pdist(x, metric, w=w), ssd.pdist(x, metric, w=w), exact=metric not in WEIGHTED_IN_PYTHON)


@pytest.mark.parametrize("p", [0.5, 1.0, 1.5, 2.0, 3.0, 7.25, np.inf])
def test_minkowski_p_is_scipys(p):
    for seed in range(SETS_PER_METRIC):
        x = random_set("minkowski", seed)
        same(agglo._pdist(x, "minkowski", p=p), ssd.pdist(x, "minkowski", p=p), exact=True)
        w = np.random.default_rng(seed).uniform(0, 2, size=x.shape[1])
        same(agglo._pdist(x, "minkowski", p=p, w=w), ssd.pdist(x, "minkowski", p=p, w=w), exact=True)


def test_given_v_and_vi_are_scipys():
    for seed in range(SETS_PER_METRIC):
        x = random_set("mahalanobis", seed)
        rng = np.random.default_rng(seed)
        v = rng.uniform(0.1, 5, size=x.shape[1])
        same(agglo._pdist(x, "seuclidean", V=v), ssd.pdist(x, "seuclidean", V=v), exact=True)
        a = rng.standard_normal((x.shape[1], x.shape[1]))
        vi = a @ a.T + np.eye(x.shape[1])
        same(agglo._pdist(x, "mahalanobis", VI=vi), ssd.pdist(x, "mahalanobis", VI=vi), exact=True)


def test_every_alias_is_scipys():
    x = random_set("euclidean", 5)
    xb = random_set("dice", 5)
    for alias, info in ssd._METRIC_ALIAS.items():
        data = xb if info.canonical_name in BOOLEAN else x
        if info.canonical_name == "mahalanobis":
            data = random_set("mahalanobis", 5)
        for name in (alias, alias.upper()):
            same(agglo._pdist(data, name), ssd.pdist(data, name), exact=True)
    assert dict(agglo._core.PDIST_METRICS) == {a: i.canonical_name for a, i in ssd._METRIC_ALIAS.items()}


def test_zero_rows_give_scipys_nan_and_inf():
    x = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 0.0], [-1.0, 3.0, 3.0], [2.0, 2.0, 2.0]])
    for metric in METRICS:
        if metric != "mahalanobis":
            same(agglo._pdist(x, metric), ssd.pdist(x, metric), exact=True)
    bad = np.array([[np.nan, 1.0], [np.inf, 2.0], [1.0, -np.inf], [0.0, 0.0]])
    for metric in METRICS:
        if metric not in ("mahalanobis", "seuclidean"):
            same(agglo._pdist(bad, metric), ssd.pdist(bad, metric), exact=True)


@pytest.mark.parametrize("metric", METRICS)
def test_linkage_is_scipys(metric):
    for seed in range(0, SETS_PER_METRIC, 2):
        x = random_set(metric, seed)
        d = ssd.pdist(x, metric)
        for method in LINKAGE_METHODS:
            if not np.all(np.isfinite(d)):
                with pytest.raises(ValueError):
                    sch.linkage(x, method, metric)
                with pytest.raises(ValueError, match="must contain only finite values"):
                    agglo.linkage(x, method, metric)
                continue
            reference = sch.linkage(x, method, metric)
            # The distances are SciPy's bits and the matrix builders are SciPy's algorithms:
            # the same rows, ties included. (Euclidean takes agglo's point path, whose default
            # builder may take another of tied merges: its matrix builder is SciPy's.)
            z = agglo.linkage(x, method, metric, builder="matrix" if metric == "euclidean" else None)
            assert np.array_equal(z, reference), (metric, method, seed)


def test_euclidean_aliases_and_ward_centroid_median():
    x = random_set("euclidean", 3)
    for method in ("ward", "centroid", "median"):
        z = agglo.linkage(x, method, "euclidean", builder="matrix")
        assert np.array_equal(z, sch.linkage(x, method, "euclidean"))
        for metric in ("euclid", "Euclidean", "cityblock", "cosine", ssd.euclidean, lambda u, v: 1.0):
            with pytest.raises(ValueError) as theirs:
                sch.linkage(x, method, metric)
            with pytest.raises(ValueError) as mine:
                agglo.linkage(x, method, metric)
            assert str(mine.value) == str(theirs.value)
    for method in LINKAGE_METHODS:
        assert np.array_equal(agglo.linkage(x, method, "euclid"), sch.linkage(x, method, "euclid"))


def test_callable_metric_is_scipys():
    x = random_set("cityblock", 7)
    metrics = [
        lambda u, v: float(np.abs(u - v).sum() ** 0.5),
        ssd.cityblock,
        ssd.seuclidean,  # named 'seuclidean': pdist passes it V
        ssd.hamming,  # named 'hamming': pdist passes it w = ones
        ssd.minkowski,  # p = 2
        ssd.dice,  # named 'dice': pdist gives it boolean rows
    ]
    for metric in metrics:
        same(agglo._pdist(x, metric), ssd.pdist(x, metric), exact=True)
        for method in LINKAGE_METHODS:
            assert np.array_equal(agglo.linkage(x, method, metric), sch.linkage(x, method, metric))
    xm = random_set("mahalanobis", 7)
    same(agglo._pdist(xm, ssd.mahalanobis), ssd.pdist(xm, ssd.mahalanobis), exact=True)
    # The test_ metrics: SciPy's Python functions, as pdist runs them.
    for name in ("test_euclidean", "test_sokalsneath", "TEST_seuclidean"):
        same(agglo._pdist(x, name), ssd.pdist(x, name), exact=True)


@pytest.mark.parametrize(
    "call",
    [
        lambda f: f(np.zeros((5, 2)), "single", "manhattan"),
        lambda f: f(np.zeros((5, 2)), "average", "test_manhattan"),
        lambda f: f(np.zeros((5, 2)), "average", 3),
        lambda f: f(np.zeros((5, 2)), "ward", "cityblock"),
        lambda f: f(np.zeros((5, 2)), "centroid", ssd.cityblock),
        lambda f: f(np.zeros((2, 3)), "single", "mahalanobis"),  # too few observations
        lambda f: f(np.zeros((1, 3)), "single", "cosine"),
        lambda f: f(np.zeros((4, 3)), "single", "cosine"),  # NaN distances
        lambda f: f(np.array([[1.0, -1.0], [1.0, 2.0]]), "single", "jensenshannon"),  # inf
        lambda f: f(np.array([[np.nan, 1.0], [1.0, 2.0], [3.0, 3.0]]), "average", "cityblock"),
        lambda f: f(np.zeros((5, 2)), "bogus", "cityblock"),
    ],
)
def test_errors_are_scipys(call):
    with pytest.raises(Exception) as theirs:
        call(sch.linkage)
    with pytest.raises(Exception) as mine:
        call(agglo.linkage)
    assert type(mine.value) is type(theirs.value) or isinstance(mine.value, type(theirs.value))
    if "Unknown" in str(theirs.value) or "requires" in str(theirs.value) or "too small" in str(theirs.value):
        assert str(mine.value) == str(theirs.value)


def test_same_bytes_for_every_thread_count():
    x = np.random.default_rng(2).standard_normal((700, 6))
    for metric in ("correlation", "mahalanobis", "canberra", "yule"):
        one = agglo._pdist(x, metric, threads=1)
        for threads in (2, 4):
            assert agglo._pdist(x, metric, threads=threads).tobytes() == one.tobytes()


def test_binding_checks_its_parameters():
    x = np.ones((4, 3))
    for kwargs, message in [
        (dict(metric="cityblock", w=np.ones(2)), "has 2 entries, expected 3"),
        (dict(metric="cityblock", w=-np.ones(3)), "non-negative"),
        (dict(metric="seuclidean", V=np.ones(2)), "has 2 entries, expected 3"),
        (dict(metric="mahalanobis", VI=np.ones((2, 2))), "VI must be a 3 x 3 matrix"),
        (dict(metric="jensenshannon", w=np.ones(3)), "takes no weights"),
        (dict(metric="minkowski", p=0.0), "p must be greater than 0"),
        (dict(metric="cosine", p=3.0), "takes no parameter p"),
    ]:
        with pytest.raises(ValueError, match=message):
            agglo._pdist(x, **kwargs)
    with pytest.raises(ValueError, match="seuclidean needs the variance vector V"):
        agglo._core.pdist(x, "seuclidean")


def outcome(f):
    """('ok', Z) or ('error', the exception's class)."""
    try:
        return "ok", f()
    except (ValueError, TypeError, ZeroDivisionError, np.linalg.LinAlgError) as error:
        return "error", type(error)


_finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
_special = st.sampled_from([np.nan, np.inf, -np.inf, 0.0, -0.0, 1.0])


@st.composite
def observations(draw):
    n = draw(st.integers(1, 9))
    d = draw(st.integers(1, 12))
    scale = draw(st.sampled_from([1e-300, 1e-8, 1.0, 1e8, 1e300]))
    values = draw(hnp.arrays(np.float64, (n, d), elements=st.integers(-3, 3).map(float)))
    x = values * scale
    if draw(st.booleans()):
        x = draw(hnp.arrays(np.float64, (n, d), elements=_finite))
    if draw(st.booleans()):
        i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, d - 1))
        x[i, j] = draw(_special)
    return x


@settings(max_examples=4000, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(x=observations(), metric=st.sampled_from(METRICS), method=st.sampled_from(LINKAGE_METHODS + ("ward",)))
def test_property_linkage_is_scipys_or_fails_as_scipy_does(x, metric, method):
    # Euclidean takes agglo's point path, whose default builder may take another of tied merges.
    options = {"builder": "matrix"} if metric == "euclidean" else {}
    theirs = outcome(lambda: sch.linkage(x, method, metric))
    mine = outcome(lambda: agglo.linkage(x, method, metric, **options))
    if mine[0] == "error" and theirs[0] == "ok":
        # Merge heights that overflow: SciPy writes inf (or, its chains broken by inf, an
        # invalid tree); agglo's builders refuse them, as for condensed input (test_linkage.py's
        # "overflows" cases).
        z = theirs[1]
        near_overflow = np.max(ssd.pdist(x, metric)) > 1e300
        assert near_overflow or not np.all(np.isfinite(z)) or not sch.is_valid_linkage(z), (mine, theirs)
        assert issubclass(mine[1], ValueError)
        return
    assert mine[0] == theirs[0], (mine, theirs)
    if theirs[0] == "ok":
        assert np.array_equal(mine[1], theirs[1])
    else:
        assert issubclass(mine[1], theirs[1]) or issubclass(theirs[1], mine[1]), (mine, theirs)


@pytest.mark.parametrize("metric", ["cityblock", "cosine", "chebyshev", lambda u, v: float(np.abs(u - v).max())])
def test_optimal_ordering_uses_the_metrics_distances(metric):
    """optimal_ordering reorders by the distances the tree was built from, as SciPy's does, not
    by Euclidean distances of the observations."""
    rng = np.random.default_rng(7)
    for n in (5, 12, 30):
        X = rng.standard_normal((n, 4))
        expected = sch.linkage(X, "average", metric, optimal_ordering=True)
        got = agglo.linkage(X, "average", metric, optimal_ordering=True)
        np.testing.assert_array_equal(got[:, [0, 1, 3]], expected[:, [0, 1, 3]])
        np.testing.assert_allclose(got[:, 2], expected[:, 2], rtol=1e-12, atol=0)
