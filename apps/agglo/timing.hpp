#pragma once
// `agglo time`'s measurement: every builder setting at every thread count over scenes, timed,
// with the tree's quality and its error against the exact greedy tree. Apart from the command
// (time_command.cpp) so that the tests check the rows themselves: timing.cpp runs them,
// timing_writers.cpp writes them.

#include <agglo/runtime/build.hpp>
#include <agglo/runtime/bvh_recipe.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace agglo::app {

/// The machine the timings ran on.
struct MachineInfo {
    unsigned cores = 0;      ///< hardware threads the OS reports
    std::string cpu;         ///< /proc/cpuinfo's model name, or "unknown"
    double load_before = -1; ///< 1-minute load average before the first build; -1 if unknown
    [[nodiscard]] bool busy() const { return load_before >= 0.5; } ///< other load was present
};

/// What this machine is: cores, CPU model, load average now.
[[nodiscard]] MachineInfo machine_info();

/// A peer's builder, timed beside agglo's on scenes: Embree 3's rtcBuildBVH
/// (peers/embree_bvh.hpp) at LOW (Morton) or MEDIUM (binned SAH), with agglo's SAH constants and
/// one triangle per leaf, in one device kept for the whole run, as a renderer keeps one; only
/// where the app was built with Embree.
enum class PeerBuilder { embree_low, embree_medium };

/// "embree-low", "embree-medium".
[[nodiscard]] const char* name_of(PeerBuilder peer);

/// Whether this copy of agglo holds the Embree peer (CMake found Embree 3).
[[nodiscard]] bool has_embree_peer();

/// One builder with its knobs: a point of the error-against-time plane.
struct BuilderSetting {
    BuilderKind builder = BuilderKind::local;
    ApproximateKnobs knobs{};
    std::uint32_t hybrid_size = 0;    ///< then a hybrid top over the BVH's clusters of at most this many; 0: none
    std::uint32_t pass_rounds = 0;    ///< then (after any hybrid top) this many rounds of reinsertion; 0: none
    std::uint32_t treelet_rounds = 0; ///< then (after any reinsertion) this many treelet sweeps; 0: none
    std::optional<BvhPreset> preset = std::nullopt; ///< a preset's row: the fields above are its recipe's
    std::optional<PeerBuilder> peer = std::nullopt; ///< a peer's row: the fields above are unused

    /// Whether an optimizing pass (reinsertion, treelets or both) follows the build.
    [[nodiscard]] bool has_pass() const { return pass_rounds > 0 || treelet_rounds > 0; }
};

/// How the outputs name a setting: "ploc r=16", "aac d=20 e=0.1", "local + pass 8",
/// "local + hybrid top S=128 + pass 8", "local + pass 8 + treelets 3", and a preset's
/// "preset quality: binned-sah + pass 2 over 0.2 + treelets 2".
[[nodiscard]] std::string setting_name(const BuilderSetting& s);

/// The row of a preset: its recipe's builder, knobs and stages (preset_recipe).
[[nodiscard]] BuilderSetting preset_setting(BvhPreset preset);

/// How the CSV and JSON name a setting's builder: its BuilderKind's name, or the peer's.
[[nodiscard]] std::string_view builder_name(const BuilderSetting& s);

/// The row of a peer's builder; InputError where this copy of agglo lacks it.
[[nodiscard]] BuilderSetting peer_setting(PeerBuilder peer);

/// The PLOC radii `--sweep` runs: from the smallest window to far more than the default.
inline constexpr std::array<std::uint32_t, 8> sweep_radii{1, 2, 4, 8, 16, 32, 64, 128};

/// One AAC setting (AacBuilderConfig's delta and epsilon).
struct AacSetting {
    std::uint32_t delta;
    double epsilon;
};

/// The AAC settings `agglo time` runs: the paper's "HQ" and "fast".
inline constexpr std::array<AacSetting, 2> aac_settings{{{20, 0.1}, {4, 0.2}}};

/// The AAC settings `--sweep` runs: both of the paper's and a range around them.
inline constexpr std::array<AacSetting, 8> sweep_aac{
    {{2, 0.3}, {4, 0.3}, {4, 0.2}, {8, 0.2}, {20, 0.2}, {20, 0.1}, {40, 0.1}, {80, 0.05}}};

/// The FLANN budgets `--sweep` runs (checks per query), from one point to exact (0).
inline constexpr std::array<std::uint32_t, 8> sweep_checks{1, 4, 16, 32, 64, 128, 512, 0};

/// The settings of `agglo time`: `builders` at their default knobs, AAC at both aac_settings, or
/// with `sweep` every PLOC radius of sweep_radii, every AAC setting of sweep_aac and every FLANN
/// budget of sweep_checks instead; each setting of a builder that builds BVHs followed by one
/// copy per entry of `pass_rounds` with that reinsertion pass after it, then one per entry of
/// `hybrid_sizes` with that hybrid top after it, each followed by its copies with every pass.
/// With `treelet_rounds` > 0 every BVH row, passed or not, gets a copy with that many treelet
/// sweeps after it. Without `sweep`, a knob set in `knobs` replaces its default (an AAC delta or
/// epsilon gives one AAC setting, the other at its default); InputError for a knob with `sweep`
/// or of a builder not in `builders`.
[[nodiscard]] std::vector<BuilderSetting> timing_settings(const std::vector<BuilderKind>& builders, bool sweep,
                                                          const std::vector<int>& pass_rounds = {},
                                                          const std::vector<int>& hybrid_sizes = {},
                                                          int treelet_rounds = 0, const BuilderKnobs& knobs = {});

/// The default builders of `agglo time`: every one but the O(N^3) naive loop.
[[nodiscard]] std::vector<BuilderKind> default_timing_builders();

/// What to time.
struct TimingOptions {
    std::vector<std::string> scenes{"default"}; ///< SCENE specs (load_scene), or CSV point files (*.csv)
    std::vector<int> threads{1, 2, 4};          ///< arena sizes, ascending, each once
    int repeat = 3;                             ///< timed builds per row; the median is reported
    std::vector<BuilderSetting> settings;       ///< what runs, in this order
    /// What every BVH row shares of its recipe: metric (agglomerative builders), hybrid weight and
    /// binning, treelet leaves, leaf collapse; builder, knobs and stage sizes come from the row.
    BvhRecipe recipe;
    bool rays = false; ///< also ray cast each tree (ray cost per primary ray)
    /// Called after each row with (rows done, rows in all, "scene builder threads"); empty to skip.
    std::function<void(std::size_t, std::size_t, const std::string&)> progress;
};

/// What a row's cost measures: the SAH cost of a BVH over a scene's triangles, or for a point
/// set (Ward linkage) the sum of the tree's merge heights on SciPy's scale, sqrt(2 d) (the sum of
/// d itself is the same for every tree: the total sum of squares).
enum class CostKind { sah, height_sum };

/// "sah" or "height_sum".
[[nodiscard]] const char* name_of(CostKind kind);

/// One scene (or point set), builder setting and thread count.
struct TimingRow {
    std::string scene;
    std::size_t elements = 0;  ///< triangles, or points
    std::size_t dimension = 3; ///< of the points; 3 for scenes
    BuilderSetting setting;
    int threads = 1;
    bool oversubscribed = false;                                 ///< more threads than the machine's cores
    double median_seconds = 0, min_seconds = 0, max_seconds = 0; ///< of the build, without the pass
    std::optional<double> hybrid_median_seconds;                 ///< the hybrid top after it (hybrid_size > 0)
    std::optional<double> pass_median_seconds;                   ///< the optimizing pass after it (has_pass())
    std::optional<double> speedup; ///< the same setting's median at 1 thread over this median
    CostKind cost_kind = CostKind::sah;
    double cost = 0;                       ///< the tree's cost (cost_kind)
    double greedy_cost = 0;                ///< the same cost of the exact greedy tree of the scene
    double excess = 0;                     ///< (cost - greedy_cost) / greedy_cost: 0 when exact
    double foreign_share = 0;              ///< foreign_cluster_share(tree, greedy tree): 0 when exact
    std::optional<std::size_t> peak_bytes; ///< heap bytes of one more build at its peak, if measurable
    std::optional<double> ray_cost;        ///< k-d nodes visited plus triangle tests per primary ray (rays)
    std::optional<double> collapsed_cost;  ///< SAH cost after the recipe's leaf collapse (recipe.leaf_size > 0)
};

struct TimingResults {
    MachineInfo machine;
    int repeat = 0;
    BvhRecipe recipe; ///< TimingOptions::recipe: what every BVH row shares
    std::vector<TimingRow> rows;
};

/// Runs everything `options` asks for: on a scene the settings whose builder builds BVHs, on a
/// point set those whose builder clusters points (Ward linkage) and have no pass or hybrid top.
/// The exact greedy tree of each comes from the parallel builder; an exact builder whose tree
/// (before any hybrid top or pass) differs from it, a pass that raises the SAH cost, a tree that
/// fails validate(), or a build that differs from the same setting's first build is an
/// InternalError. Throws InputError for a bad scene or file, an empty list, a scene no setting
/// applies to, and the naive builder on more than 5000 elements.
[[nodiscard]] TimingResults run_timing(const TimingOptions& options);

/// The results as a table for people, as CSV (a header, then one line per row, the machine in
/// every line) and as one JSON object {"machine", "repeat", "rows": [...]}, n/a values empty in
/// CSV and null in JSON.
[[nodiscard]] std::string timing_table(const TimingResults& results);
[[nodiscard]] std::string timing_csv(const TimingResults& results);
[[nodiscard]] std::string timing_json(const TimingResults& results);

} // namespace agglo::app
