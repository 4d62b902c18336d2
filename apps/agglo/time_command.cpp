// `agglo time`: every builder on every thread count, timed, with the error of each against the
// exact greedy tree, as a table, CSV and JSON.

#include "cli.hpp"
#include "commands.hpp"
#include "option_groups.hpp"
#include "progress.hpp"
#include "recipe_options.hpp"
#include "timing.hpp"

#include <agglo/config.hpp>
#include <agglo/core/error.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/runtime/bvh_recipe.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo::app {

namespace {

/// The builder names and sweeps as this copy of agglo has them (FLANN's only where it is built in).
const std::string& builder_list_help() {
    static const std::string text = "comma-separated builders, each once, among " + builder_names("|") +
                                    " (default: all but naive, which refuses more than 5000 elements)";
    return text;
}

const std::string& sweep_help() {
    static const std::string text =
        std::string("error against time: ploc at every radius 1, 2, 4, ... 128, aac from delta 2 to 80 and epsilon 0.3 "
                    "to 0.05") +
        (AGGLO_HAS_FLANN ? ", flann from 1 check to 512 and exact (0)" : "") +
        " (default: ploc r=16, aac at the paper's d=20 e=0.1 and d=4 e=0.2" + (AGGLO_HAS_FLANN ? ", flann c=32" : "") +
        ")";
    return text;
}

const std::string& peers_help() {
    static const std::string text =
        std::string("comma-separated peers timed after agglo's rows on scenes, each once, or none: embree-low and "
                    "embree-medium, Embree 3's rtcBuildBVH at LOW (Morton) and MEDIUM (binned SAH), agglo's SAH "
                    "constants, one triangle per leaf, one device kept for the run (") +
        (has_embree_peer() ? "built in" : "not built in: Embree 3 was not found") +
        "; default: both when neither --builder, --builders nor --preset is given, else none)";
    return text;
}

constexpr std::array<std::string_view, 2> peer_names{"embree-low", "embree-medium"};

constexpr std::string_view builders_group = "Builders and knobs", runs_group = "Threads and repeats";

/// The recipe group of 'agglo build' but the options `own` defines: its lists (--hybrid,
/// --optimize, --treelets) take one value or several.
std::vector<cli::OptionSpec> shared_recipe_options(std::span<const cli::OptionSpec> own) {
    std::vector<cli::OptionSpec> rest;
    for (const cli::OptionSpec& spec : recipe_options())
        if (std::none_of(own.begin(), own.end(), [&](const cli::OptionSpec& o) { return o.name == spec.name; }))
            rest.push_back(spec);
    return rest;
}

std::vector<cli::OptionSpec> time_options() {
    const std::array<cli::OptionSpec, 13> own{{
        {"SCENE...", "",
         "scenes as for 'agglo build' (default: default), or CSV point files (*.csv, as for 'agglo cluster'): a point "
         "file is clustered under Ward linkage by the builders that cluster points, its cost the sum of the merge "
         "heights on SciPy's scale; scenes get the builders that build BVHs, cost the SAH cost",
         "Input"},
        {"--builders", "LIST", builder_list_help(), builders_group},
        {"--sweep", "", sweep_help(), builders_group},
        {"--preset", "LIST",
         "rows 'preset P: ...' for each preset of the comma-separated list (exact, fast, quality; as 'agglo build "
         "--preset'), each its whole recipe, after the builders' rows; alone, without --builder or --builders, only "
         "these rows",
         builders_group},
        {"--peers", "LIST", peers_help(), builders_group},
        {"--optimize", "LIST",
         "after each BVH setting, rows 'BUILDER + pass R': the same build, then R rounds of reinsertion, for each R "
         "of the list (as 'agglo build --optimize'); the pass is timed apart (column 'pass s'), the cost is the "
         "passed tree's",
         builders_group},
        {"--hybrid", "LIST",
         "after each BVH setting, rows 'BUILDER + hybrid top S=S', each also followed by every pass (as 'agglo build "
         "--hybrid'), timed apart (column 'hybrid s')",
         builders_group},
        {"--treelets", "T",
         "after each BVH row (built, hybrid or passed), its copy '... + treelets T': T sweeps of treelet "
         "restructuring (as 'agglo build --treelets'), timed with the pass",
         builders_group},
        {"--rays", "",
         "also ray cast each BVH of a scene: nodes visited plus triangle tests per primary ray of a 64 x 48 image of "
         "the default view (column 'ray cost')",
         runs_group},
        {"--threads", "LIST", "comma-separated oneTBB arena sizes, 1 to 1024", runs_group, "1,2,4"},
        {"--repeat", "N", "timed builds per row, 1 to 1000; the median is reported", runs_group, "3"},
        {"--csv", "FILE", "write the rows as CSV (a header, then one line per row, the machine in each)", "Output"},
        {"--json", "FILE", "write the machine and the rows as one JSON object", "Output"},
    }};
    return cli::options_of({own, shared_recipe_options(own), progress_option()});
}

/// Most timed builds per row.
constexpr int max_repeat = 1000;

/// What every BVH row shares of the recipe options (metric, hybrid weight and binning, treelet
/// leaves, leaf collapse), checked as 'agglo build' checks them with the first of each list.
BvhRecipe shared_recipe(const cli::Arguments& arguments, const std::vector<int>& hybrid_sizes,
                        const std::vector<int>& pass_rounds, int treelet_rounds) {
    cli::Arguments shared = arguments;
    for (const std::string_view option : {"--preset", "--builder", "--radius", "--delta", "--epsilon"})
        shared.values.erase(std::string(option));
    auto first_of = [&](std::string_view option, const std::vector<int>& list) {
        if (list.empty()) shared.values.erase(std::string(option));
        else shared.values[std::string(option)] = std::to_string(list.front());
    };
    first_of("--hybrid", hybrid_sizes);
    first_of("--optimize", pass_rounds);
    first_of("--treelets", treelet_rounds > 0 ? std::vector<int>{treelet_rounds} : std::vector<int>{});
    BvhRecipe recipe = parse_recipe(shared);
    recipe.hybrid_size = 0;
    recipe.reinsertion_rounds = recipe.treelet_rounds = 0;
    return recipe;
}

int run_time(const cli::Arguments& arguments) {
    TimingOptions options;
    if (!arguments.positionals.empty()) options.scenes = arguments.positionals;
    options.threads = cli::positive_int_list("--threads", arguments.get("--threads"), cli::max_threads);
    options.repeat = cli::positive_int("--repeat", arguments.get("--repeat"), max_repeat);
    const auto builders = arguments.value("--builders");
    std::vector<int> pass_rounds;
    if (const auto rounds = arguments.value("--optimize"))
        pass_rounds = cli::positive_int_list("--optimize", *rounds, int(max_pass_rounds));
    std::vector<int> hybrid_sizes;
    if (const auto sizes = arguments.value("--hybrid"))
        hybrid_sizes = cli::positive_int_list("--hybrid", *sizes, int(max_hybrid_size));
    int treelet_rounds = 0;
    if (const auto rounds = arguments.value("--treelets"))
        treelet_rounds = cli::positive_int("--treelets", *rounds, int(max_pass_rounds));
    const auto builder = arguments.value("--builder");
    if (builder && builders) throw InputError("options --builder and --builders: give one of them");
    std::vector<BvhPreset> presets;
    if (const auto list = arguments.value("--preset"))
        presets = cli::parse_list<BvhPreset>("--preset", *list, [](std::string_view item) {
            return cli::naming_option("--preset", [&] { return parse_bvh_preset(item); });
        });
    if (!presets.empty() && !builder && !builders) {
        const BuilderKnobs knobs = parse_knobs(arguments);
        if (!pass_rounds.empty() || !hybrid_sizes.empty() || treelet_rounds > 0 || arguments.flag("--sweep") ||
            knobs.ploc_radius || knobs.aac_delta || knobs.aac_epsilon || knobs.flann_checks)
            throw InputError("option --preset: a preset is a whole recipe; --optimize, --hybrid, --treelets, --sweep "
                             "and the knobs apply to the rows of --builder or --builders");
    } else {
        options.settings = timing_settings(
            builder    ? std::vector<BuilderKind>{parse_any_builder(*builder)}
            : builders ? cli::parse_list<BuilderKind>("--builders", *builders, parse_any_builder)
                       : default_timing_builders(),
            arguments.flag("--sweep"), pass_rounds, hybrid_sizes, treelet_rounds, parse_knobs(arguments));
    }
    for (const BvhPreset preset : presets) options.settings.push_back(preset_setting(preset));
    // The peers follow the default rows unless --peers says which (none: no peer).
    std::vector<PeerBuilder> peers;
    if (const auto list = arguments.value("--peers"); list && *list != "none")
        peers = cli::parse_list<PeerBuilder>("--peers", *list, [](std::string_view item) {
            return cli::naming_option("--peers", [&] {
                const auto peer = parse_choice<PeerBuilder>("peer", item, peer_names);
                (void)peer_setting(peer); // refuses a peer this agglo lacks
                return peer;
            });
        });
    else if (!list && !builder && !builders && presets.empty() && has_embree_peer())
        peers = {PeerBuilder::embree_low, PeerBuilder::embree_medium};
    for (const PeerBuilder peer : peers) options.settings.push_back(peer_setting(peer));
    options.recipe = shared_recipe(arguments, hybrid_sizes, pass_rounds, treelet_rounds);
    options.rays = arguments.flag("--rays");
    const auto csv = arguments.value("--csv"), json = arguments.value("--json");
    // Unwritable outputs fail now, not after the timings.
    if (csv) write_file(*csv, "");
    if (json) write_file(*json, "");
    if (show_progress(arguments))
        options.progress = [](std::size_t done, std::size_t total, const std::string& what) {
            draw_progress("time", done, total, what);
        };
    const TimingResults results = run_timing(options);
    std::fputs(timing_table(results).c_str(), stdout);
    if (csv) write_file(*csv, timing_csv(results));
    if (json) write_file(*json, timing_json(results));
    return 0;
}

} // namespace

const cli::Command& time_command() {
    static const cli::Command command{
        "time",
        R"(Times every builder at every thread count on each scene and prints a table per scene: for each
builder setting and thread count the median build time of N builds with the fastest and the
slowest, the speedup against the same setting at 1 thread, the tree's cost, its excess over
the exact greedy tree's and the share of its clusters not in that tree (both 0 for the exact
builders), the heap bytes of one more build at its peak, and the machine (cores, CPU, load
average before the run). A thread count above the machine's cores still runs and is marked
oversubscribed. An exact builder that misses the greedy tree is an internal error. The recipe
options of 'agglo build' apply to every BVH row (--hybrid, --optimize and --treelets as lists).
Where agglo was built with Embree 3, its LOW and MEDIUM builders follow on every scene, timed
and costed the same way (--peers).
)",
        "time every builder on 1, 2 and 4 threads, with its error against the greedy tree",
        time_options(),
        "",
        R"(  agglo time
  agglo time random:100000 grid:20000 --builders local,parallel,ploc --threads 1,2 --csv t.csv
  agglo time default --builders ploc,aac --sweep --threads 1 --json sweep.json
  agglo time default --preset exact,fast,quality --threads 1,2
  agglo time default --builders local,parallel --peers embree-medium
  agglo time default --builder parallel --hybrid 8 --optimize 2 --treelets 1 --leaves 8)",
        run_time};
    return command;
}

} // namespace agglo::app
