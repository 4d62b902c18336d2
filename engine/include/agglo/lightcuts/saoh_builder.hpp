#pragma once
// The top-down light BVH of pbrt-v4's BVHLightSampler: binned splits under the surface area
// orientation heuristic (SAOH) of Conty Estevez and Kulla, the third divisive light tree beside
// the middle splits of the position and of position and direction.

#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/light.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>
#include <agglo/divisive/detail/top_down.hpp>
#include <agglo/lightcuts/light_tree.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <vector>

namespace agglo {

/// M_Omega of Conty Estevez and Kulla (HPG 2018): the measure of the directions a cluster emits
/// into, its normals within theta_o of an axis and each light's emission within theta_e (at most
/// pi / 2: the measure weighs by the cosine to the normal) of its normal. 4 pi for the whole
/// sphere (theta_o = pi), pi for one cosine lobe (theta_o = 0, theta_e = pi / 2). O(1).
[[nodiscard]] inline double orientation_measure(double theta_o, double theta_e) {
    constexpr double pi = std::numbers::pi;
    const double theta_w = std::min(theta_o + theta_e, pi);
    const double cos_o = std::cos(theta_o), sin_o = std::sin(theta_o);
    return 2 * pi * (1 - cos_o) +
           pi / 2 * (2 * theta_w * sin_o - std::cos(theta_o - 2 * theta_w) - 2 * theta_o * sin_o + cos_o);
}

/// Settings of SaohLightBuilder.
struct SaohLightBuilderConfig {
    std::size_t buckets = 12;    ///< buckets per axis of a node's centroid box, 2 to 1024 (pbrt-v4's 12)
    std::size_t grain = 4096;    ///< ranges of at most this many lights are binned, and built, by one task
    BuildStats* stats = nullptr; ///< where to add work counters (merges = internal nodes); null to skip
};

/// The SAOH light BVH (Conty Estevez and Kulla, HPG 2018; pbrt-v4's BVHLightSampler): each node
/// splits at the bucket boundary, on an axis of its centroid box, that least costs power x
/// orientation measure x surface area over both sides (DESIGN.md, "The SAOH light tree").
/// Heuristic, not greedy; heights are LightCluster's d of the children. O(N log N) for balanced
/// splits (O(N^2) at worst), O(N) memory; the same bits for every thread count (DESIGN.md,
/// "Top-down builds"); runs in the caller's arena; reentrant.
struct SaohLightBuilder {
    using Config = SaohLightBuilderConfig;

    /// InputError for an empty set, a bucket count outside 2 to 1024, or a light LightCluster
    /// refuses (naming the light and the field).
    template <class Light>
    [[nodiscard]] static ClusterTree build(std::span<const Light> lights, const Config& config = {}) {
        if (config.buckets < 2 || config.buckets > 1024)
            throw InputError("saoh light tree: buckets " + std::to_string(config.buckets) + " is not from 2 to 1024");
        check_element_count(lights.size());
        for (std::size_t i = 0; i < lights.size(); ++i) LightCluster<Light>::validate(lights[i], i);
        const std::size_t grain = std::max<std::size_t>(1, config.grain);
        State<Light> state(lights, config.buckets, grain);
        auto split = [&state](std::size_t begin, std::size_t end) { return split_range(state, begin, end); };
        return detail::build_top_down(state, grain, split, config.stats);
    }

private:
    /// The numbering and every light's summary, whose position box is the light's point and
    /// whose direction box its unit direction.
    template <class Light>
    struct State : detail::TopDownNumbering {
        using Metric = LightCluster<Light>;
        std::vector<typename Metric::Summary> summaries; ///< 2N - 1: the lights', then set_heights' merges
        std::size_t buckets;
        std::size_t grain;

        State(std::span<const Light> lights, std::size_t bucket_count, std::size_t chunk)
                : TopDownNumbering(lights.size()), summaries(2 * lights.size() - 1), buckets(bucket_count),
                  grain(chunk) {
            parallel::for_chunks(0, lights.size(), {grain, 0}, [&](std::size_t begin, std::size_t end) {
                for (std::size_t i = begin; i < end; ++i) {
                    summaries[i] = Metric::leaf(lights[i]);
                    order[i] = static_cast<std::uint32_t>(i);
                }
            });
        }

        [[nodiscard]] const glm::vec3& position(std::uint32_t e) const { return summaries[e].position.lower; }

        /// Each internal node's summary and height d(left, right), children first (post-order ids),
        /// as MiddleSplitBuilder's, so that the trees compare under the light metric.
        void set_heights() {
            for (std::size_t i = element_count(); i < tree.nodes.size(); ++i) {
                ClusterNode& node = tree.nodes[i];
                node.height = double(Metric::distance(summaries[node.left], summaries[node.right]));
                summaries[i] = Metric::merge(summaries[node.left], summaries[node.right]);
            }
        }
    };

    /// What one bucket holds of its lights; for oriented lights the cone about the normalised
    /// sum of their directions, its cosine found by a second pass.
    struct Bucket {
        Box bounds = empty_box();
        double power = 0;
        glm::dvec3 direction_sum{0.0};
        double min_cos = 1;
        std::uint32_t count = 0;
    };

    /// The buckets of each axis of a range's centroid box (none on an axis it does not span),
    /// and pbrt-v4's regularisation Kr = largest extent / extent along the axis.
    struct Binning {
        std::array<std::optional<detail::CentroidBins>, 3> axes;
        std::array<double, 3> kr{};
    };

    /// One side of a candidate split: the union of its buckets.
    struct Side {
        Box bounds = empty_box();
        double power = 0;
        DirectionCone cone{};
        std::uint32_t count = 0;
    };

    /// A candidate split after bucket `bucket` of axis `axis`. Ordered by cost, then by the
    /// imbalance of the counts (so that sets of zero area or zero power still split in the
    /// middle), then by axis and bucket: a strict total order.
    struct Candidate {
        double cost = 0;
        std::size_t imbalance = 0;
        std::size_t axis = 0;
        std::size_t bucket = 0;

        [[nodiscard]] bool operator<(const Candidate& o) const {
            if (cost != o.cost) return cost < o.cost;
            return std::tie(imbalance, axis, bucket) < std::tie(o.imbalance, o.axis, o.bucket);
        }
    };

    /// body(first, last, partial) folded over order[begin, end) by parallel::reduce (fixed chunks
    /// of `grain`, joined in chunk order, so the same bits for every schedule) into `total`.
    template <class T, class Body, class Join>
    static void fold(std::size_t begin, std::size_t end, std::size_t grain, T& total, Body&& body, Join&& join) {
        if (end - begin <= grain) return body(begin, end, total); // one chunk: no copies to join
        const T partial = parallel::reduce(begin, end, {grain, 0}, total, body, join);
        total = partial;
    }

    template <class Light>
    static Binning fit_bins(const State<Light>& s, std::size_t begin, std::size_t end) {
        Box bounds = empty_box();
        fold(
            begin, end, s.grain, bounds,
            [&s](std::size_t first, std::size_t last, Box& partial) {
                for (std::size_t i = first; i < last; ++i) {
                    const glm::vec3& p = s.position(s.order[i]);
                    partial = box_union(partial, Box{p, p});
                }
            },
            [](Box& total, const Box& partial) { total = box_union(total, partial); });
        const glm::dvec3 e = extent(bounds);
        const double largest = std::max({e.x, e.y, e.z});
        Binning binning;
        for (glm::length_t k = 0; k < 3; ++k) {
            const float width = bounds.upper[k] - bounds.lower[k];
            if (!(e[k] > 0) || !std::isfinite(width)) continue;
            const float scale = float(s.buckets) * (1.0f - 0x1.0p-20f) / width;
            binning.axes[std::size_t(k)] = detail::CentroidBins{k, bounds.lower[k], scale, s.buckets};
            binning.kr[std::size_t(k)] = largest / e[k];
        }
        return binning;
    }

    /// f(summary, j) for each light of [first, last) in `order` and each binned axis, j the
    /// light's bucket in the axis-major table.
    template <class Light, class F>
    static void for_each_entry(const State<Light>& s, const Binning& binning, std::size_t first, std::size_t last,
                               F&& f) {
        for (std::size_t i = first; i < last; ++i) {
            const auto& summary = s.summaries[s.order[i]];
            for (std::size_t k = 0; k < 3; ++k)
                if (binning.axes[k]) f(summary, k * s.buckets + binning.axes[k]->bin_of(summary.position.lower));
        }
    }

    /// The buckets of every binned axis, axis-major.
    template <class Light>
    static std::vector<Bucket> fill_buckets(const State<Light>& s, const Binning& binning, std::size_t begin,
                                            std::size_t end) {
        std::vector<Bucket> table(3 * s.buckets);
        fold(
            begin, end, s.grain, table,
            [&](std::size_t first, std::size_t last, std::vector<Bucket>& partial) {
                for_each_entry(s, binning, first, last, [&](const auto& summary, std::size_t j) {
                    Bucket& bucket = partial[j];
                    bucket.bounds = box_union(bucket.bounds, summary.position);
                    bucket.power += summary.intensity;
                    if constexpr (LightCluster<Light>::oriented)
                        bucket.direction_sum += glm::dvec3(summary.direction.lower);
                    ++bucket.count;
                });
            },
            [](std::vector<Bucket>& total, const std::vector<Bucket>& partial) {
                for (std::size_t j = 0; j < total.size(); ++j) {
                    total[j].bounds = box_union(total[j].bounds, partial[j].bounds);
                    total[j].power += partial[j].power;
                    total[j].direction_sum += partial[j].direction_sum;
                    total[j].count += partial[j].count;
                }
            });
        return table;
    }

    /// Each bucket's cone about its direction sum (any axis when the sum vanishes): the least
    /// cosine of its lights to the axis. Returns the cones, indexed as the buckets.
    template <class Light>
    static std::vector<DirectionCone> fit_cones(const State<Light>& s, const Binning& binning,
                                                const std::vector<Bucket>& table, std::size_t begin, std::size_t end) {
        std::vector<DirectionCone> cones(table.size());
        for (std::size_t j = 0; j < table.size(); ++j) {
            const double length = glm::length(table[j].direction_sum);
            cones[j].axis = length > 0 ? glm::vec3(table[j].direction_sum / length) : glm::vec3(0, 0, 1);
        }
        std::vector<double> min_cos(table.size(), 1.0);
        fold(
            begin, end, s.grain, min_cos,
            [&](std::size_t first, std::size_t last, std::vector<double>& partial) {
                for_each_entry(s, binning, first, last, [&](const auto& summary, std::size_t j) {
                    const double c = glm::dot(glm::dvec3(cones[j].axis), glm::dvec3(summary.direction.lower));
                    partial[j] = std::min(partial[j], c);
                });
            },
            [](std::vector<double>& total, const std::vector<double>& partial) {
                for (std::size_t j = 0; j < total.size(); ++j) total[j] = std::min(total[j], partial[j]);
            });
        for (std::size_t j = 0; j < table.size(); ++j)
            cones[j].half_angle = float(std::acos(std::clamp(min_cos[j], -1.0, 1.0)));
        return cones;
    }

    template <bool oriented>
    static void add(Side& side, const Bucket& bucket, const DirectionCone* cone) {
        if constexpr (oriented) side.cone = side.count == 0 ? *cone : cone_union(side.cone, *cone);
        side.bounds = box_union(side.bounds, bucket.bounds);
        side.power += bucket.power;
        side.count += bucket.count;
    }

    /// power x M_Omega x surface area; M_Omega is 4 pi for every omni cluster, and an oriented
    /// light emits over the hemisphere about its normal (theta_e = pi / 2).
    template <bool oriented>
    static double cost(const Side& side) {
        constexpr double pi = std::numbers::pi;
        const double measure = oriented ? orientation_measure(double(side.cone.half_angle), pi / 2) : 4 * pi;
        return side.power * measure * surface_area(side.bounds);
    }

    /// The least candidate over every binned axis, if any has a finite cost. Only the boundaries
    /// after a non-empty bucket are tried: the others repeat a partition.
    template <bool oriented>
    static std::optional<Candidate> best_candidate(const Binning& binning, const std::vector<Bucket>& table,
                                                   const std::vector<DirectionCone>& cones, std::size_t buckets,
                                                   std::size_t count) {
        std::optional<Candidate> best;
        std::vector<std::size_t> filled;
        std::vector<double> right_cost;
        for (std::size_t k = 0; k < 3; ++k) {
            if (!binning.axes[k]) continue;
            filled.clear();
            for (std::size_t j = 0; j < buckets; ++j)
                if (table[k * buckets + j].count > 0) filled.push_back(k * buckets + j);
            if (filled.size() < 2) continue;
            // right_cost[m]: the side of filled[m..], swept from the last bucket.
            right_cost.assign(filled.size(), 0.0);
            Side right;
            for (std::size_t m = filled.size(); m-- > 1;) {
                add<oriented>(right, table[filled[m]], oriented ? &cones[filled[m]] : nullptr);
                right_cost[m] = cost<oriented>(right);
            }
            Side left;
            for (std::size_t m = 0; m + 1 < filled.size(); ++m) {
                add<oriented>(left, table[filled[m]], oriented ? &cones[filled[m]] : nullptr);
                const Candidate candidate{binning.kr[k] * (cost<oriented>(left) + right_cost[m + 1]),
                                          left.count * 2 > count ? left.count * 2 - count : count - left.count * 2, k,
                                          filled[m] - k * buckets};
                if (std::isfinite(candidate.cost) && (!best || candidate < *best)) best = candidate;
            }
        }
        return best;
    }

    /// Partitions order[begin, end) at the least-cost bucket boundary; where no axis has one (every
    /// centroid the same), halves the range in its current order, which is itself a function of
    /// the range's contents.
    template <class Light>
    static std::size_t split_range(State<Light>& s, std::size_t begin, std::size_t end) {
        constexpr bool oriented = LightCluster<Light>::oriented;
        const std::size_t halve = begin + (end - begin) / 2;
        if (end - begin == 2) return halve; // the one split there is
        const Binning binning = fit_bins(s, begin, end);
        const std::vector<Bucket> table = fill_buckets(s, binning, begin, end);
        std::vector<DirectionCone> cones;
        if constexpr (oriented) cones = fit_cones(s, binning, table, begin, end);
        const std::optional<Candidate> best = best_candidate<oriented>(binning, table, cones, s.buckets, end - begin);
        if (!best) return halve;
        const detail::CentroidBins& bins = *binning.axes[best->axis];
        const auto first = s.order.begin() + std::ptrdiff_t(begin);
        const auto middle = std::partition(first, s.order.begin() + std::ptrdiff_t(end),
                                           [&](std::uint32_t e) { return bins.bin_of(s.position(e)) <= best->bucket; });
        const auto split = std::size_t(middle - s.order.begin());
        return split == begin || split == end ? halve : split;
    }
};

} // namespace agglo
