"""agglo.linkage against scipy.cluster.hierarchy.linkage: every method, random sets of 2 to 500
points in 1 to 40 dimensions (continuous, integer grids, duplicates, condensed input)."""

import numpy as np
import pytest
import scipy.cluster.hierarchy as sch
import scipy.spatial.distance as ssd

import agglo

METHODS = agglo.METHODS
SETS_PER_METHOD = 105
KINDS = ("normal", "grid", "duplicates", "condensed", "clustered")


def random_set(seed):
    """(kind, data): the data is an (N, D) array, or a condensed vector for kind 'condensed'."""
    rng = np.random.default_rng(seed)
    kind = KINDS[seed % len(KINDS)]
    n = int(rng.integers(2, 501)) if seed % 3 else int(rng.integers(2, 40))
    d = int(rng.integers(1, 41)) if seed % 4 == 0 else int(rng.integers(1, 9))
    if kind == "grid":
        x = rng.integers(0, 4, size=(n, d)).astype(float)
    elif kind == "duplicates":
        base = rng.standard_normal((max(1, n // 4), d))
        x = base[rng.integers(0, len(base), size=n)]
    elif kind == "clustered":
        centres = rng.standard_normal((5, d)) * 10
        x = centres[rng.integers(0, 5, size=n)] + rng.standard_normal((n, d)) * 0.5
    else:
        x = rng.standard_normal((n, d)) * rng.uniform(0.01, 100)
    if kind == "condensed":
        return kind, ssd.pdist(x)
    return kind, x


def clusters(z):
    """The clusters of a linkage matrix as element sets, with their heights."""
    n = len(z) + 1
    members = [frozenset([i]) for i in range(n)]
    out = {}
    for a, b, h, size in z:
        c = members[int(a)] | members[int(b)]
        assert len(c) == size
        members.append(c)
        out[c] = h
    return out


def same_clusters(z, reference):
    mine, theirs = clusters(z), clusters(reference)
    assert mine.keys() == theirs.keys()
    for c, h in theirs.items():
        assert mine[c] == pytest.approx(h, rel=1e-9, abs=1e-12)


def same_partitions(z, reference):
    """Single linkage with tied lengths: the same heights, and at every height the same flat
    clusters (which every minimum spanning tree shares)."""
    assert np.array_equal(np.sort(z[:, 2]), np.sort(reference[:, 2]))
    for h in np.unique(reference[:, 2]):
        mine = sch.fcluster(z, h, "distance")
        theirs = sch.fcluster(reference, h, "distance")
        # The same partition whatever the cluster numbers: each pairs with exactly one.
        assert len(set(zip(mine, theirs))) == len(set(mine)) == len(set(theirs))


def greedy_replay(x, z, method):
    """Each row of z merges a pair of active clusters whose Ward, centroid or median distance is
    the smallest (to 1e-9) at that point: z is a greedy tree, whichever of tied pairs it took."""
    n = len(x)
    rep = {i: x[i].astype(float) for i in range(n)}  # centroid, or the median linkage's midpoint
    sizes = {i: 1 for i in range(n)}
    for k, (a, b, h, _) in enumerate(z):
        ids = list(rep)
        c = np.array([rep[i] for i in ids])
        s = np.array([sizes[i] for i in ids], dtype=float)
        sq = ((c[:, None, :] - c[None, :, :]) ** 2).sum(-1)
        if method == "ward":
            d = np.sqrt(2 * s[:, None] * s[None, :] / (s[:, None] + s[None, :]) * sq)
        else:
            d = np.sqrt(sq)
        np.fill_diagonal(d, np.inf)
        ia, ib = ids.index(int(a)), ids.index(int(b))
        assert d[ia, ib] == pytest.approx(h, rel=1e-9, abs=1e-9)
        assert d[ia, ib] <= d.min() * (1 + 1e-9) + 1e-9
        na, nb = sizes.pop(int(a)), sizes.pop(int(b))
        ra, rb = rep.pop(int(a)), rep.pop(int(b))
        rep[n + k] = (ra + rb) / 2 if method == "median" else (na * ra + nb * rb) / (na + nb)
        sizes[n + k] = na + nb


@pytest.mark.parametrize("method", METHODS)
def test_matrix_builder_is_scipy_bit_for_bit(method):
    for seed in range(SETS_PER_METHOD):
        _, data = random_set(seed)
        reference = sch.linkage(data, method)
        z = agglo.linkage(data, method, builder="matrix")
        assert z.shape == reference.shape
        assert np.array_equal(z, reference), (method, seed)


@pytest.mark.parametrize("method", METHODS)
def test_default_builder_gives_scipy_clusters(method):
    for seed in range(SETS_PER_METHOD):
        kind, data = random_set(seed)
        reference = sch.linkage(data, method)
        z = agglo.linkage(data, method)
        assert sch.is_valid_linkage(z)
        tied = kind in ("grid", "duplicates")
        on_points = data.ndim == 2  # the k-d and centroid builders' ties, not SciPy's
        if not tied or not on_points or method not in ("ward", "centroid", "median", "single"):
            same_clusters(z, reference)
        elif method == "single":
            same_partitions(z, reference)
        elif len(data) <= 150:
            greedy_replay(data, z, method)


@pytest.mark.parametrize("method", METHODS)
def test_same_bytes_for_every_thread_count(method):
    for seed in (3, 7, 11, 26):
        _, data = random_set(seed)
        one = agglo.linkage(data, method, threads=1)
        for threads in (2, 4):
            assert agglo.linkage(data, method, threads=threads).tobytes() == one.tobytes()


def test_large_scans_split_across_threads_give_the_same_bytes():
    x = np.random.default_rng(5).integers(0, 6, size=(9000, 2)).astype(float)
    for method in ("single", "average", "median"):
        one = agglo.linkage(x, method, threads=1, builder="matrix")
        assert agglo.linkage(x, method, threads=2, builder="matrix").tobytes() == one.tobytes()
        if method == "average":
            assert np.array_equal(one, sch.linkage(x, method))


@pytest.mark.parametrize("method", ["ward", "centroid", "median"])
@pytest.mark.parametrize("kind", ["normal", "blobs", "curve"])
def test_automatic_choice_gives_the_named_builders_tree(method, kind):
    """From 3 to 16 coordinates the default samples the data to choose between the k-d tree and
    the centroid scans (or the matrix, where few rows have many coordinates); whichever it takes,
    the result is the named builder's bytes, and on tie-free data the k-d and vector builders agree."""
    for seed, d in enumerate((7, 9, 12, 16)):
        rng = np.random.default_rng(100 + seed)
        n = 600
        if kind == "normal":
            x = rng.standard_normal((n, d))
        elif kind == "blobs":
            x = rng.uniform(-10, 10, (10, d))[rng.integers(0, 10, n)] + rng.standard_normal((n, d))
        else:
            t = rng.uniform(0, 1, n)
            x = np.sin(np.outer(t, np.arange(1, d + 1))) + 1e-6 * rng.standard_normal((n, d))
        default = agglo.linkage(x, method, threads=2)
        named = agglo.automatic_builder(x, method, threads=2)["builder"]
        assert np.array_equal(default, agglo.linkage(x, method, threads=2, builder=named))
        assert np.array_equal(agglo.linkage(x, method, builder="vector"), agglo.linkage(x, method, builder="heap"))


@pytest.mark.parametrize("method", METHODS)
def test_float32_observations_give_the_bytes_of_their_float64_values(method):
    """float32 rows are read in place and widened as SciPy widens them: every builder gives the
    bytes it gives on the float64 copy, the matrix builder SciPy's rows; C order or not."""
    builders = ["auto", "matrix"] + (["vector", "heap"] if method in ("ward", "centroid", "median") else [])
    for seed in range(60):
        kind, data = random_set(seed)
        if kind == "condensed":
            continue
        x32 = data.astype(np.float32)
        x64 = x32.astype(np.float64)
        for builder in builders:
            if builder == "heap" and x32.shape[1] > 16:
                continue
            z = agglo.linkage(x32, method, builder=builder)
            assert z.tobytes() == agglo.linkage(x64, method, builder=builder).tobytes(), (seed, builder)
        assert np.array_equal(agglo.linkage(x32, method, builder="matrix"), sch.linkage(x32, method)), seed
        fortran = np.asfortranarray(x32)
        assert agglo.linkage(fortran, method).tobytes() == agglo.linkage(x64, method).tobytes()


def test_float32_observations_are_not_copied_to_float64():
    """NumPy reports its buffers to tracemalloc: a float64 copy of these 3000 x 64 float32
    points would add 1.5 MB; the result holds 96 kB."""
    import tracemalloc

    x = np.random.default_rng(3).standard_normal((3000, 64)).astype(np.float32)
    for method, builder in (("average", "matrix"), ("single", None), ("ward", "vector"), ("median", None)):
        tracemalloc.start()
        z = agglo.linkage(x, method, builder=builder)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert z.shape == (2999, 4)
        assert peak < x.nbytes, (method, peak)


def test_a_matrix_beyond_the_machines_memory_raises_memory_error():
    x = np.arange(float(1 << 22)).reshape(-1, 1)
    with pytest.raises(MemoryError, match=r"condensed distance matrix of 4194304 observations needs 65536\.0 GiB"):
        agglo.linkage(x, "average")
    with pytest.raises(MemoryError, match=r"condensed distance matrix of 4194304 observations needs"):
        agglo.linkage(x, "average", metric="cityblock")


def test_scipy_takes_the_result_unchanged():
    x = np.random.default_rng(1).standard_normal((60, 3))
    z = agglo.linkage(x, "ward")
    labels = sch.fcluster(z, 4, "maxclust")
    assert sorted(set(labels)) == [1, 2, 3, 4]
    assert np.array_equal(labels, sch.fcluster(sch.linkage(x, "ward"), 4, "maxclust"))
    c, _ = sch.cophenet(z, ssd.pdist(x))
    assert c == pytest.approx(sch.cophenet(sch.linkage(x, "ward"), ssd.pdist(x))[0], rel=1e-12)
    assert len(sch.dendrogram(z, no_plot=True)["leaves"]) == 60


def test_optimal_ordering_is_scipys():
    for seed, method in ((1, "ward"), (2, "average"), (3, "single"), (4, "centroid")):
        x = np.random.default_rng(seed).standard_normal((80, 4))
        reference = sch.linkage(x, method, optimal_ordering=True)
        assert np.array_equal(agglo.linkage(x, method, optimal_ordering=True, builder="matrix"), reference)
        z = agglo.linkage(x, method, optimal_ordering=True)
        assert np.array_equal(sch.leaves_list(z), sch.leaves_list(reference))
        assert np.array_equal(agglo.linkage(ssd.pdist(x), method, optimal_ordering=True), reference)


def test_point_builders_agree():
    x = np.random.default_rng(2).standard_normal((300, 5))
    reference = agglo.linkage(x, "ward", builder="naive")
    for builder in ("heap", "local", "parallel", "matrix", "vector"):
        same_clusters(agglo.linkage(x, "ward", builder=builder), reference)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: agglo.linkage(np.zeros((4, 2)), "upgma"), "Invalid method: upgma"),
        (lambda: agglo.linkage(np.zeros(5), "single"), "length 5"),
        (lambda: agglo.linkage(np.zeros((2, 2, 2)), "single"), "must be 1 or 2 dimensional"),
        (lambda: agglo.linkage(np.array([[0.0, 1.0], [np.nan, 2.0]]), "ward"), "observation 1, coordinate 0 is NaN"),
        (lambda: agglo.linkage(np.array([1.0, np.inf, 2.0]), "average"), "entry 1 is infinite"),
        (lambda: agglo.linkage(np.array([1.0, -1.0, 2.0]), "average"), "observations 0 and 2) is negative"),
        (lambda: agglo.linkage(np.zeros((1, 3)), "ward"), "at least 2 observations"),
        (lambda: agglo.linkage(np.zeros((5, 2)), "ward", metric="cityblock"), "requires the distance metric to be Euclidean"),
        (lambda: agglo.linkage(np.zeros((5, 2)), "average", metric="manhattan"), "Unknown Distance Metric: manhattan"),
        (lambda: agglo.linkage(np.zeros((5, 2)), "single", builder="heap"), "single linkage has no point builder"),
        (lambda: agglo.linkage(np.zeros((5, 2)), "ward", builder="kd"), "unknown linkage builder 'kd'"),
        (lambda: agglo.linkage(np.zeros((5, 2)), "ward", threads=0), "threads must be at least 1"),
        (lambda: agglo.linkage(np.zeros((5, 2)), "centroid", builder="local"), "not reducible"),
        (lambda: agglo.linkage(np.array([[1e300], [-1e300], [0.0]]), "ward", builder="matrix"), "0 and 1 overflows"),
        (lambda: agglo.linkage(np.array([[1e300], [-1e300], [0.0]]), "single"), "overflows"),
    ],
)
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError) as error:
        call()
    assert message in str(error.value)


@pytest.mark.parametrize("method", ["ward", "centroid", "median"])
def test_automatic_builder_names_the_default(method):
    # Every branch of the choice: the k-d tree at 2 coordinates and by the sample, the scans, and
    # the matrix at few rows in many coordinates; the named builder gives the default's bytes,
    # also on tied grids and at float32.
    rng = np.random.default_rng(3)
    seen = set()
    for n, d, kind in [(80, 2, "normal"), (200, 7, "normal"), (300, 3, "normal"), (600, 4, "curve"), (1200, 6, "normal"),
                       (1200, 12, "normal"), (900, 12, "curve"), (400, 30, "normal"), (3000, 20, "normal"),
                       (700, 5, "grid")]:
        if kind == "curve":
            t = rng.uniform(0, 1, (n, 1))
            x = np.sin(t * np.arange(1, d + 1) * 3.0)
        elif kind == "grid":
            x = rng.integers(0, 3, size=(n, d)).astype(float)
        else:
            x = rng.standard_normal((n, d))
        for data in (x, x.astype(np.float32)):
            choice = agglo.automatic_builder(data, method, threads=2)
            assert set(choice) == {"builder", "kd_sample_fraction", "kd_crossover"}
            assert (choice["kd_sample_fraction"] is None) == (d <= 2 or d > 16 or n < 256)
            seen.add(choice["builder"])
            z = agglo.linkage(data, method, threads=2)
            assert np.array_equal(z, agglo.linkage(data, method, threads=2, builder=choice["builder"])), (n, d, kind)
    assert {"vector", "matrix"} <= seen and seen & {"parallel", "heap"}


def test_automatic_builder_refuses_what_linkage_refuses():
    x = np.random.default_rng(1).standard_normal((50, 3))
    for bad in ("single", "average", "nonsense"):
        with pytest.raises(ValueError):
            agglo.automatic_builder(x, bad)
    for shape in ((1, 3), (5, 0), (6,)):
        with pytest.raises(ValueError):
            agglo.automatic_builder(np.zeros(shape), "ward")
    y = x.copy()
    y[7, 1] = np.nan
    with pytest.raises(ValueError):
        agglo.automatic_builder(y, "ward")


def test_release_memory_gives_back_the_kept_matrix():
    """A matrix method keeps its buffer for the next call (the same result from it) until
    release_memory frees it."""
    rng = np.random.default_rng(5)
    x, y = rng.standard_normal((600, 3)), rng.standard_normal((300, 5))
    agglo.release_memory()
    fresh = agglo.linkage(y, "average")
    agglo.linkage(x, "complete")
    np.testing.assert_array_equal(agglo.linkage(y, "average"), fresh)
    kept = agglo.release_memory()
    assert kept >= 600 * 599 // 2 * 8
    assert agglo.release_memory() == 0
