// agglo._core: the compiled half of the Python module; agglo/__init__.py checks arguments the
// SciPy way and calls these.

#include <agglo/config.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/pdist.hpp>
#include <agglo/runtime/linkage.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/task_arena.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Runs `build` without the GIL in an arena of `threads` threads (all cores when absent).
template <class Build>
auto in_arena(std::optional<int> threads, Build&& build) {
    if (threads && *threads < 1) throw py::value_error("threads must be at least 1, got " + std::to_string(*threads));
    py::gil_scoped_release release;
    tbb::task_arena arena(threads ? *threads : tbb::task_arena::automatic);
    return arena.execute([&] { return build(); });
}

/// The (N-1) x 4 float64 linkage matrix of SciPy.
py::array_t<double> to_array(const std::vector<agglo::LinkageRow>& rows) {
    py::array_t<double> z({static_cast<py::ssize_t>(rows.size()), py::ssize_t{4}});
    auto out = z.mutable_unchecked<2>();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto r = static_cast<py::ssize_t>(i);
        out(r, 0) = double(rows[i].id1);
        out(r, 1) = double(rows[i].id2);
        out(r, 2) = rows[i].height;
        out(r, 3) = double(rows[i].size);
    }
    return z;
}

/// The columns of a 2-D observation array; ValueError with `not_2d` for any other shape, and for
/// no coordinates.
std::size_t observation_columns(const py::array& x, const char* not_2d) {
    if (x.ndim() != 2) throw py::value_error(not_2d);
    if (x.shape(1) == 0) throw py::value_error("observations have no coordinates (shape (N, 0))");
    return static_cast<std::size_t>(x.shape(1));
}

/// The rows of a C-ordered float64 array of `dimension` columns, in NumPy's buffer.
agglo::PointRows<double> rows_of(const DoubleArray& rows, std::size_t dimension) {
    return {{rows.data(), static_cast<std::size_t>(rows.size())}, dimension};
}

/// run(rows) on the rows of the 2-D array `x` in NumPy's buffer: a C-ordered float32 array as
/// it is (the engine widens each coordinate as SciPy's conversion to float64 does), anything
/// else converted to C-ordered float64 only where it is not that already. `x` holds the buffer
/// while `run` reads it.
template <class Run>
auto with_rows(const py::array& x, Run&& run) {
    const std::size_t dimension = observation_columns(x, "observations must be a 2-D array");
    using FloatArray = py::array_t<float, py::array::c_style>;
    if (FloatArray::check_(x)) {
        const auto rows = py::reinterpret_borrow<FloatArray>(x);
        return run(agglo::PointRows<float>{{rows.data(), static_cast<std::size_t>(rows.size())}, dimension});
    }
    const auto rows = DoubleArray::ensure(x);
    if (!rows) throw py::error_already_set();
    return run(rows_of(rows, dimension));
}

/// A 1-D array (the caller checks ndim) as a condensed matrix. The builders only read it:
/// NumPy's buffer, not a copy (DoubleArray's forcecast copies only what is not already
/// C-ordered float64).
agglo::CondensedView condensed_view(const DoubleArray& y) {
    return {{y.data(), static_cast<std::size_t>(y.size())},
            agglo::observations_of_condensed(static_cast<std::size_t>(y.size()))};
}

py::array_t<double> linkage_points(const py::array& x, const std::string& method, std::optional<int> threads,
                                   const std::string& builder) {
    const agglo::Linkage linkage = agglo::parse_linkage(method);
    const agglo::LinkageOptions options = agglo::parse_linkage_builder(builder);
    return with_rows(x, [&](auto points) {
        return to_array(in_arena(threads, [&] { return agglo::linkage(linkage, points, options); }));
    });
}

/// The builder linkage_points takes by default for a point method, and the k-d sample it
/// weighed where it ran one.
py::dict automatic_builder(const py::array& x, const std::string& method, std::optional<int> threads) {
    const agglo::Linkage linkage = agglo::parse_linkage(method);
    return with_rows(x, [&](auto points) {
        std::optional<agglo::KdSample> sample;
        const agglo::LinkageOptions chosen = in_arena(threads, [&] {
            agglo::KdSample taken{-1, -1};
            const agglo::LinkageOptions options = agglo::automatic_linkage(linkage, points, &taken);
            if (taken.fraction >= 0) sample = taken;
            return options;
        });
        py::dict out;
        out["builder"] = std::string(agglo::name_of(chosen));
        out["kd_sample_fraction"] = sample ? py::object(py::float_(sample->fraction)) : py::none();
        out["kd_crossover"] = sample ? py::object(py::float_(sample->crossover)) : py::none();
        return out;
    });
}

py::array_t<double> linkage_condensed(const DoubleArray& y, const std::string& method, std::optional<int> threads) {
    if (y.ndim() != 1) throw py::value_error("a condensed distance matrix must be a 1-D array");
    const agglo::Linkage linkage = agglo::parse_linkage(method);
    const agglo::CondensedView matrix = condensed_view(y);
    return to_array(in_arena(threads, [&] { return agglo::linkage(linkage, matrix); }));
}

py::array_t<double> single_linkage_walk_points(const py::array& x, std::optional<int> threads) {
    return with_rows(x, [&](auto points) {
        return to_array(in_arena(threads, [&] { return agglo::single_linkage_walk(points); }));
    });
}

py::array_t<double> single_linkage_walk_condensed(const DoubleArray& y, std::optional<int> threads) {
    if (y.ndim() != 1) throw py::value_error("a condensed distance matrix must be a 1-D array");
    const agglo::CondensedView matrix = condensed_view(y);
    return to_array(in_arena(threads, [&] { return agglo::single_linkage_walk(matrix); }));
}

/// A 1-D float64 parameter vector of pdist (w, V, or VI flattened in C order).
std::optional<std::vector<double>> to_vector(const std::optional<DoubleArray>& a, int ndim, const char* name) {
    if (!a) return std::nullopt;
    if (a->ndim() != ndim)
        throw py::value_error(std::string(name) + " must be " + std::to_string(ndim) + "-dimensional, got " +
                              std::to_string(a->ndim()) + " dimensions");
    return std::vector<double>(a->data(), a->data() + a->size());
}

py::array_t<double> pdist(const DoubleArray& x, const std::string& metric, std::optional<double> p,
                          const std::optional<DoubleArray>& w, const std::optional<DoubleArray>& v,
                          const std::optional<DoubleArray>& vi, std::optional<int> threads) {
    const agglo::PointRows<double> points = rows_of(x, observation_columns(x, "A 2-dimensional array must be passed."));
    const agglo::PdistMetric parsed = agglo::parse_pdist_metric(metric);
    if (vi && (vi->ndim() != 2 || vi->shape(0) != x.shape(1) || vi->shape(1) != x.shape(1)))
        throw py::value_error("VI must be a " + std::to_string(x.shape(1)) + " x " + std::to_string(x.shape(1)) +
                              " matrix (the inverse covariance of the coordinates)");
    const agglo::PdistOptions options{p, to_vector(w, 1, "w"), to_vector(v, 1, "V"), to_vector(vi, 2, "VI")};
    // The array takes the engine's vector over, not a copy: at n observations it holds
    // n (n - 1) / 2 doubles, which a copy would double at its peak.
    agglo::CondensedMatrix matrix = in_arena(threads, [&] { return agglo::pdist(points, parsed, options); });
    auto* values = new std::vector<double>(std::move(matrix.values));
    const py::capsule owner(values, [](void* p) { delete static_cast<std::vector<double>*>(p); });
    return py::array_t<double>(static_cast<py::ssize_t>(values->size()), values->data(), owner);
}

} // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "agglo's exact hierarchical clustering (the compiled part of the agglo package)";
    m.attr("__version__") = AGGLO_VERSION_STRING;
    py::register_exception<agglo::InputError>(m, "InputError", PyExc_ValueError);
    py::register_exception<agglo::MemoryError>(m, "MemoryError", PyExc_MemoryError);
    m.def("linkage_points", &linkage_points, py::arg("X"), py::arg("method"), py::arg("threads") = py::none(),
          py::arg("builder") = "auto",
          "Linkage matrix of the rows of X (float32 read in place, else as C-ordered float64) under Euclidean "
          "distances.");
    m.def("automatic_builder", &automatic_builder, py::arg("X"), py::arg("method"), py::arg("threads") = py::none(),
          "The builder linkage_points(X, method, threads) takes by default (ward, centroid, median), with the k-d "
          "sample it weighed.");
    m.def("linkage_condensed", &linkage_condensed, py::arg("y"), py::arg("method"), py::arg("threads") = py::none(),
          "Linkage matrix of a condensed distance matrix as scipy.spatial.distance.pdist returns it.");
    m.def("single_linkage_walk_points", &single_linkage_walk_points, py::arg("X"), py::arg("threads") = py::none(),
          "Single linkage of the rows of X (Euclidean) as scikit-learn's estimator orders each merge's children.");
    m.def("single_linkage_walk_condensed", &single_linkage_walk_condensed, py::arg("y"),
          py::arg("threads") = py::none(), "The same from a condensed distance matrix.");
    m.def("pdist", &pdist, py::arg("X"), py::arg("metric"), py::arg("p") = py::none(), py::arg("w") = py::none(),
          py::arg("V") = py::none(), py::arg("VI") = py::none(), py::arg("threads") = py::none(),
          "scipy.spatial.distance.pdist(X, metric, p=, w=, V=, VI=) of the rows of X (float64, C order); "
          "V and VI have no default here (agglo's Python side computes SciPy's).");
    m.def("release_memory", &agglo::release_kept_memory,
          "Frees the matrix buffer kept for the next call (lazily freed pages); returns its size in bytes.");
    py::dict aliases;
    for (const auto& [alias, metric] : agglo::pdist_metric_aliases())
        aliases[py::str(alias)] = py::str(std::string(agglo::pdist_metric_name(metric)));
    m.attr("PDIST_METRICS") = aliases;
}
