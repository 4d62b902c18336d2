// libFuzzer target: the CSV point reader (agglo::read_csv_points) on arbitrary bytes.
// Contract checked: it returns a well-formed table or throws agglo::InputError with a
// "NAME:..." message; nothing else (no crash, no other exception, no absurd allocation -- the
// fuzzer's -rss_limit_mb and -malloc_limit_mb catch the latter). Small tables of 1 to 3
// columns are clustered too, and the heap, locally-ordered and naive trees must agree.
// Built with clang -fsanitize=fuzzer by tests/fuzz/run.sh; the same entry point is replayed
// over tests/fuzz/regressions/csv/ by ctest (replay_main.cpp).

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/io/csv_points.hpp>

#include <array>
#include <vector>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace {

[[noreturn]] void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz_csv: %s\n", what.c_str());
    std::abort();
}

/// Clusters the table's rows as D-dimensional points: Ward by naive, heap and locally-ordered,
/// centroid by naive and heap; the trees must agree and validate.
template <std::size_t D>
void cluster_rows(const agglo::PointTable& table) {
    using Point = std::array<double, D>;
    std::vector<Point> points(table.rows());
    for (std::size_t i = 0; i < points.size(); ++i)
        for (std::size_t k = 0; k < D; ++k) points[i][k] = table.values[i * D + k];
    using W = agglo::Ward<Point>;
    using C = agglo::Centroid<Point>;
    const auto naive = agglo::NaiveBuilder::build<W>(points);
    if (!agglo::validate(naive, points.size(), false)) fail("ward tree does not validate");
    if (!agglo::identical(naive, agglo::HeapBuilder::build<W>(points)) ||
        !agglo::identical(naive, agglo::LocallyOrderedBuilder::build<W>(points)))
        fail("ward trees differ");
    if (!agglo::identical(agglo::NaiveBuilder::build<C>(points), agglo::HeapBuilder::build<C>(points)))
        fail("centroid trees differ");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::istringstream input(std::string(reinterpret_cast<const char*>(data), size));
    agglo::PointTable table;
    try {
        table = agglo::read_csv_points(input, "fuzz.csv");
    } catch (const agglo::InputError& e) {
        const std::string message = e.what();
        if (!message.starts_with("fuzz.csv:")) fail("message does not name the file: " + message);
        if (message.find('\n') != std::string::npos) fail("message spans lines: " + message);
        return 0;
    } catch (const std::exception& e) {
        fail(std::string("not an InputError: ") + e.what());
    }
    if (table.dimension == 0 || table.dimension > agglo::CsvLimits{}.max_line_bytes + 1) fail("bad dimension");
    if (table.values.empty() || table.values.size() % table.dimension != 0) fail("bad table size");
    for (double v : table.values)
        if (!std::isfinite(v)) fail("non-finite value accepted");
    // Small tables are clustered too. Coordinates beyond 1e100 are left out: their squared
    // distances and sums can overflow double, which the engine fuzzer covers (STABILITY.md).
    bool moderate = true;
    for (double v : table.values) moderate = moderate && std::fabs(v) <= 1e100;
    if (moderate && table.rows() <= 40) {
        try {
            if (table.dimension == 1) cluster_rows<1>(table);
            if (table.dimension == 2) cluster_rows<2>(table);
            if (table.dimension == 3) cluster_rows<3>(table);
        } catch (const std::exception& e) {
            fail(std::string("clustering threw ") + e.what());
        }
    }
    return 0;
}
