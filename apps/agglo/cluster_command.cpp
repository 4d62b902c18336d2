// `agglo cluster`: hierarchical clustering of a CSV point file into a SciPy linkage matrix.

#include "cli.hpp"
#include "commands.hpp"

#include <agglo/core/cluster_tree.hpp>
#include <agglo/io/csv_points.hpp>
#include <agglo/runtime/build.hpp>

#include <array>
#include <charconv>
#include <cstdio>
#include <string>

namespace agglo::app {

namespace {

std::string cluster_usage() {
    return "Usage: agglo cluster POINTS.csv --linkage ward|centroid [--builder " +
           builder_names("|", BuilderNames::points) +
           "] [--checks C] --out Z.csv\n"
           "\n"
           "Clusters the points of a CSV file (one point per line, 1 to 16 comma-separated numbers,\n"
           "optional header line) and writes the linkage matrix as scipy.cluster.hierarchy.linkage\n"
           "does: one line 'id1,id2,height,size' per merge, ids below N are points, N+i the cluster\n"
           "of line i; Ward heights are sqrt(2 * increase of the sum of squares), centroid heights the\n"
           "distance between the centroids.\n"
           "\n"
           "Options:\n"
           "  --linkage L   ward or centroid (required)\n"
           "  --builder B   naive (O(N^3), at most 5000 points), heap, local or parallel (all cores),\n"
           "                exact; or flann, approximate (FLANN's k-means tree); local, parallel and flann\n"
           "                refuse centroid; default local for ward, heap for centroid\n"
           "  --checks C    flann only: points FLANN examines per best-match query (default 32; 0: exact,\n"
           "                the same tree as the exact builders)\n"
           "  --out FILE    where to write the linkage matrix (required)\n"
           "  -h, --help    print this help\n";
}

constexpr std::array<cli::OptionSpec, 4> cluster_options{
    {{"--linkage", "ward|centroid"}, {"--builder", "BUILDER"}, {"--checks", "C"}, {"--out", "FILE"}}};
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
    const BuilderKind default_builder = linkage == Linkage::ward ? BuilderKind::local : BuilderKind::heap;
    const auto builder_name = arguments.value("--builder");
    const BuilderKind builder = builder_name ? parse_builder(*builder_name) : default_builder;
    const ApproximateKnobs knobs = approximate_knobs(arguments, builder);

    const PointTable points = read_csv_points(arguments.positionals[0]);
    check_builder_size(builder, points.rows());
    const ClusterTree tree = cluster_points(builder, linkage, points, nullptr, knobs);
    const std::vector<LinkageRow> rows = scipy_linkage(linkage, tree);
    std::string text;
    for (const LinkageRow& row : rows) text += linkage_line(row);
    write_file(out_path, text);
    const std::string knobs_note = knobs_text(builder, knobs);
    std::printf("%zu points in %zu dimensions: wrote %zu merges (%s linkage, %s builder%s) to %s\n", points.rows(),
                points.dimension, rows.size(), std::string(name_of(linkage)).c_str(),
                std::string(name_of(builder)).c_str(), knobs_note.empty() ? "" : (" " + knobs_note).c_str(),
                out_path.c_str());
    return 0;
}

} // namespace agglo::app
