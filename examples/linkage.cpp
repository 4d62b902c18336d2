// A data analyst's hierarchical clustering from C++: scipy.cluster.hierarchy.linkage's result
// for Ward and average linkage, written as text that np.loadtxt reads back, e.g.
//   Z = np.loadtxt("linkage_ward.txt"); scipy.cluster.hierarchy.fcluster(Z, 3, "maxclust")
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/runtime/linkage.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

namespace {

constexpr std::size_t blobs = 3, per_blob = 400, dimension = 5;

// SciPy's format: one row per merge, id1 id2 height size, ids below N are observations and
// N + i the cluster row i made. %.17g keeps every height exactly through the text file.
bool write_scipy(const char* path, const std::vector<agglo::LinkageRow>& rows) {
    std::FILE* file = std::fopen(path, "w");
    if (!file) return false;
    for (const agglo::LinkageRow& r : rows)
        std::fprintf(file, "%llu %llu %.17g %llu\n", static_cast<unsigned long long>(r.id1),
                     static_cast<unsigned long long>(r.id2), r.height, static_cast<unsigned long long>(r.size));
    return std::fclose(file) == 0;
}

// What a user relies on downstream (fcluster, dendrogram): N - 1 rows, children before their
// parents, sizes that add up, heights that never fall (true for Ward and average linkage, not
// for centroid or median), and, for this data, 3 flat clusters that are the 3 blobs.
int check(const char* method, const std::vector<agglo::LinkageRow>& rows, std::size_t n) {
    int failures = rows.size() == n - 1 ? 0 : 1;
    std::vector<std::uint64_t> size(n, 1), parent(2 * n - 1);
    std::iota(parent.begin(), parent.end(), 0);
    for (std::size_t i = 0; i < rows.size() && !failures; ++i) {
        const agglo::LinkageRow& r = rows[i];
        if (!(r.id1 < r.id2 && r.id2 < n + i) || r.size != size[r.id1] + size[r.id2]) ++failures;
        else if (i > 0 && r.height < rows[i - 1].height) ++failures;
        size.push_back(r.size);
        // Union-find over all but the last two merges: the clusters fcluster(Z, 3, "maxclust") gives.
        if (i + 2 < rows.size()) parent[r.id1] = parent[r.id2] = n + i;
    }
    if (failures || rows.back().size != n) {
        std::fprintf(stderr, "%s: not a valid linkage matrix over %zu points\n", method, n);
        return 1;
    }
    auto root = [&](std::size_t i) {
        while (parent[i] != i) i = parent[i];
        return i;
    };
    for (std::size_t i = 0; i < n; ++i)
        if (root(i) != root(i - i % per_blob)) ++failures; // a blob split between flat clusters
    std::vector<std::size_t> tops;
    for (std::size_t b = 0; b < blobs; ++b) tops.push_back(root(b * per_blob));
    if (tops[0] == tops[1] || tops[0] == tops[2] || tops[1] == tops[2]) ++failures; // blobs merged
    std::printf("%s: %zu rows, heights %.4g to %.4g, 3 flat clusters %s the 3 blobs\n", method, rows.size(),
                rows.front().height, rows.back().height, failures ? "are NOT" : "are");
    return failures;
}

} // namespace

int main() {
    // Three well-separated Gaussian blobs in 5 dimensions, point i in blob i / per_blob.
    // PointTable is the run-time-dimension input: row-major, `dimension` values per point.
    agglo::PointTable points{dimension, {}};
    std::mt19937_64 random(7);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (std::size_t b = 0; b < blobs; ++b)
        for (std::size_t i = 0; i < per_blob; ++i)
            for (std::size_t k = 0; k < dimension; ++k) points.values.push_back(10.0 * double(k == b) + noise(random));
    const std::size_t n = points.rows();

    // linkage() picks the fastest exact algorithm for the method and runs in the caller's
    // oneTBB arena (all cores here); its rows are SciPy's, heights on SciPy's scale.
    const std::vector<agglo::LinkageRow> ward = agglo::linkage(agglo::Linkage::ward, points);
    const std::vector<agglo::LinkageRow> average = agglo::linkage(agglo::Linkage::average, points);

    int failures = check("ward", ward, n) + check("average", average, n);
    if (!write_scipy("linkage_ward.txt", ward) || !write_scipy("linkage_average.txt", average)) {
        std::fprintf(stderr, "could not write the linkage files\n");
        ++failures;
    }
    return failures == 0 ? 0 : 1;
}
