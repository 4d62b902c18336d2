#pragma once
// A light tree for Lightcuts: any cluster tree over a light set, annotated with what the
// renderer bounds and estimates with.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/light.hpp>
#include <agglo/core/random.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <type_traits>
#include <vector>

namespace agglo {

/// A cone of directions: every direction within `half_angle` radians (0 to pi) of the unit
/// `axis`.
struct DirectionCone {
    glm::vec3 axis{0, 0, 1};
    float half_angle = 0;
};

/// Smallest cone (up to a padding of 2^-16 rad that absorbs the rounding of the axis to
/// float) holding both: the wider one when it holds the other, otherwise the cone whose edges
/// touch both, its axis on the great circle between theirs; the whole sphere beyond pi. O(1).
[[nodiscard]] inline DirectionCone cone_union(const DirectionCone& first, const DirectionCone& second) {
    const bool first_wider = first.half_angle >= second.half_angle;
    const DirectionCone& wide = first_wider ? first : second;
    const DirectionCone& narrow = first_wider ? second : first;
    constexpr double pi = std::numbers::pi, padding = 0x1p-16;
    if (double(wide.half_angle) >= pi) return wide;
    const glm::dvec3 a(wide.axis), b(narrow.axis);
    const double between = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
    if (between + double(narrow.half_angle) <= double(wide.half_angle)) return wide;
    const double half_angle = 0.5 * (between + double(wide.half_angle) + double(narrow.half_angle));
    if (half_angle + padding >= pi) return {wide.axis, float(pi)};
    // Turn a towards b, along the great circle through both (any one when they are opposite),
    // by the angle that moves a's far edge to the union's.
    const double turn = half_angle - double(wide.half_angle);
    glm::dvec3 towards = b - glm::dot(a, b) * a;
    if (!(glm::length(towards) > 1e-9))
        towards = glm::cross(a, std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
    const glm::dvec3 axis = std::cos(turn) * a + std::sin(turn) * glm::normalize(towards);
    return {glm::vec3(glm::normalize(axis)), float(half_angle + padding)};
}

/// A light tree (Walter et al., "Lightcuts", SIGGRAPH 2005, Sec. 4): any ClusterTree over a light
/// set, its numbering kept, with per node the position box, the summed intensity per channel, the
/// representative light (drawn by intensity from a hash of the seed and the cluster, so the same
/// clusters give the same representatives under any builder) and, for oriented lights, the cone
/// of directions. Built in O(N) by make_light_tree; immutable plain data, safe to read from many
/// threads.
template <class Light>
struct LightTree {
    static constexpr bool oriented = is_oriented<Light>;
    static constexpr std::size_t channels = Light::channels;
    using Cone = std::conditional_t<oriented, DirectionCone, detail::NoDirections>;

    struct Node {
        Box position;
        std::array<float, channels> intensity{};
        std::uint32_t representative = 0; ///< index of the light that stands for the cluster
        NodeIndex left = no_node;         ///< as in the ClusterTree: no_node for a leaf
        NodeIndex right = no_node;
        [[no_unique_address]] Cone cone{};

        [[nodiscard]] bool is_leaf() const { return left == no_node; }
    };

    std::vector<Node> nodes;

    [[nodiscard]] NodeIndex root() const { return static_cast<NodeIndex>(nodes.size() - 1); }
};

/// Annotates `tree` (a cluster tree over `lights`, from any builder) bottom-up. Throws
/// InputError when the tree is not a valid cluster tree over the lights, or when an oriented
/// light's direction is zero or not finite (naming the light). O(N).
template <class Light>
[[nodiscard]] LightTree<Light> make_light_tree(const ClusterTree& tree, std::span<const Light> lights,
                                               std::uint64_t seed = 0) {
    if (const Validation v = validate(tree, lights.size(), false); !v)
        throw InputError("light tree: the cluster tree does not fit the " + std::to_string(lights.size()) +
                         " lights: " + v.problem);
    using Tree = LightTree<Light>;
    Tree out;
    out.nodes.resize(tree.nodes.size());
    for (std::size_t i = 0; i < lights.size(); ++i) {
        typename Tree::Node& node = out.nodes[i];
        node.position = {lights[i].position, lights[i].position};
        node.intensity = lights[i].intensity;
        node.representative = static_cast<std::uint32_t>(i);
        if constexpr (Tree::oriented) {
            const glm::dvec3 d(lights[i].direction);
            const double length = glm::length(d);
            if (!(length > 0) || !std::isfinite(length)) throw element_error(i, "direction is zero or not finite");
            node.cone = {glm::vec3(d / length), 0.0f};
        }
    }
    const auto weight = [](const typename Tree::Node& node) {
        double sum = 0;
        for (const float c : node.intensity) sum += double(c);
        return sum;
    };
    // A cluster is named by its smallest light and its size (nested clusters never share
    // both), so the draws, and the representatives, depend on the clusters alone: every
    // numbering and child order of one tree gives the same ones.
    std::vector<std::uint32_t> smallest(tree.nodes.size()), size(tree.nodes.size(), 1);
    for (std::size_t i = 0; i < lights.size(); ++i) smallest[i] = static_cast<std::uint32_t>(i);
    for (std::size_t i = lights.size(); i < tree.nodes.size(); ++i) {
        const ClusterNode& cluster = tree.nodes[i];
        smallest[i] = std::min(smallest[cluster.left], smallest[cluster.right]);
        size[i] = size[cluster.left] + size[cluster.right];
        // The child holding the smaller light comes first.
        const bool swap = smallest[cluster.right] < smallest[cluster.left];
        const NodeIndex first = swap ? cluster.right : cluster.left, second = swap ? cluster.left : cluster.right;
        const typename Tree::Node &a = out.nodes[first], &b = out.nodes[second];
        typename Tree::Node& node = out.nodes[i];
        node.left = cluster.left;
        node.right = cluster.right;
        node.position = box_union(a.position, b.position);
        for (std::size_t c = 0; c < Tree::channels; ++c)
            node.intensity[c] = float(double(a.intensity[c]) + double(b.intensity[c]));
        const double first_weight = weight(a), total = first_weight + weight(b);
        const std::uint64_t name = SplitMix64::mix(std::uint64_t(smallest[i]) ^ SplitMix64::mix(size[i]));
        const double draw = double(SplitMix64::mix(seed ^ name) >> 11) * 0x1.0p-53;
        node.representative = draw * total < first_weight || total == 0 ? a.representative : b.representative;
        if constexpr (Tree::oriented) node.cone = cone_union(a.cone, b.cone);
    }
    return out;
}

} // namespace agglo
