#pragma once
// What a dissimilarity policy provides, and the traits builders check at compile time.

#include <concepts>
#include <cstddef>

namespace agglo {

/// A dissimilarity d(A, B) between clusters, as a small stateless policy type:
///   Element             input element (a box, a point, a light)
///   Summary             what a cluster keeps: only what d needs
///   Scalar              the type of d (totally ordered, compared with <)
///   NodeBound           what a k-d tree node keeps about the summaries below it
///   key_dimension       dimension of the k-d tree key
///   validate(e, i)      throws InputError naming element i and the bad field
///   leaf(e), merge(a,b) summary of one element, of the union of two clusters
///   distance(a, b)      d(A, B); one function, exactly symmetric in floating point
///   key(a, axis)        coordinate of the cluster's k-d tree key
///   bound(a)            NodeBound of a single cluster; join(x, y) of a union of nodes;
///                       optionally Fold: f.add(a) for each of several summaries, then
///                       f.bound() == their bounds joined, the same bits, faster (a k-d leaf refit)
///   lower_bound(q, nb)  a value <= distance(q, s) for every summary s folded into nb, as
///                       computed in floating point (same formula, monotone rounding)
///   non_decreasing      d(A, B) <= d(A, B + C) for all clusters, as computed
///   reducible           d(A, B+C) >= min(d(A,B), d(A,C)) whenever d(B,C) <= both (implied by
///                       non_decreasing); what the locally-ordered builders need
template <class D>
concept Dissimilarity = requires(const typename D::Element& e, const typename D::Summary& s,
                                 const typename D::NodeBound& nb, std::size_t i) {
    typename D::Element;
    typename D::Summary;
    typename D::Scalar;
    typename D::NodeBound;
    { D::key_dimension } -> std::convertible_to<std::size_t>;
    { D::non_decreasing } -> std::convertible_to<bool>;
    { D::reducible } -> std::convertible_to<bool>;
    D::validate(e, i);
    { D::leaf(e) } -> std::same_as<typename D::Summary>;
    { D::merge(s, s) } -> std::same_as<typename D::Summary>;
    { D::distance(s, s) } -> std::same_as<typename D::Scalar>;
    { D::key(s, i) } -> std::convertible_to<double>;
    { D::bound(s) } -> std::same_as<typename D::NodeBound>;
    { D::join(nb, nb) } -> std::same_as<typename D::NodeBound>;
    { D::lower_bound(s, nb) } -> std::same_as<typename D::Scalar>;
};

/// Dissimilarities for which merging any mutual best pair at once yields the greedy tree
/// (locally-ordered and NN-chain builders). Non-decreasing implies reducible.
template <class D>
concept ReducibleDissimilarity = Dissimilarity<D> &&(D::reducible || D::non_decreasing);

/// Maps a stored height to the scale a user expects (SciPy's for the point linkages). Policies
/// may define `static double linkage_height(Scalar)`; otherwise the height is d itself.
template <class D>
double linkage_height(double d) {
    if constexpr (requires { D::linkage_height(typename D::Scalar{}); })
        return D::linkage_height(static_cast<typename D::Scalar>(d));
    else return d;
}

} // namespace agglo
