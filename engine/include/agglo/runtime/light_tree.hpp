#pragma once
// The light tree chosen at run time: the agglomerative tree under the light metric (any exact
// builder), a divisive middle split of its key or the SAOH light BVH, over lights placed in
// scene units. What `agglo lightcuts` and the light-tree benchmarks build; LightTree
// (lightcuts/) annotates it.

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/light.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>
#include <agglo/divisive/middle_split.hpp>
#include <agglo/lightcuts/saoh_builder.hpp>
#include <agglo/runtime/build.hpp>

#include <glm/geometric.hpp>

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo {

/// The trees a light set can take.
enum class LightTreeKind {
    agglomerative, ///< the greedy tree under LightCluster, by an exact builder
    divisive3d,    ///< middle splits of the position
    divisive6d,    ///< middle splits of position and direction (oriented lights only)
    saoh,          ///< pbrt-v4's top-down light BVH under the surface area orientation heuristic
};

inline constexpr std::array<std::string_view, 4> light_tree_names{"agglomerative", "divisive3d", "divisive6d", "saoh"};

[[nodiscard]] inline std::string_view name_of(LightTreeKind kind) {
    return light_tree_names[static_cast<std::size_t>(kind)];
}

/// InputError listing the names for anything else.
[[nodiscard]] inline LightTreeKind parse_light_tree(std::string_view name) {
    return parse_choice<LightTreeKind>("tree", name, light_tree_names);
}

/// What to build over a light set.
struct LightTreeChoice {
    LightTreeKind kind = LightTreeKind::agglomerative; ///< the tree
    BuilderKind builder = BuilderKind::local;          ///< the exact builder of the agglomerative tree
    bool full_summary = false;                         ///< omni lights: cluster them with the oriented lights' summary
    BuildStats* stats = nullptr;                       ///< where to add the builder's work counters; null to skip
};

/// The lights with positions in units of c scene diagonals, from the light set's lower corner:
/// what the light metric and the divisive keys see.
template <class Light>
[[nodiscard]] std::vector<Light> in_scene_units(std::vector<Light> lights, double c) {
    Box bounds = empty_box();
    for (const Light& light : lights) bounds = box_union(bounds, Box{light.position, light.position});
    const double diagonal = glm::length(glm::dvec3(bounds.upper) - glm::dvec3(bounds.lower));
    const double scale = diagonal > 0 ? 1.0 / (c * diagonal) : 1.0;
    for (Light& light : lights)
        light.position = glm::vec3((glm::dvec3(light.position) - glm::dvec3(bounds.lower)) * scale);
    return lights;
}

/// The tree `choice` names over `scaled` (in_scene_units), in the caller's task arena.
/// InputError for divisive6d over omni lights, which have no direction.
template <class Light>
[[nodiscard]] ClusterTree build_light_tree(const LightTreeChoice& choice, std::span<const Light> scaled) {
    if constexpr (!LightCluster<Light>::oriented) {
        if (choice.kind == LightTreeKind::divisive6d)
            throw InputError("--tree divisive6d splits on directions too, and omni lights have none: use divisive3d");
        if (choice.full_summary) {
            // The summary of oriented lights, every direction the same: the same tree (the
            // cone term is 0), at the cost of the direction box and the 6-D key.
            std::vector<OrientedLight<Light::channels>> oriented(scaled.size());
            for (std::size_t i = 0; i < scaled.size(); ++i) {
                oriented[i].position = scaled[i].position;
                oriented[i].intensity = scaled[i].intensity;
            }
            return build_light_tree<OrientedLight<Light::channels>>({choice.kind, choice.builder, false, choice.stats},
                                                                    oriented);
        }
    }
    using Metric = LightCluster<Light>;
    if (choice.kind == LightTreeKind::saoh) {
        SaohLightBuilder::Config config;
        config.stats = choice.stats;
        return SaohLightBuilder::build(scaled, config);
    }
    if (choice.kind != LightTreeKind::agglomerative) {
        MiddleSplitBuilder::Config config;
        config.key_axes = choice.kind == LightTreeKind::divisive3d ? 3 : 0;
        config.stats = choice.stats;
        return MiddleSplitBuilder::build<Metric>(scaled, {}, config);
    }
    KdBuilderConfig kd;
    kd.stats = choice.stats;
    switch (choice.builder) {
    case BuilderKind::naive: return NaiveBuilder::build<Metric>(scaled, {}, {choice.stats});
    case BuilderKind::heap: return HeapBuilder::build<Metric>(scaled, {}, kd);
    case BuilderKind::parallel: {
        ParallelLocallyOrderedBuilder::Config config;
        config.stats = choice.stats;
        return ParallelLocallyOrderedBuilder::build<Metric>(scaled, {}, config);
    }
    case BuilderKind::local: return LocallyOrderedBuilder::build<Metric>(scaled, {}, kd);
    default:
        throw InputError("the " + std::string(name_of(choice.builder)) +
                         " builder does not build light trees: use naive, heap, local or parallel");
    }
}

} // namespace agglo
