#include <agglo/lightcuts/lightcuts.hpp>

#include "../render/shading.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/core/random.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>

namespace agglo {

namespace {

constexpr float inv_pi = float(std::numbers::inv_pi);

float luminance(const glm::vec3& c) { return (c.x + c.y + c.z) / 3.0f; }

template <std::size_t Channels>
glm::vec3 colour_of(const std::array<float, Channels>& intensity) {
    if constexpr (Channels == 1) return glm::vec3(intensity[0]);
    else return {intensity[0], intensity[1], intensity[2]};
}

/// The most the cosine between frame.z (unit) and p - origin can be for p in `box`: the box
/// rotated into the frame (its centre and half extents projected on the
/// frame's axes bound it), then z_max / |(x_min, y_min, z_max)| with x_min, y_min the smallest
/// distances to the axis in x and y (Walter et al. 2005, Sec. 4.1). Negative boxes (z_max <= 0)
/// give 0.
float cosine_bound(const detail::Frame& frame, const glm::vec3& origin, const Box& box, bool reversed) {
    glm::vec3 centre = 0.5f * (box.lower + box.upper) - origin;
    if (reversed) centre = -centre; // the vectors origin - p
    const glm::vec3 half = 0.5f * (box.upper - box.lower);
    // A relative 2^-20 on the projected extents covers the rounding of the frame and projections.
    const auto range = [&](const glm::vec3& direction, float& lo, float& hi) {
        const float c = glm::dot(centre, direction);
        const float r = glm::dot(half, glm::abs(direction)) * (1.0f + 0x1p-20f) + 0x1p-20f * std::abs(c);
        lo = c - r;
        hi = c + r;
    };
    float z_lo, z_hi, x_lo, x_hi, y_lo, y_hi;
    range(frame.z, z_lo, z_hi);
    if (!(z_hi > 0)) return 0.0f;
    range(frame.x, x_lo, x_hi);
    range(frame.y, y_lo, y_hi);
    const float x = x_lo > 0 ? x_lo : (x_hi < 0 ? -x_hi : 0.0f);
    const float y = y_lo > 0 ? y_lo : (y_hi < 0 ? -y_hi : 0.0f);
    if (x == 0 && y == 0) return 1.0f;
    return std::min(1.0f, z_hi / std::sqrt(z_hi * z_hi + x * x + y * y));
}

/// One eye ray's shading point and what every light evaluation there needs.
struct ShadingPoint {
    detail::SurfacePoint surface;
    glm::vec3 shadow_origin{0.0f};
    float min_distance_squared = 0;
    detail::Frame normal_frame; ///< every cut node's cosine bound rotates into it
};

/// Cosine and geometric terms (and the emission cosine of an oriented light, `direction` unit)
/// of a light at `position`, times the visibility from one shadow ray: the contribution per
/// unit intensity, before the albedo.
template <bool Oriented>
float unit_response(const RayBvh& bvh, const ShadingPoint& at, const glm::vec3& position, const glm::vec3& direction,
                    TraversalCounters& shadow) {
    const glm::vec3 to_light = position - at.surface.point;
    const float distance_squared = glm::dot(to_light, to_light);
    if (!(distance_squared > 0)) return 0.0f;
    const float distance = std::sqrt(distance_squared);
    const float cos_surface = glm::dot(at.surface.normal, to_light) / distance;
    if (!(cos_surface > 0)) return 0.0f;
    float cos_light = 1.0f;
    if constexpr (Oriented) {
        cos_light = -glm::dot(direction, to_light) / distance;
        if (!(cos_light > 0)) return 0.0f;
    }
    const Ray ray{at.shadow_origin, position - at.shadow_origin, 0.0f, 1.0f};
    if (bvh.any_hit(ray, shadow)) return 0.0f;
    return inv_pi * cos_surface * cos_light / std::max(distance_squared, at.min_distance_squared);
}

/// Upper bound of a node's contribution's luminance per unit intensity luminance (visibility 1).
template <class Light>
float error_bound(const typename LightTree<Light>::Node& node, const ShadingPoint& at) {
    const Box& box = node.position;
    const glm::vec3& x = at.surface.point;
    const glm::vec3 below = max_per_axis(box.lower - x, glm::vec3(0.0f)),
                    above = max_per_axis(x - box.upper, glm::vec3(0.0f));
    const glm::vec3 gap = below + above;
    // Shrunk by 2^-20 for the rounding of the gap, so that the bound stays above every member.
    const float closest_squared = glm::dot(gap, gap) * (1.0f - 0x1p-20f);
    const float distance_squared = std::max(closest_squared, at.min_distance_squared);
    if (!(distance_squared > 0)) return std::numeric_limits<float>::infinity();
    float bound = inv_pi * cosine_bound(at.normal_frame, x, box, false) / distance_squared;
    if constexpr (LightTree<Light>::oriented) {
        if (bound > 0 && node.cone.half_angle < float(std::numbers::pi)) {
            // The angle between the cone axis and x - p is at least psi; the emission angle at
            // least psi - half_angle.
            const float cos_psi = cosine_bound(detail::Frame(node.cone.axis), x, box, true);
            const float psi = std::acos(std::clamp(cos_psi, 0.0f, 1.0f)) - 0x1p-16f;
            if (psi > node.cone.half_angle) bound *= std::max(0.0f, std::cos(psi - node.cone.half_angle));
        }
    }
    return bound;
}

/// Lightcuts at one shading point: the cut's radiance (before the albedo's per-channel
/// product is applied: the albedo is folded into the luminances here) and its size.
template <class Light>
glm::vec3 light_with_cut(const RayBvh& bvh, const LightTree<Light>& tree, const ShadingPoint& at,
                         const LightcutsSettings& settings, std::uint64_t& cut_nodes, std::uint64_t& at_maximum,
                         TraversalCounters& shadow) {
    struct CutNode {
        float bound; ///< luminance bound of the node's error
        NodeIndex node;
        float response;     ///< the representative's unit response (visibility included)
        glm::vec3 estimate; ///< radiance of the node: response x intensity x albedo
    };
    // Ties go to the smaller representative: the nodes of a cut are disjoint clusters, so their
    // representatives differ, and the order does not depend on the builder's numbering.
    const auto by_bound = [&tree](const CutNode& a, const CutNode& b) {
        return a.bound < b.bound ||
               (a.bound == b.bound && tree.nodes[a.node].representative > tree.nodes[b.node].representative);
    };
    const glm::vec3 albedo = at.surface.albedo;
    const auto response_of = [&](std::uint32_t light) {
        const auto& leaf = tree.nodes[light];
        glm::vec3 direction(0.0f);
        if constexpr (LightTree<Light>::oriented) direction = leaf.cone.axis;
        return unit_response<LightTree<Light>::oriented>(bvh, at, leaf.position.lower, direction, shadow);
    };
    const auto make = [&](NodeIndex index, float response) {
        const auto& node = tree.nodes[index];
        const glm::vec3 weighted = albedo * colour_of(node.intensity);
        CutNode cut{0.0f, index, response, response * weighted};
        // A dark node has no error, even where its geometric bound is infinite.
        if (const float scale = luminance(weighted); !node.is_leaf() && scale > 0)
            cut.bound = error_bound<Light>(node, at) * scale;
        return cut;
    };

    std::vector<CutNode> cut;
    cut.reserve(std::min<std::size_t>(settings.max_cut, 64));
    cut.push_back(make(tree.root(), response_of(tree.nodes[tree.root()].representative)));
    glm::vec3 total = cut.front().estimate;
    while (cut.front().bound > 0) {
        if (!(cut.front().bound > settings.error_ratio * luminance(total))) break;
        if (cut.size() >= settings.max_cut) {
            ++at_maximum;
            break;
        }
        std::pop_heap(cut.begin(), cut.end(), by_bound);
        const CutNode parent = cut.back();
        cut.pop_back();
        total -= parent.estimate;
        const auto& node = tree.nodes[parent.node];
        for (const NodeIndex child : {node.left, node.right}) {
            const std::uint32_t representative = tree.nodes[child].representative;
            const bool shared = representative == tree.nodes[parent.node].representative;
            const CutNode entry = make(child, shared ? parent.response : response_of(representative));
            total += entry.estimate;
            cut.push_back(entry);
            std::push_heap(cut.begin(), cut.end(), by_bound);
        }
    }
    cut_nodes += cut.size();
    // Summed afresh, in the cut's order: the running total drifts by each subtraction's rounding.
    glm::vec3 sum(0.0f);
    for (const CutNode& c : cut) sum += c.estimate;
    return sum;
}

void check_settings(const LightcutsSettings& settings) {
    detail::check_image("lightcuts", settings.width, settings.height, settings.samples_per_pixel, settings.tile_size);
    if (!(settings.error_ratio >= 0) || !std::isfinite(settings.error_ratio))
        throw InputError("lightcuts: error ratio " + std::to_string(settings.error_ratio) +
                         " must be finite and not negative");
    if (settings.max_cut < 1) throw InputError("lightcuts: the maximum cut size must be at least 1");
    if (!(settings.min_distance >= 0) || !std::isfinite(settings.min_distance))
        throw InputError("lightcuts: the minimum light distance must be finite and not negative");
    if (!(settings.exposure >= 0) || !std::isfinite(settings.exposure))
        throw InputError("lightcuts: the exposure must be finite and not negative");
}

ShadingPoint shading_point(const detail::SurfacePoint& surface, float offset, const LightcutsSettings& settings) {
    return {surface, surface.point + offset * surface.normal, settings.min_distance * settings.min_distance,
            detail::Frame(surface.normal)};
}

} // namespace

template <class Light>
LightcutsResult render_lightcuts(const RayBvh& bvh, const LightTree<Light>& tree, const LightcutsSettings& settings) {
    check_settings(settings);
    if (tree.nodes.empty()) throw InputError("lightcuts: the light tree is empty");
    LightcutsResult result;
    result.width = settings.width;
    result.height = settings.height;
    const std::size_t pixels = std::size_t(settings.width) * std::size_t(settings.height);
    result.radiance.assign(pixels, glm::vec3(0.0f));
    result.coverage.assign(pixels, 0.0f);
    const detail::ViewFrame view(settings.camera, settings.width, settings.height);
    const float offset = detail::shadow_offset(bvh);

    const detail::TileGrid tiles{settings.width, settings.height, settings.tile_size};
    struct TileWork {
        std::uint64_t samples = 0, cut_nodes = 0, at_maximum = 0;
        TraversalCounters eye, shadow;
    };
    std::vector<TileWork> work(tiles.count);
    tiles.for_each_pixel(settings.progress, [&](std::size_t t, int x, int y, std::size_t pixel) {
        TileWork& w = work[t];
        glm::vec3 sum(0.0f);
        int hits = 0;
        for (int s = 0; s < settings.samples_per_pixel; ++s) {
            const Ray ray = view.eye_ray(x, y, s);
            const RayHit hit = bvh.closest_hit(ray, w.eye);
            detail::SurfacePoint surface;
            if (!hit.found() || !detail::surface_at(bvh, ray, hit, surface)) continue;
            ++hits;
            ++w.samples;
            sum += light_with_cut(bvh, tree, shading_point(surface, offset, settings), settings, w.cut_nodes,
                                  w.at_maximum, w.shadow);
        }
        result.radiance[pixel] = sum / float(settings.samples_per_pixel);
        result.coverage[pixel] = float(hits) / float(settings.samples_per_pixel);
    });
    for (const TileWork& w : work) {
        result.eye_samples += w.samples;
        result.cut_nodes += w.cut_nodes;
        result.cuts_at_maximum += w.at_maximum;
        result.eye += w.eye;
        result.shadow += w.shadow;
    }
    result.exposure = settings.exposure;
    if (result.exposure == 0) {
        std::vector<float> lit;
        for (std::size_t p = 0; p < pixels; ++p)
            if (result.coverage[p] > 0) lit.push_back(luminance(result.radiance[p]));
        float high = 0;
        if (!lit.empty()) {
            const auto at = lit.begin() + std::ptrdiff_t((lit.size() - 1) * 99 / 100);
            std::nth_element(lit.begin(), at, lit.end());
            high = *at;
        }
        result.exposure = high > 0 ? 1.0f / high : 1.0f;
    }
    result.rgb = encode_radiance(result.radiance, result.coverage, result.exposure);
    return result;
}

std::vector<std::uint8_t> encode_radiance(std::span<const glm::vec3> radiance, std::span<const float> coverage,
                                          float exposure) {
    if (radiance.size() != coverage.size())
        throw InputError("encode_radiance: " + std::to_string(radiance.size()) + " radiance values for " +
                         std::to_string(coverage.size()) + " coverage values");
    std::vector<std::uint8_t> rgb(radiance.size() * 3);
    for (std::size_t p = 0; p < radiance.size(); ++p) {
        const glm::vec3 colour = exposure * radiance[p] + (1.0f - coverage[p]) * detail::background;
        for (int c = 0; c < 3; ++c) rgb[p * 3 + std::size_t(c)] = detail::to_byte(colour[c]);
    }
    return rgb;
}

template <class Light>
std::vector<glm::vec3> reference_radiance(const RayBvh& bvh, std::span<const Light> lights,
                                          const LightcutsSettings& settings, std::span<const std::uint32_t> pixels) {
    check_settings(settings);
    constexpr bool oriented = LightTree<Light>::oriented;
    std::vector<glm::vec3> directions;
    if constexpr (oriented) {
        directions.resize(lights.size());
        for (std::size_t i = 0; i < lights.size(); ++i) {
            const float length = glm::length(lights[i].direction);
            if (!(length > 0) || !std::isfinite(length)) throw element_error(i, "direction is zero or not finite");
            directions[i] = lights[i].direction / length;
        }
    }
    const std::size_t image_pixels = std::size_t(settings.width) * std::size_t(settings.height);
    for (const std::uint32_t p : pixels)
        if (p >= image_pixels)
            throw InputError("lightcuts reference: pixel " + std::to_string(p) + " is outside the " +
                             std::to_string(settings.width) + " x " + std::to_string(settings.height) + " image");
    const detail::ViewFrame view(settings.camera, settings.width, settings.height);
    const float offset = detail::shadow_offset(bvh);
    std::vector<glm::vec3> out(pixels.size(), glm::vec3(0.0f));
    parallel::for_chunks(0, pixels.size(), {1, 0}, [&](std::size_t first, std::size_t last) {
        TraversalCounters unused;
        for (std::size_t i = first; i < last; ++i) {
            const int x = int(pixels[i] % std::uint32_t(settings.width)),
                      y = int(pixels[i] / std::uint32_t(settings.width));
            glm::vec3 sum(0.0f);
            for (int s = 0; s < settings.samples_per_pixel; ++s) {
                const Ray ray = view.eye_ray(x, y, s);
                const RayHit hit = bvh.closest_hit(ray, unused);
                detail::SurfacePoint surface;
                if (!hit.found() || !detail::surface_at(bvh, ray, hit, surface)) continue;
                const ShadingPoint at = shading_point(surface, offset, settings);
                // Doubles: 10^5 terms or more, whose float sum would carry its own error.
                glm::dvec3 lit(0.0);
                for (std::size_t j = 0; j < lights.size(); ++j) {
                    glm::vec3 direction(0.0f);
                    if constexpr (oriented) direction = directions[j];
                    const float response = unit_response<oriented>(bvh, at, lights[j].position, direction, unused);
                    if (response > 0) lit += glm::dvec3(response * colour_of(lights[j].intensity));
                }
                sum += surface.albedo * glm::vec3(lit);
            }
            out[i] = sum / float(settings.samples_per_pixel);
        }
    });
    return out;
}

std::vector<std::uint32_t> sample_pixels(int width, int height, std::size_t count, std::uint64_t seed) {
    if (width < 1 || height < 1) throw InputError("sample_pixels: the image must be at least 1 x 1");
    const std::uint64_t pixels = std::uint64_t(width) * std::uint64_t(height);
    count = std::min<std::uint64_t>(count, pixels);
    // A partial Fisher-Yates shuffle over a sparse map of the swapped slots.
    std::vector<std::uint32_t> out;
    out.reserve(count);
    std::unordered_map<std::uint64_t, std::uint64_t> swapped; // slot -> the value moved there
    const auto value_at = [&](std::uint64_t slot) {
        const auto found = swapped.find(slot);
        return found == swapped.end() ? slot : found->second;
    };
    SplitMix64 rng(seed);
    for (std::uint64_t i = 0; i < count; ++i) {
        const std::uint64_t j = i + rng.below(pixels - i);
        const std::uint64_t vi = value_at(i), vj = value_at(j);
        out.push_back(std::uint32_t(vj));
        swapped[j] = vi;
    }
    return out;
}

std::vector<double> relative_errors(std::span<const glm::vec3> estimate, std::span<const glm::vec3> reference) {
    if (estimate.size() != reference.size())
        throw InputError("relative_errors: " + std::to_string(estimate.size()) + " estimates for " +
                         std::to_string(reference.size()) + " reference values");
    std::vector<double> errors;
    for (std::size_t i = 0; i < estimate.size(); ++i) {
        const double e = luminance(estimate[i]), r = luminance(reference[i]);
        if (r > 0) errors.push_back(std::abs(e - r) / r);
        else if (e > 0) errors.push_back(1.0);
    }
    return errors;
}

#define AGGLO_LIGHTCUTS_INSTANTIATE(LIGHT)                                                                             \
    template LightcutsResult render_lightcuts(const RayBvh&, const LightTree<LIGHT>&, const LightcutsSettings&);       \
    template std::vector<glm::vec3> reference_radiance(const RayBvh&, std::span<const LIGHT>,                          \
                                                       const LightcutsSettings&, std::span<const std::uint32_t>)
AGGLO_LIGHTCUTS_INSTANTIATE(OmniLight<1>);
AGGLO_LIGHTCUTS_INSTANTIATE(OmniLight<3>);
AGGLO_LIGHTCUTS_INSTANTIATE(OrientedLight<1>);
AGGLO_LIGHTCUTS_INSTANTIATE(OrientedLight<3>);
#undef AGGLO_LIGHTCUTS_INSTANTIATE

} // namespace agglo
