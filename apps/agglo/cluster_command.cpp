// `agglo cluster`: hierarchical clustering of a CSV point file into a SciPy linkage matrix.

#include "cli.hpp"
#include "commands.hpp"
#include "recipe_options.hpp"

#include <agglo/config.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/io/csv_points.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/runtime/linkage.hpp>

#include <array>
#include <charconv>
#include <cstdio>
#include <string>
#include <vector>

namespace agglo::app {

namespace {

std::string cluster_usage() {
    return "Usage: agglo cluster POINTS.csv --linkage single|complete|average|weighted|centroid|median|ward\n"
           "                     [--builder auto|matrix|vector|" +
           builder_names("|", BuilderNames::points) +
           "] [--checks C]\n"
           "                     --out Z.csv\n"
           "\n"
           "Clusters the points of a CSV file under Euclidean distances by one of SciPy's seven linkage\n"
           "methods, with the algorithms of the Python module's agglo.linkage, and writes the linkage matrix\n"
           "as scipy.cluster.hierarchy.linkage returns it: one line 'id1,id2,height,size' per merge, ids\n"
           "below N the points, N+i the cluster of line i, heights on SciPy's scale (Ward: sqrt(2 x the\n"
           "increase of the sum of squares); centroid and median: the distance between the cluster\n"
           "centres). Every builder but flann gives SciPy's clusters; where distances tie exactly, all but\n"
           "matrix may pick another of the equally greedy merges. Prints one summary line.\n"
           "\n"
           "Input:\n"
           "  POINTS.csv       one point per line, comma-separated numbers, any number of coordinates, the\n"
           "                   same on every line; a first line that is not all numbers is a header\n"
           "  --linkage L      single, complete, average, weighted, centroid, median or ward (required)\n"
           "\n"
           "Builder and knobs:\n"
           "  --builder B      the algorithm (default auto):\n"
           "     auto          the fastest exact one: for ward, centroid and median the k-d tree builders\n"
           "                   up to 16 coordinates (parallel for ward, heap for the others), then vector\n"
           "                   (for ward only up to 48 coordinates or from 16385 points on, else matrix);\n"
           "                   for single Boruvka's tree over a k-d tree (up to 4 coordinates, 8 from\n"
           "                   32768 points on), else Prim's, both O(N) memory; else matrix\n"
           "     matrix        SciPy's own algorithms on the distance matrix: its rows bit for bit, ties\n"
           "                   included; any method and dimension, O(N^2) memory\n"
           "     vector        ward, centroid and median from the clusters' centroids: any dimension,\n"
           "                   O(N D) memory\n"
           "     naive, heap   ward, centroid and median on 1 to 16 coordinates: the O(N^3) oracle (at\n"
           "                   most 5000 points), the heap builder over a k-d tree\n"
           "     local, parallel  ward only, 1 to 16 coordinates: the locally-ordered builder, sequential\n"
           "                   or on every core\n" +
           std::string(
               AGGLO_HAS_FLANN
                   ? "     flann         ward only, 1 to 16 coordinates, approximate: best matches from FLANN's\n"
                     "                   k-means tree (Muja and Lowe 2009), sequential\n"
                     "  --checks C       flann only: points examined per best-match query (default 32; 0:\n"
                     "                   exact, the greedy tree)\n"
                   : "") +
           "\n"
           "Threads:\n"
           "  agglo cluster runs in oneTBB's default arena, on every core: auto, matrix, vector and\n"
           "  parallel spread their work over them; naive, heap, local" +
           (AGGLO_HAS_FLANN ? " and flann" : "") +
           " run on one.\n"
           "\n"
           "Output:\n"
           "  --out FILE       where to write the linkage matrix (required)\n"
           "  -h, --help       print this help\n"
           "\n"
           "Bad input (a file, line and column that do not parse, a builder that does not fit the method)\n"
           "is one 'agglo: error:' line on stderr and exit code 2.\n"
           "\n"
           "Examples:\n"
           "  agglo cluster points.csv --linkage ward --out Z.csv\n"
           "  agglo cluster points.csv --linkage average --builder matrix --out Z.csv\n" +
           std::string(AGGLO_HAS_FLANN
                           ? "  agglo cluster points.csv --linkage ward --builder flann --checks 64 --out Z.csv\n"
                           : "");
}

constexpr std::array<cli::OptionSpec, 4> cluster_options{
    {{"--linkage", "METHOD"}, {"--builder", "BUILDER"}, {"--checks", "C"}, {"--out", "FILE"}}};
constexpr std::array<std::string_view, 1> cluster_positionals{"POINTS.csv"};

/// "id1,id2,height,size\n" with the height as printf's %.17g would print it (round-trips),
/// but locale-independent.
std::string linkage_line(const LinkageRow& row) {
    std::array<char, 40> height{};
    const auto end =
        std::to_chars(height.data(), height.data() + height.size(), row.height, std::chars_format::general, 17).ptr;
    return std::to_string(row.id1) + "," + std::to_string(row.id2) + "," + std::string(height.data(), end) + "," +
           std::to_string(row.size) + "\n";
}

} // namespace

int run_cluster(const std::vector<std::string>& args) {
    const cli::Arguments arguments = cli::parse("agglo cluster", args, cluster_options, cluster_positionals);
    if (arguments.help) {
        std::fputs(cluster_usage().c_str(), stdout);
        return 0;
    }
    const Linkage linkage = parse_linkage(cli::required_value("agglo cluster", arguments, "--linkage"));
    const std::string out_path = cli::required_value("agglo cluster", arguments, "--out");
    const std::string builder_name = arguments.value("--builder").value_or("auto");
    // Every option is checked before the file is read. auto, matrix and vector are linkage()'s
    // own algorithms; every other name is a point builder of cluster_points.
    const LinkageOptions choice = parse_linkage_builder(builder_name);
    const bool point_builder = choice.algorithm == LinkageAlgorithm::points;
    const BuilderKind builder = choice.point_builder;
    const BuilderKnobs knobs = parse_knobs(arguments);
    if (point_builder) validate_knobs(builder, knobs, recipe_option);
    else if (arguments.value("--checks"))
        throw InputError("--checks is the search budget of --builder flann; the " + builder_name + " builder has none");
    if ((point_builder || builder_name == "vector") && !has_point_policy(linkage))
        throw InputError(std::string(name_of(linkage)) + " linkage has no " + (point_builder ? "point" : "vector") +
                         " builder (it needs the distance matrix): use --builder auto or matrix");
    const PointTable points = read_csv_points(arguments.positionals[0]);
    std::vector<LinkageRow> rows;
    std::string knobs_note;
    if (point_builder) {
        check_element_count(builder, points.rows(), recipe_option);
        rows = scipy_linkage(linkage, cluster_points(builder, linkage, points, nullptr, knobs.values()));
        if (const std::string text = knobs_text(builder, knobs.values()); !text.empty()) knobs_note = " " + text;
    } else {
        rows = agglo::linkage(linkage, points, parse_linkage_builder(builder_name));
    }
    std::string text;
    for (const LinkageRow& row : rows) text += linkage_line(row);
    write_file(out_path, text);
    std::printf("%zu points in %zu dimensions: wrote %zu merges (%s linkage, %s builder%s) to %s\n", points.rows(),
                points.dimension, rows.size(), std::string(name_of(linkage)).c_str(), builder_name.c_str(),
                knobs_note.c_str(), out_path.c_str());
    return 0;
}

} // namespace agglo::app
