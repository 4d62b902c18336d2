#pragma once
// The Lance-Williams updates of the seven classic linkages: the dissimilarities of the matrix
// builders (linkage/matrix_*.hpp), which keep one number per pair of clusters.

#include <cmath>
#include <concepts>
#include <cstdint>

namespace agglo::lance_williams {

/// A Lance-Williams update: d(i, x u y) from d(x, i), d(y, i), d(x, y) and the three sizes
/// (Lance and Williams 1967; Muellner 2011, Fig. 2). `reducible`: d(i, x u y) >= min(d(x, i),
/// d(y, i)) whenever d(x, y) is the smallest, so nearest-neighbour chains give the greedy tree
/// (Muellner 2011, Sec. 3.3); the matrix builders check it at compile time. The arithmetic is
/// SciPy's (scipy/cluster/_hierarchy_distance_update.pxi) step for step, sizes as doubles, so
/// every update is bit for bit what scipy.cluster.hierarchy.linkage computes and ties fall the
/// same way. Each update is O(1), stateless and thread-safe.
template <class U>
concept Update = requires(double d, std::int64_t n) {
    { U::update(d, d, d, n, n, n) } -> std::same_as<double>;
    { U::reducible } -> std::convertible_to<bool>;
    { U::name } -> std::convertible_to<const char*>;
};

/// Single linkage: the smallest distance between the two clusters.
struct Single {
    static constexpr bool reducible = true;
    static constexpr const char* name = "single";
    static double update(double dxi, double dyi, double, std::int64_t, std::int64_t, std::int64_t) {
        return dyi < dxi ? dyi : dxi;
    }
};

/// Complete linkage: the largest distance between the two clusters.
struct Complete {
    static constexpr bool reducible = true;
    static constexpr const char* name = "complete";
    static double update(double dxi, double dyi, double, std::int64_t, std::int64_t, std::int64_t) {
        return dyi > dxi ? dyi : dxi;
    }
};

/// Average linkage (UPGMA): the mean distance over all pairs of elements.
struct Average {
    static constexpr bool reducible = true;
    static constexpr const char* name = "average";
    static double update(double dxi, double dyi, double, std::int64_t nx, std::int64_t ny, std::int64_t) {
        return (double(nx) * dxi + double(ny) * dyi) / double(nx + ny);
    }
};

/// Weighted linkage (WPGMA): the mean of the two merged clusters' distances.
struct Weighted {
    static constexpr bool reducible = true;
    static constexpr const char* name = "weighted";
    static double update(double dxi, double dyi, double, std::int64_t, std::int64_t, std::int64_t) {
        return 0.5 * (dxi + dyi);
    }
};

/// Ward linkage on Euclidean distances (SciPy's scale: sqrt(2 x increase of the sum of squares)).
struct Ward {
    static constexpr bool reducible = true;
    static constexpr const char* name = "ward";
    static double update(double dxi, double dyi, double dxy, std::int64_t nx, std::int64_t ny, std::int64_t ni) {
        const double t = 1.0 / double(nx + ny + ni);
        return std::sqrt(double(ni + nx) * t * dxi * dxi + double(ni + ny) * t * dyi * dyi -
                         double(ni) * t * dxy * dxy);
    }
};

/// Centroid linkage (UPGMC) on Euclidean distances: the distance between the centroids. Not
/// reducible: the generic builder only.
struct Centroid {
    static constexpr bool reducible = false;
    static constexpr const char* name = "centroid";
    static double update(double dxi, double dyi, double dxy, std::int64_t nx, std::int64_t ny, std::int64_t) {
        const double sum = double(nx + ny);
        return std::sqrt(((double(nx) * dxi * dxi + double(ny) * dyi * dyi) - double(nx * ny) * dxy * dxy / sum) / sum);
    }
};

/// Median linkage (WPGMC) on Euclidean distances: the distance between the midpoints of the
/// merges. Not reducible: the generic builder only.
struct Median {
    static constexpr bool reducible = false;
    static constexpr const char* name = "median";
    static double update(double dxi, double dyi, double dxy, std::int64_t, std::int64_t, std::int64_t) {
        return std::sqrt(0.5 * (dxi * dxi + dyi * dyi) - 0.25 * dxy * dxy);
    }
};

} // namespace agglo::lance_williams
