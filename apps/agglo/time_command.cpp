// `agglo time`: every builder on every thread count, timed, with the error of each against the
// exact greedy tree, as a table, CSV and JSON.

#include "cli.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "timing.hpp"

#include <agglo/config.hpp>
#include <agglo/core/error.hpp>
#include <agglo/runtime/build.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

namespace agglo::app {

namespace {

std::string time_usage() {
    const bool flann = AGGLO_HAS_FLANN;
    return "Usage: agglo time [SCENE...] [--builders LIST] [--sweep] [--optimize LIST] [--hybrid LIST]\n"
           "                  [--treelets T] [--threads 1,2,4] [--repeat N] [--rays] [--csv FILE]\n"
           "                  [--json FILE] [--progress]\n"
           "\n"
           "Times every builder at every thread count on each scene and prints a table per scene: for each\n"
           "builder setting and thread count the median build time of N builds with the fastest and the\n"
           "slowest, the speedup against the same setting at 1 thread, the tree's cost, its excess over\n"
           "the exact greedy tree's and the share of its clusters not in that tree (both 0 for the exact\n"
           "builders), the heap bytes of one more build at its peak, and the machine (cores, CPU, load\n"
           "average before the run). A thread count above the machine's cores still runs and is marked\n"
           "oversubscribed. An exact builder that misses the greedy tree is an internal error.\n"
           "\n"
           "Input:\n"
           "  SCENE...         scenes as for 'agglo build' (default: default), or CSV point files (*.csv,\n"
           "                   as for 'agglo cluster'): a point file is clustered under Ward linkage by the\n"
           "                   builders that cluster points, its cost the sum of the merge heights on\n"
           "                   SciPy's scale; scenes get the builders that build BVHs, cost the SAH cost\n"
           "\n"
           "Builders and knobs:\n"
           "  --builders LIST  comma-separated builders, each once, among\n"
           "                   " +
           builder_names("|") +
           "\n"
           "                   (default: all but naive, which refuses more than 5000 elements)\n"
           "  --sweep          error against time: ploc at every radius 1, 2, 4, ... 128, aac from delta\n"
           "                   2 to 80 and epsilon 0.3 to 0.05" +
           std::string(flann ? ", flann from 1 check to 512 and exact (0)" : "") +
           "\n"
           "                   (default: ploc r=16, aac at the paper's d=20 e=0.1 and d=4 e=0.2" +
           std::string(flann ? ", flann c=32" : "") +
           ")\n"
           "  --optimize LIST  after each BVH setting, rows 'BUILDER + pass R': the same build, then R\n"
           "                   rounds of reinsertion, for each R of the list (as 'agglo build --optimize');\n"
           "                   the pass is timed apart (column 'pass s'), the cost is the passed tree's\n"
           "  --hybrid LIST    after each BVH setting, rows 'BUILDER + hybrid top S=S', each also followed\n"
           "                   by every pass (as 'agglo build --hybrid'), timed apart (column 'hybrid s')\n"
           "  --treelets T     after each BVH row (built, hybrid or passed), its copy '... + treelets T':\n"
           "                   T sweeps of treelet restructuring (as 'agglo build --treelets'), timed with\n"
           "                   the pass\n"
           "\n"
           "Threads and repeats:\n"
           "  --threads LIST   comma-separated oneTBB arena sizes, 1 to 1024 (default 1,2,4)\n"
           "  --repeat N       timed builds per row, 1 to 1000 (default 3); the median is reported\n"
           "  --rays           also ray cast each BVH of a scene: nodes visited plus triangle tests per\n"
           "                   primary ray of a 64 x 48 image of the default view (column 'ray cost')\n"
           "\n"
           "Output:\n"
           "  --csv FILE       write the rows as CSV (a header, then one line per row, the machine in each)\n"
           "  --json FILE      write the machine and the rows as one JSON object\n"
           "  --progress       draw a progress bar on stderr (default: only when stderr is a terminal)\n"
           "  -h, --help       print this help\n"
           "\n"
           "Examples:\n"
           "  agglo time\n"
           "  agglo time random:100000 grid:20000 --builders local,parallel,ploc --threads 1,2 --csv t.csv\n"
           "  agglo time default --builders ploc,aac --sweep --threads 1 --json sweep.json\n";
}

constexpr std::array<cli::OptionSpec, 11> time_options{{{"--threads", "LIST"},
                                                        {"--repeat", "N"},
                                                        {"--builders", "LIST"},
                                                        {"--sweep", ""},
                                                        {"--rays", ""},
                                                        {"--optimize", "LIST"},
                                                        {"--treelets", "T"},
                                                        {"--hybrid", "LIST"},
                                                        {"--csv", "FILE"},
                                                        {"--json", "FILE"},
                                                        {"--progress", ""}}};
constexpr std::array<std::string_view, 1> time_positionals{"SCENE..."};

/// Most timed builds per row.
constexpr int max_repeat = 1000;
/// Most reinsertion rounds per pass (as agglo build --optimize).
constexpr int max_pass_rounds = 1 << 20;
/// Largest kept cluster of a hybrid top (as agglo build --hybrid).
constexpr int max_hybrid_size = 1 << 30;

std::vector<BuilderKind> parse_builder_list(const std::string& text) {
    std::vector<BuilderKind> builders;
    for (const std::string_view item : cli::split_list(text)) {
        if (item.empty()) throw InputError("option --builders: '" + text + "' has an empty item");
        const BuilderKind builder = parse_any_builder(item);
        if (std::find(builders.begin(), builders.end(), builder) != builders.end())
            throw InputError("option --builders: '" + std::string(item) + "' is listed twice");
        builders.push_back(builder);
    }
    return builders;
}

} // namespace

int run_time(const std::vector<std::string>& args) {
    const cli::Arguments arguments = cli::parse("agglo time", args, time_options, time_positionals);
    if (arguments.help) {
        std::fputs(time_usage().c_str(), stdout);
        return 0;
    }
    TimingOptions options;
    if (!arguments.positionals.empty()) options.scenes = arguments.positionals;
    if (const auto threads = arguments.value("--threads"))
        options.threads = cli::positive_int_list("--threads", *threads, cli::max_threads);
    options.repeat = cli::positive_int("--repeat", arguments.value("--repeat").value_or("3"), max_repeat);
    const auto builders = arguments.value("--builders");
    std::vector<int> pass_rounds;
    if (const auto rounds = arguments.value("--optimize"))
        pass_rounds = cli::positive_int_list("--optimize", *rounds, max_pass_rounds);
    std::vector<int> hybrid_sizes;
    if (const auto sizes = arguments.value("--hybrid"))
        hybrid_sizes = cli::positive_int_list("--hybrid", *sizes, max_hybrid_size);
    int treelet_rounds = 0;
    if (const auto rounds = arguments.value("--treelets"))
        treelet_rounds = cli::positive_int("--treelets", *rounds, max_pass_rounds);
    options.settings = timing_settings(builders ? parse_builder_list(*builders) : default_timing_builders(),
                                       arguments.flag("--sweep"), pass_rounds, hybrid_sizes, treelet_rounds);
    options.rays = arguments.flag("--rays");
    const auto csv = arguments.value("--csv"), json = arguments.value("--json");
    // Unwritable outputs fail now, not after the timings.
    if (csv) write_file(*csv, "");
    if (json) write_file(*json, "");
    if (arguments.flag("--progress") || stderr_is_terminal())
        options.progress = [](std::size_t done, std::size_t total, const std::string& what) {
            draw_progress("time", done, total, what);
        };
    const TimingResults results = run_timing(options);
    std::fputs(timing_table(results).c_str(), stdout);
    if (csv) write_file(*csv, timing_csv(results));
    if (json) write_file(*json, timing_json(results));
    return 0;
}

} // namespace agglo::app
