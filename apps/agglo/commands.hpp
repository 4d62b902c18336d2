#pragma once
// The agglo subcommands. Each takes the words after its name, prints its results on stdout
// and reports bad input by throwing agglo::InputError (main turns it into exit code 2).

#include <agglo/core/error.hpp>
#include <agglo/runtime/build.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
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

/// The BVH builders as a usage text writes them: "naive|heap|local|parallel|binned-sah|median".
[[nodiscard]] inline std::string bvh_builder_choices() { return builder_names("|"); }

} // namespace agglo::app
