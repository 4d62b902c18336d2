#include <agglo/spatial/flann_kmeans_tree.hpp>

#include <agglo/core/error.hpp>

#include <flann/flann.hpp>

#include <algorithm>
#include <limits>
#include <mutex>
#include <string>

namespace agglo::detail {

namespace {

/// FLANN draws std::rand to choose centres: when it builds, and when an insertion splits a leaf.
/// Each such step runs under one process-wide lock after seeding std::rand from the tree's own
/// sequence, so concurrent trees cannot draw each other's numbers.
std::mutex& flann_random_lock() {
    static std::mutex lock;
    return lock;
}

} // namespace

struct FlannKMeansTree::Impl {
    flann::Matrix<double> rows;
    flann::KMeansIndex<flann::L2<double>> index;
    std::uint32_t seed;
    std::uint32_t draws = 0; ///< seeded steps so far: the next step's seed
    std::size_t held;        ///< rows FLANN holds, removed ones included
    std::size_t live;        ///< rows not removed
    mutable std::vector<std::vector<std::size_t>> ids{1};
    mutable std::vector<std::vector<double>> distances{1};

    Impl(const double* data, std::size_t count, std::size_t dimension, std::uint32_t branching, std::uint32_t seed)
            : rows(const_cast<double*>(data), count, dimension),
              index(rows, flann::KMeansIndexParams(int(branching), 11, flann::FLANN_CENTERS_GONZALES)), seed(seed),
              held(count), live(count) {}

    template <class Step>
    void seeded(Step&& step) {
        const std::lock_guard<std::mutex> hold(flann_random_lock());
        flann::seed_random(seed ^ (0x9E3779B9u * ++draws));
        step();
    }
    /// A rebuild drops the removed rows, which every query would scan again.
    void build() {
        seeded([&] { index.buildIndex(); });
        held = live;
    }
};

FlannKMeansTree::FlannKMeansTree(const double* rows, std::size_t count, std::size_t dimension, std::uint32_t branching,
                                 std::uint32_t seed) {
    if (branching < 2)
        throw InputError("FLANN k-means branching " + std::to_string(branching) + ": at least 2 is needed");
    if (count == 0 || dimension == 0) throw InputError("FLANN k-means tree: no rows");
    impl_ = std::make_unique<Impl>(rows, count, dimension, branching, seed);
    impl_->build();
}

FlannKMeansTree::~FlannKMeansTree() = default;
FlannKMeansTree::FlannKMeansTree(FlannKMeansTree&&) noexcept = default;
FlannKMeansTree& FlannKMeansTree::operator=(FlannKMeansTree&&) noexcept = default;

void FlannKMeansTree::insert(const double* row) {
    // A threshold of 0: FLANN adds the row to its nearest leaf and never rebuilds by itself.
    impl_->seeded(
        [&] { impl_->index.addPoints(flann::Matrix<double>(const_cast<double*>(row), 1, impl_->rows.cols), 0.0f); });
    ++impl_->held;
    ++impl_->live;
}

void FlannKMeansTree::remove(std::size_t id) {
    impl_->index.removePoint(id);
    --impl_->live;
    if (impl_->live >= 2 && 2 * impl_->live < impl_->held) impl_->build();
}

void FlannKMeansTree::nearest(const double* query, std::size_t k, std::uint32_t checks, std::vector<std::size_t>& ids,
                              std::vector<double>& squared_distances) const {
    const flann::Matrix<double> q(const_cast<double*>(query), 1, impl_->rows.cols);
    // FLANN counts checks in an int, and its negative values mean other modes.
    const int budget = int(std::min<std::uint32_t>(checks, std::numeric_limits<int>::max()));
    flann::SearchParams params(checks == 0 ? flann::FLANN_CHECKS_UNLIMITED : budget);
    params.sorted = true;
    impl_->index.knnSearch(q, impl_->ids, impl_->distances, k, params);
    ids.assign(impl_->ids[0].begin(), impl_->ids[0].end());
    squared_distances.assign(impl_->distances[0].begin(), impl_->distances[0].end());
}

} // namespace agglo::detail
