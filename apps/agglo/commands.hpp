#pragma once
// The agglo subcommands. Each takes the words after its name, prints its results on stdout
// and reports bad input by throwing agglo::InputError (main turns it into exit code 2).

#include "cli.hpp"

#include <agglo/core/error.hpp>
#include <agglo/runtime/build.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo::app {

/// `agglo build SCENE ...`: a BVH over the triangle boxes of a generated scene.
int run_build(const std::vector<std::string>& args);
/// `agglo cluster POINTS.csv ...`: the SciPy linkage matrix of a CSV point file.
int run_cluster(const std::vector<std::string>& args);
/// `agglo scenes fetch|list`: real scenes (CGAL meshes, OpenArena levels) in a cache folder.
int run_scenes(const std::vector<std::string>& args);

/// `agglo render SCENE ...`: ray casts a scene through a BVH, writes a PNG.
int run_render(const std::vector<std::string>& args);

/// `agglo time [SCENE...] ...`: every builder on every thread count, timed, with its error.
int run_time(const std::vector<std::string>& args);

/// `agglo lightcuts SCENE ...`: a light set, a light tree over it and a Lightcuts render.
int run_lightcuts(const std::vector<std::string>& args);

/// `value` as 16 lower-case hex digits (tree and image hashes in reports).
[[nodiscard]] inline std::string hex64(std::uint64_t value) {
    std::array<char, 17> text{};
    std::snprintf(text.data(), text.size(), "%016llx", static_cast<unsigned long long>(value));
    return text.data();
}

/// Largest input the naive O(N^3) builder is run on: 5000 elements already take minutes.
inline constexpr std::size_t naive_element_limit = 5000;

/// Refuses inputs too large for the naive builder, before any work is done.
inline void check_builder_size(BuilderKind builder, std::size_t elements) {
    if (builder == BuilderKind::naive && elements > naive_element_limit)
        throw InputError("the naive builder is O(N^3) and refuses more than " + std::to_string(naive_element_limit) +
                         " elements, got " + std::to_string(elements) + ": use --builder heap or local");
}

/// Most clusters PLOC may search on either side (--radius), and the largest AAC delta (--delta):
/// far beyond any useful setting.
inline constexpr int max_ploc_radius = 1 << 30;
inline constexpr int max_aac_delta = 1 << 30;
/// Most points FLANN may examine per query (--checks).
inline constexpr int max_flann_checks = 1 << 30;

/// The approximate builders' knobs: --radius R, PLOC's search radius (default 16); --delta D and
/// --epsilon E, AAC's (default 20 and 0.1); --checks C, FLANN's budget (default 32, 0: exact).
/// Given with another builder each is an InputError, not silently ignored.
[[nodiscard]] inline ApproximateKnobs approximate_knobs(const cli::Arguments& arguments, BuilderKind builder) {
    ApproximateKnobs knobs;
    const auto only_for = [&](std::string_view option, BuilderKind owner, std::string_view what) {
        if (builder != owner)
            throw InputError(std::string(option) + " is the " + std::string(what) + " of --builder " +
                             std::string(name_of(owner)) + "; the " + std::string(name_of(builder)) +
                             " builder has none");
    };
    if (const auto radius = arguments.value("--radius")) {
        only_for("--radius", BuilderKind::ploc, "search radius");
        knobs.ploc_radius = static_cast<std::uint32_t>(cli::positive_int("--radius", *radius, max_ploc_radius));
    }
    if (const auto delta = arguments.value("--delta")) {
        only_for("--delta", BuilderKind::aac, "subset size");
        knobs.aac_delta = static_cast<std::uint32_t>(cli::positive_int("--delta", *delta, max_aac_delta));
        if (knobs.aac_delta < 2) throw InputError("option --delta: '1' is too small: AAC needs at least 2");
    }
    if (const auto epsilon = arguments.value("--epsilon")) {
        only_for("--epsilon", BuilderKind::aac, "reduction exponent");
        knobs.aac_epsilon = cli::number_in("--epsilon", *epsilon, 0.0, 0.5);
    }
    if (const auto checks = arguments.value("--checks")) {
        only_for("--checks", BuilderKind::flann, "search budget");
        knobs.flann_checks =
            *checks == "0" ? 0u : static_cast<std::uint32_t>(cli::positive_int("--checks", *checks, max_flann_checks));
    }
    return knobs;
}

/// An approximate builder's knobs as the outputs write them ("r=16", "d=20 e=0.1", "c=32"); empty
/// for the other builders.
[[nodiscard]] std::string knobs_text(BuilderKind builder, const ApproximateKnobs& knobs);

/// Writes `text` to `path` (replacing it), or throws InputError naming the file and the reason.
void write_file(const std::string& path, const std::string& text);

/// Writes a width x height RGB image (3 bytes per pixel, rows top to bottom) as PNG, or throws
/// InputError naming the file and the reason.
void write_png(const std::string& path, int width, int height, std::span<const std::uint8_t> rgb);

/// The BVH builders as a usage text writes them: "naive|heap|local|parallel|ploc|binned-sah|median".
[[nodiscard]] inline std::string bvh_builder_choices() { return builder_names("|", BuilderNames::boxes); }

} // namespace agglo::app
