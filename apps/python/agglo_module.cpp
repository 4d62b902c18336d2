// agglo._core: the compiled half of the Python module; agglo/__init__.py checks arguments the
// SciPy way and calls these.

#include <agglo/config.hpp>
#include <agglo/core/error.hpp>
#include <agglo/runtime/linkage.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/task_arena.h>

#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Runs `build` without the GIL in an arena of `threads` threads (all cores when absent).
template <class Build>
std::vector<agglo::LinkageRow> in_arena(std::optional<int> threads, Build&& build) {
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

py::array_t<double> linkage_points(const DoubleArray& x, const std::string& method, std::optional<int> threads,
                                   const std::string& builder) {
    if (x.ndim() != 2) throw py::value_error("observations must be a 2-D array");
    agglo::PointTable points;
    points.dimension = static_cast<std::size_t>(x.shape(1));
    points.values.assign(x.data(), x.data() + x.size());
    if (points.dimension == 0 && x.shape(0) > 0)
        throw py::value_error("observations have no coordinates (shape (N, 0))");
    const agglo::Linkage linkage = agglo::parse_linkage(method);
    const agglo::LinkageOptions options = agglo::parse_linkage_builder(builder);
    return to_array(in_arena(threads, [&] { return agglo::linkage(linkage, points, options); }));
}

py::array_t<double> linkage_condensed(const DoubleArray& y, const std::string& method, std::optional<int> threads) {
    if (y.ndim() != 1) throw py::value_error("a condensed distance matrix must be a 1-D array");
    const agglo::Linkage linkage = agglo::parse_linkage(method);
    // The builders only read the matrix: NumPy's buffer, not a copy (the forcecast above copies
    // only what is not already C-ordered float64).
    const agglo::CondensedView matrix{{y.data(), static_cast<std::size_t>(y.size())},
                                      agglo::observations_of_condensed(static_cast<std::size_t>(y.size()))};
    return to_array(in_arena(threads, [&] { return agglo::linkage(linkage, matrix); }));
}

} // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "agglo's exact hierarchical clustering (the compiled part of the agglo package)";
    m.attr("__version__") = AGGLO_VERSION_STRING;
    py::register_exception<agglo::InputError>(m, "InputError", PyExc_ValueError);
    m.def("linkage_points", &linkage_points, py::arg("X"), py::arg("method"), py::arg("threads") = py::none(),
          py::arg("builder") = "auto", "Linkage matrix of the rows of X (float64, C order) under Euclidean distances.");
    m.def("linkage_condensed", &linkage_condensed, py::arg("y"), py::arg("method"), py::arg("threads") = py::none(),
          "Linkage matrix of a condensed distance matrix as scipy.spatial.distance.pdist returns it.");
}
