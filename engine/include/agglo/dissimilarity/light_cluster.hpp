#pragma once

#include <agglo/core/box.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/float.hpp>
#include <agglo/core/light.hpp>
#include <agglo/dissimilarity/box_extent_metric.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

namespace agglo {

namespace detail {

/// alpha^2 of the light metric: the squared diagonal of a cluster's position box.
struct SquaredDiagonal {
    static constexpr const char* name = "light";
    static constexpr int max_coordinate_exponent = 500; // float boxes only: never reached
    static double of(const glm::dvec3& e) { return e.x * e.x + e.y * e.y + e.z * e.z; }
};

/// (1 - cos beta)^2 of the light metric, beta estimated from the box of a cluster's unit
/// directions: its diagonal D bounds every chord between two of them, and a chord of 2 sin beta
/// gives 1 - cos beta = t / (1 + sqrt(1 - t)) with t = D^2 / 4 (without the cancellation of
/// 1 - sqrt(1 - t)); beyond t = 1 (directions more than a hemisphere apart) t itself, so that
/// the term keeps growing. Non-decreasing in each extent, as computed.
struct ConeSpread {
    static constexpr const char* name = "light";
    static constexpr int max_coordinate_exponent = 500; // float boxes only: never reached
    static double of(const glm::dvec3& e) {
        const double t = 0.25 * (e.x * e.x + e.y * e.y + e.z * e.z);
        const double one_minus_cos = t <= 1.0 ? t / (1.0 + std::sqrt(1.0 - t)) : t;
        return one_minus_cos * one_minus_cos;
    }
};

} // namespace detail

/// The light-cluster metric of Walter et al. (RT 2008, Sec. 5), for the light trees of Lightcuts
/// (SIGGRAPH 2005): d(A, B) = I(A + B) (alpha^2 + c^2 (1 - cos beta)^2), I the summed intensity,
/// alpha the diagonal of the union's position box, beta the half-angle of its directions (oriented
/// lights only), positions in units of c (DESIGN.md, "Lightcuts: the bounds and the scene
/// constant"). Non-decreasing as computed, so every agglomerative builder gives the greedy tree
/// (DESIGN.md, "Why the locally-ordered result is the greedy result"). O(1); stateless, thread-safe.
template <class Light>
struct LightCluster {
    static constexpr bool oriented = is_oriented<Light>;
    static constexpr std::size_t channels = Light::channels;
    static constexpr const char* name = "light";
    using Element = Light;
    using Scalar = double;
    using Positions = BoxExtentMetric<float, detail::SquaredDiagonal>;
    using Directions = BoxExtentMetric<float, detail::ConeSpread>;
    using DirectionBox = std::conditional_t<oriented, Box, detail::NoDirections>;
    using DirectionBound = std::conditional_t<oriented, typename Directions::NodeBound, detail::NoDirections>;

    struct Summary {
        Box position;
        [[no_unique_address]] DirectionBox direction;
        double intensity = 0; ///< the sum of every channel of every light
    };
    struct NodeBound {
        typename Positions::NodeBound position;
        [[no_unique_address]] DirectionBound direction;
        double min_intensity = 0;
    };

    static constexpr std::size_t key_dimension = oriented ? 6 : 3;
    static constexpr bool non_decreasing = true;
    static constexpr bool reducible = true;

    static void validate(const Light& light, std::size_t index) {
        static constexpr const char* axis_name[3] = {"x", "y", "z"};
        for (int k = 0; k < 3; ++k)
            check_finite(light.position[k], index, [&] { return std::string("position.") + axis_name[k]; });
        if constexpr (oriented) {
            for (int k = 0; k < 3; ++k)
                check_finite(light.direction[k], index, [&] { return std::string("direction.") + axis_name[k]; });
            if (light.direction == glm::vec3(0.0f)) throw element_error(index, "direction is the zero vector");
        }
        for (std::size_t c = 0; c < channels; ++c) {
            // Named only when refused: validation runs for every light of every build.
            const auto field = [c] {
                return channels == 1   ? std::string("intensity")
                       : channels == 3 ? std::string("intensity.") + "rgb"[c]
                                       : "intensity[" + std::to_string(c) + "]";
            };
            check_finite(light.intensity[c], index, field);
            if (light.intensity[c] < 0)
                throw element_error(index, field() + " = " + std::to_string(light.intensity[c]) + " is negative");
        }
    }

    static Summary leaf(const Light& light) {
        Summary s;
        const glm::vec3 p(without_negative_zero(light.position.x), without_negative_zero(light.position.y),
                          without_negative_zero(light.position.z));
        s.position = {p, p};
        if constexpr (oriented) {
            const glm::dvec3 u = glm::normalize(glm::dvec3(light.direction));
            const glm::vec3 d(without_negative_zero(float(u.x)), without_negative_zero(float(u.y)),
                              without_negative_zero(float(u.z)));
            s.direction = {d, d};
        }
        double sum = 0;
        for (const float c : light.intensity) sum += double(c);
        s.intensity = without_negative_zero(sum);
        return s;
    }
    static Summary merge(const Summary& a, const Summary& b) {
        Summary s;
        s.position = box_union(a.position, b.position);
        if constexpr (oriented) s.direction = box_union(a.direction, b.direction);
        s.intensity = a.intensity + b.intensity;
        return s;
    }
    static Scalar distance(const Summary& a, const Summary& b) {
        double spread = Positions::distance(a.position, b.position);
        if constexpr (oriented) spread += Directions::distance(a.direction, b.direction);
        return (a.intensity + b.intensity) * spread;
    }
    /// The paper's 6-D space (3-D for omni lights): position box centre, then direction box
    /// centre; what the divisive middle split partitions.
    static double split_key(const Summary& s, std::size_t axis) {
        if constexpr (oriented)
            if (axis >= 3) return Directions::key(s.direction, axis - 3);
        return Positions::key(s.position, axis);
    }
    /// The k-d key: split_key with directions at a tenth of their length. The key only steers
    /// the index's partition, never the tree; at full length the index splits on directions
    /// first (they span 2 against a position span of at most 1 diagonal), and a room's few wall
    /// normals then tie, leaving nodes whose positions span the scene.
    static double key(const Summary& s, std::size_t axis) {
        return axis >= 3 ? direction_key_weight * split_key(s, axis) : split_key(s, axis);
    }
    static constexpr double direction_key_weight = 0.1;
    static NodeBound bound(const Summary& s) {
        NodeBound b;
        b.position = Positions::bound(s.position);
        if constexpr (oriented) b.direction = Directions::bound(s.direction);
        b.min_intensity = s.intensity;
        return b;
    }
    static NodeBound join(const NodeBound& x, const NodeBound& y) {
        NodeBound b;
        b.position = Positions::join(x.position, y.position);
        if constexpr (oriented) b.direction = Directions::join(x.direction, y.direction);
        b.min_intensity = std::min(x.min_intensity, y.min_intensity);
        return b;
    }
    /// Each term bounded below as d computes it, in the same order: the sums and the product
    /// of non-negative values round monotonically.
    static Scalar lower_bound(const Summary& q, const NodeBound& node) {
        double spread = Positions::lower_bound(q.position, node.position);
        if constexpr (oriented) spread += Directions::lower_bound(q.direction, node.direction);
        return (q.intensity + node.min_intensity) * spread;
    }
};

} // namespace agglo
