#pragma once
// Seeded, replayable input generators for the tests: random, integer-grid and duplicated sets,
// and light sets.

#include <agglo/core/box.hpp>
#include <agglo/core/light.hpp>
#include <agglo/core/point.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/core/random.hpp>

#include <glm/vec3.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace agglo::test {

/// The tests' one generator: agglo::SplitMix64, platform-independent, so a printed seed replays
/// the same case everywhere.
using Rng = SplitMix64;

/// The kinds of input every equivalence test sweeps: tie-free, tie-heavy and duplicated.
enum class SetKind { random, integer_grid, duplicates, clumps };
inline constexpr std::array<SetKind, 4> all_set_kinds{SetKind::random, SetKind::integer_grid, SetKind::duplicates,
                                                      SetKind::clumps};
inline const char* name(SetKind k) {
    switch (k) {
    case SetKind::random: return "random";
    case SetKind::integer_grid: return "integer_grid";
    case SetKind::duplicates: return "duplicates";
    case SetKind::clumps: return "clumps";
    }
    return "?";
}

/// The kinds of light set the light-metric tests sweep: plain, clumped, and the extremes of the
/// stability suite (intensities from 1e-20 to 1e20, half of the channels zero, one direction for
/// every light, opposite directions, one position for every light).
enum class LightSet { uniform, clumps, extreme_intensity, zero_intensity, same_direction, opposite, coincident };
inline constexpr std::array<LightSet, 7> all_light_sets{
    LightSet::uniform,        LightSet::clumps,   LightSet::extreme_intensity, LightSet::zero_intensity,
    LightSet::same_direction, LightSet::opposite, LightSet::coincident};
inline const char* name(LightSet k) {
    switch (k) {
    case LightSet::uniform: return "uniform";
    case LightSet::clumps: return "clumps";
    case LightSet::extreme_intensity: return "extreme_intensity";
    case LightSet::zero_intensity: return "zero_intensity";
    case LightSet::same_direction: return "same_direction";
    case LightSet::opposite: return "opposite";
    case LightSet::coincident: return "coincident";
    }
    return "?";
}

/// n lights of the given kind (OmniLight or OrientedLight, any channel count), positions in the
/// unit cube (four clumps of 0.01 for `clumps`).
template <class Light>
std::vector<Light> make_lights(LightSet kind, std::size_t n, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<Light> lights(n);
    const auto unit = [&] { return glm::vec3(rng.uniform_float(), rng.uniform_float(), rng.uniform_float()); };
    const glm::vec3 centre = unit();
    for (std::size_t i = 0; i < n; ++i) {
        Light& l = lights[i];
        l.position = kind == LightSet::coincident ? centre
                     : kind == LightSet::clumps   ? glm::vec3(float(rng.below(4))) + 0.01f * unit()
                                                  : unit();
        for (float& c : l.intensity) {
            c = rng.uniform_float();
            if (kind == LightSet::extreme_intensity) c = float(std::pow(10.0, -20.0 + 40.0 * rng.uniform()));
            if (kind == LightSet::zero_intensity && rng.below(2) == 0) c = 0.0f;
        }
        if constexpr (requires { l.direction; }) {
            l.direction = 2.0f * unit() - glm::vec3(1.0f);
            if (l.direction == glm::vec3(0.0f)) l.direction = {0, 0, 1};
            if (kind == LightSet::same_direction) l.direction = {0.3f, -0.2f, 0.9f};
            if (kind == LightSet::opposite) l.direction = {0.0f, 0.0f, i % 2 ? 1.0f : -1.0f};
        }
    }
    return lights;
}

/// A point of N coordinates, the element type of the point dissimilarities (Ward, centroid...).
template <std::size_t N>
using Point = std::array<double, N>;

/// n points of dimension D (as std::array<double, D>) of the given kind.
template <std::size_t D>
std::vector<std::array<double, D>> make_points(SetKind kind, std::size_t n, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<std::array<double, D>> points(n);
    const std::size_t distinct = std::max<std::size_t>(1, n / 4);
    for (std::size_t i = 0; i < n; ++i) {
        auto& p = points[i];
        switch (kind) {
        case SetKind::random:
            for (auto& c : p) c = rng.uniform();
            break;
        case SetKind::integer_grid:
            for (auto& c : p) c = rng.integer(0, 6);
            break;
        case SetKind::duplicates:
            if (i >= distinct) p = points[rng.below(distinct)];
            else
                for (auto& c : p) c = rng.uniform();
            break;
        case SetKind::clumps: {
            const double centre = double(rng.below(3)) * 1000.0;
            for (auto& c : p) c = centre + rng.uniform();
            break;
        }
        }
    }
    return points;
}

/// The points as the run-time-dimension table the linkage builders take.
template <std::size_t D>
agglo::PointTable table_of(const std::vector<std::array<double, D>>& points) {
    agglo::PointTable table{D, {}};
    for (const auto& p : points) table.values.insert(table.values.end(), p.begin(), p.end());
    return table;
}

/// n points of `dimension` coordinates, each uniform in [0, 1), as a table.
inline agglo::PointTable uniform_table(std::size_t dimension, std::size_t n, std::uint64_t seed) {
    Rng rng(seed);
    agglo::PointTable table{dimension, {}};
    for (std::size_t i = 0; i < n * dimension; ++i) table.values.push_back(rng.uniform());
    return table;
}

/// n elements on a line with growing gaps (x = i^2): every element's best match is its left
/// neighbour, so one nearest-neighbour chain runs through all of them. As flat boxes (0.5 high
/// and deep) and as 3-D points.
struct GrowingGaps {
    std::vector<Box> boxes;
    std::vector<std::array<double, 3>> points;
};
inline GrowingGaps growing_gaps_line(int n) {
    GrowingGaps line{std::vector<Box>(std::size_t(n)), std::vector<std::array<double, 3>>(std::size_t(n))};
    for (int i = 0; i < n; ++i) {
        const float x = float(i) * float(i);
        line.boxes[std::size_t(i)] = {glm::vec3(x, 0, 0), glm::vec3(x, 0.5f, 0.5f)};
        line.points[std::size_t(i)] = {double(i) * double(i), 0, 0};
    }
    return line;
}

/// n boxes of the given kind; the grid kind has integer corners and zero-size boxes among them.
inline std::vector<Box> make_boxes(SetKind kind, std::size_t n, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<Box> boxes(n);
    const std::size_t distinct = std::max<std::size_t>(1, n / 4);
    for (std::size_t i = 0; i < n; ++i) {
        Box& b = boxes[i];
        switch (kind) {
        case SetKind::random:
        case SetKind::clumps: {
            const float offset = kind == SetKind::clumps ? float(rng.below(3)) * 1000.0f : 0.0f;
            for (int k = 0; k < 3; ++k) {
                b.lower[k] = offset + float(rng.uniform());
                b.upper[k] = b.lower[k] + float(rng.uniform() * 0.1);
            }
            break;
        }
        case SetKind::integer_grid:
            for (int k = 0; k < 3; ++k) {
                b.lower[k] = float(rng.integer(0, 5));
                b.upper[k] = b.lower[k] + float(rng.integer(0, 2));
            }
            break;
        case SetKind::duplicates:
            if (i >= distinct) b = boxes[rng.below(distinct)];
            else
                for (int k = 0; k < 3; ++k) {
                    b.lower[k] = float(rng.uniform());
                    b.upper[k] = b.lower[k] + float(rng.uniform() * 0.1);
                }
            break;
        }
    }
    return boxes;
}

/// The test set of the given kind converted to the policy's element type (float or double
/// boxes; std::array or GLM points of the policy's dimension).
template <class D>
std::vector<typename D::Element> make_set(SetKind kind, std::size_t n, std::uint64_t seed) {
    using E = typename D::Element;
    std::vector<E> out;
    if constexpr (requires(E e) { e.lower; }) {
        for (const Box& b : make_boxes(kind, n, seed))
            out.push_back({decltype(E::lower)(b.lower), decltype(E::upper)(b.upper)});
    } else {
        constexpr std::size_t dim = PointTraits<E>::dimension;
        for (const auto& p : make_points<dim>(kind, n, seed)) {
            E e{};
            for (std::size_t k = 0; k < dim; ++k) e[static_cast<decltype(0)>(k)] = p[k];
            out.push_back(e);
        }
    }
    return out;
}

} // namespace agglo::test
