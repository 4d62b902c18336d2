// `agglo cluster`: hierarchical clustering of a CSV point file into a SciPy linkage matrix.

#include "cli.hpp"
#include "commands.hpp"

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
    return "Usage: agglo cluster POINTS.csv --linkage METHOD [--builder auto|matrix|vector|" +
           builder_names("|", BuilderNames::points) +
           "] [--checks C] --out Z.csv\n"
           "\n"
           "Clusters the points of a CSV file (one point per line, any number of comma-separated\n"
           "numbers, optional header line) under Euclidean distances and writes the linkage matrix as\n"
           "scipy.cluster.hierarchy.linkage does: one line 'id1,id2,height,size' per merge, ids below N\n"
           "are points, N+i the cluster of line i, heights on SciPy's scale (Ward: sqrt(2 * increase of\n"
           "the sum of squares); centroid and median: the distance between the cluster centres).\n"
           "\n"
           "Options:\n"
           "  --linkage L   single, complete, average, weighted, centroid, median or ward (required)\n"
           "  --builder B   auto (default): the fastest exact algorithm (for ward, centroid and median the\n"
           "                k-d tree builders up to 16 coordinates, then vector, for ward only up to 48\n"
           "                or from 16385 points on; Boruvka's or Prim's tree for single; else matrix);\n"
           "                matrix: SciPy's own algorithms on the distance matrix, its rows bit for bit\n"
           "                (O(N^2) memory); vector: ward, centroid and median from the clusters'\n"
           "                centroids, any dimension, O(N D) memory; for ward, centroid and median up to\n"
           "                16 coordinates one k-d point builder: naive (O(N^3), at most 5000 points),\n"
           "                heap, local or parallel (all cores), exact; or flann, approximate (FLANN's\n"
           "                k-means tree); local, parallel and flann refuse centroid and median\n"
           "  --checks C    flann only: points FLANN examines per best-match query (default 32; 0: exact,\n"
           "                the same tree as the exact builders)\n"
           "  --out FILE    where to write the linkage matrix (required)\n"
           "  -h, --help    print this help\n";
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
    // Every option is checked before the file is read.
    const bool point_builder = builder_name != "auto" && builder_name != "matrix";
    const BuilderKind builder = point_builder ? parse_builder(builder_name) : BuilderKind::local;
    const ApproximateKnobs knobs = point_builder ? approximate_knobs(arguments, builder) : ApproximateKnobs{};
    if (!point_builder && arguments.value("--checks"))
        throw InputError("--checks is the search budget of --builder flann; the " + builder_name + " builder has none");
    const PointTable points = read_csv_points(arguments.positionals[0]);
    std::vector<LinkageRow> rows;
    std::string knobs_note;
    if (point_builder) {
        check_builder_size(builder, points.rows());
        rows = scipy_linkage(linkage, cluster_points(builder, linkage, points, nullptr, knobs));
        if (const std::string text = knobs_text(builder, knobs); !text.empty()) knobs_note = " " + text;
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
