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

/// The names --builder takes: linkage()'s own algorithms, then the point builders.
const std::string& builder_choices() {
    static const std::string choices = "auto|matrix|vector|" + builder_names("|", BuilderNames::points);
    return choices;
}

const std::string& builder_help() {
    static const std::string text =
        std::string("the algorithm:\n"
                    "auto: the fastest exact one: for ward, centroid and median the k-d tree builders up to 16 "
                    "coordinates (parallel for ward, heap for the others), then vector (for ward only up to 48 "
                    "coordinates or from 16385 points on, else matrix); for single Boruvka's tree over a k-d tree (up "
                    "to 4 coordinates, 8 from 32768 points on), else Prim's, both O(N) memory; else matrix\n"
                    "matrix: SciPy's own algorithms on the distance matrix: its rows bit for bit, ties included; any "
                    "method and dimension, O(N^2) memory\n"
                    "vector: ward, centroid and median from the clusters' centroids: any dimension, O(N D) memory\n"
                    "naive, heap: ward, centroid and median on 1 to 16 coordinates: the O(N^3) oracle (at most 5000 "
                    "points), the heap builder over a k-d tree\n"
                    "local, parallel: ward only, 1 to 16 coordinates: the locally-ordered builder, sequential or on "
                    "every core") +
        (AGGLO_HAS_FLANN ? "\nflann: ward only, 1 to 16 coordinates, approximate: best matches from FLANN's k-means "
                           "tree (Muja and Lowe 2009), sequential"
                         : "");
    return text;
}

std::vector<cli::OptionSpec> cluster_options() {
    return {
        {"POINTS.csv", "",
         "one point per line, comma-separated numbers, any number of coordinates, the same on every line; a first "
         "line that is not all numbers is a header",
         "Input"},
        {"--linkage", "L", "single, complete, average, weighted, centroid, median or ward", "Input", "",
         "single|complete|average|weighted|centroid|median|ward", true},
        {"--builder", "B", builder_help(), "Builder and knobs", "auto", builder_choices()},
        {"--checks", "C", "flann only: points examined per best-match query (default 32; 0: exact, the greedy tree)",
         "Builder and knobs"},
        {"--out", "FILE", "where to write the linkage matrix", "Output", "", "Z.csv", true},
    };
}

const std::string& cluster_notes() {
    static const std::string text = std::string("Threads:\n"
                                                "  agglo cluster runs in oneTBB's default arena, on every core: auto, "
                                                "matrix, vector and\n"
                                                "  parallel spread their work over them; naive, heap, local") +
                                    (AGGLO_HAS_FLANN ? " and flann" : "") +
                                    " run on one.\n"
                                    "\n"
                                    "Bad input (a file, line and column that do not parse, a builder that does not "
                                    "fit the method)\n"
                                    "is one 'agglo: error:' line on stderr and exit code 2.\n";
    return text;
}

/// "id1,id2,height,size\n" with the height as printf's %.17g would print it (round-trips),
/// but locale-independent.
std::string linkage_line(const LinkageRow& row) {
    std::array<char, 40> height{};
    const auto end =
        std::to_chars(height.data(), height.data() + height.size(), row.height, std::chars_format::general, 17).ptr;
    return std::to_string(row.id1) + "," + std::to_string(row.id2) + "," + std::string(height.data(), end) + "," +
           std::to_string(row.size) + "\n";
}

int run_cluster(const cli::Arguments& arguments) {
    const Linkage linkage = parse_linkage(arguments.get("--linkage"));
    const std::string out_path = arguments.get("--out");
    const std::string builder_name = arguments.get("--builder");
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

} // namespace

const cli::Command& cluster_command() {
    static const cli::Command command{
        "cluster",
        R"(Clusters the points of a CSV file under Euclidean distances by one of SciPy's seven linkage
methods, with the algorithms of the Python module's agglo.linkage, and writes the linkage matrix
as scipy.cluster.hierarchy.linkage returns it: one line 'id1,id2,height,size' per merge, ids
below N the points, N+i the cluster of line i, heights on SciPy's scale (Ward: sqrt(2 x the
increase of the sum of squares); centroid and median: the distance between the cluster
centres). Every builder but flann gives SciPy's clusters; where distances tie exactly, all but
matrix may pick another of the equally greedy merges. Prints one summary line.
)",
        "cluster the points of a CSV file, write a SciPy linkage matrix",
        cluster_options(),
        cluster_notes(),
        std::string("  agglo cluster points.csv --linkage ward --out Z.csv\n"
                    "  agglo cluster points.csv --linkage average --builder matrix --out Z.csv") +
            (AGGLO_HAS_FLANN ? "\n  agglo cluster points.csv --linkage ward --builder flann --checks 64 --out Z.csv"
                             : ""),
        run_cluster};
    return command;
}

} // namespace agglo::app
