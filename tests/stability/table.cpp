// agglo_stability_table: prints the case x builder tables of tests/STABILITY.md (Markdown).
// Every figure is measured by this run (times on the machine it runs on; outcomes and depths
// are machine-independent). Usage: agglo_stability_table > table.md
//   1. every named case x every policy x every builder: outcome (identical to the greedy tree
//      and all checks of check_case passed, or the problem), time, maximum tree depth;
//   2. bad input: the InputError message of every builder;
//   3. malformed CSV files: the reader's message.

#include "stability/harness.hpp"

#include <agglo/io/csv_points.hpp>

#include <cstdio>
#include <sstream>
#include <string>

using namespace agglo;
using namespace agglo::stability;

namespace {

std::string cell(const Run& run) {
    char time[32];
    std::snprintf(time, sizeof time, "%.2f ms", run.seconds * 1e3);
    if (!run.problem.empty()) return "**" + run.problem + "**";
    return std::string("identical, ") + time;
}

const Run* find(const CaseResult& r, const std::string& builder) {
    for (const Run& run : r.runs)
        if (run.builder == builder) return &run;
    return nullptr;
}

std::size_t failures = 0;

template <class D>
void rows_of(const NamedCase& c, const char* policy, std::size_t n) {
    const auto elements = case_elements<D>(c, n, 42);
    const CaseResult r = check_case<D>(elements);
    failures += !r.ok();
    std::size_t depth = 0;
    for (const Run& run : r.runs) depth = std::max(depth, run.depth);
    std::printf("| %s | %s | %zu |", c.name, policy, n);
    for (const char* builder : {"naive", "heap", "local", "parallel:1", "parallel:2", "parallel:3"}) {
        const Run* run = find(r, builder);
        std::printf(" %s |", run ? cell(*run).c_str() : "—");
    }
    const Run* local = find(r, "local");
    const Run* heap = find(r, "heap");
    std::printf(" %zu | %.2f | %.1f |\n", depth, local ? double(local->stats.chain_steps) / double(n) : 0.0,
                heap ? double(heap->stats.nodes_visited) /
                           double(std::max<std::uint64_t>(1, heap->stats.best_match_queries))
                     : 0.0);
}

/// A message as a Markdown table cell: a '|' (as in "|coordinate|") would end the cell.
std::string table_cell(const std::string& text) {
    std::string cell;
    for (char c : text) {
        if (c == '|') cell += '\\';
        cell += c;
    }
    return cell;
}

/// The InputError of every builder (one message when they agree), as a table cell.
template <class D>
std::string error_of(const std::vector<typename D::Element>& elements) {
    std::string all;
    auto attempt = [&](const char* name, auto&& build) {
        std::string message;
        try {
            (void)build();
            message = "no error";
        } catch (const InputError& e) {
            message = e.what();
        } catch (const std::exception& e) {
            message = std::string("not an InputError: ") + e.what();
        }
        if (all.empty()) all = message;
        else if (all != message) all += std::string(" / ") + name + ": " + message;
    };
    stability::for_each_exact_builder<D>(elements, 3, attempt);
    return table_cell(all);
}

std::string csv_error(const std::string& text) {
    std::istringstream in(text);
    try {
        const PointTable t = read_csv_points(in, "points.csv");
        return "accepted: " + std::to_string(t.rows()) + " rows of " + std::to_string(t.dimension);
    } catch (const InputError& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("not an InputError: ") + e.what();
    }
}

std::string printable(const std::string& text) {
    std::string out;
    for (char ch : text.substr(0, 40)) {
        if (ch == '\n') out += "\\n";
        else if (ch == '\r') out += "\\r";
        else if (ch == '|') out += "\\|";
        else out += ch;
    }
    return "`" + out + (text.size() > 40 ? "...` (" + std::to_string(text.size()) + " bytes)" : "`");
}

} // namespace

int main() {
    std::printf("### Case x builder\n\n");
    std::printf("Each row: one case, one policy, N elements (seed 42); every builder that accepts the policy. "
                "\"identical\" = the greedy tree (same clusters and linkage rows as the oracle: naive for N <= %zu, "
                "heap above), validate() passes, every height and summary finite, each height = d(children) bit "
                "for bit, work within the provable bounds, parallel trees bitwise equal at 1, 2, 3 threads. "
                "Depth: maximum tree depth. chain/N: locally-ordered chain steps per element (bound 2). "
                "visits/query: k-d nodes opened per heap-builder query.\n\n",
                naive_limit);
    std::printf("| case | policy | N | naive | heap | local | parallel 1 | parallel 2 | parallel 3 | depth | chain/N | "
                "visits/query |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const NamedCase& c : named_cases()) {
        for_each_policy([&]<class D>(const char* policy) {
            if constexpr (set_summaries<D>) {
                rows_of<D>(c, policy, 40);
            } else {
                rows_of<D>(c, policy, 150);
                rows_of<D>(c, policy, 1000);
            }
        });
    }
    for (std::size_t n : {1u, 2u, 3u})
        for_each_policy([&]<class D>(const char* policy) {
            static const NamedCase tiny{"counts", "N = 1, 2, 3 (random)",
                                        [](std::size_t k, std::uint64_t s) { return random_boxes(k, s, 0, 1, 0.1); }};
            rows_of<D>(tiny, policy, n);
        });

    std::printf("\n### Bad input (the InputError of every builder; one message means all builders agree)\n\n");
    std::printf("| input | policy | message |\n|---|---|---|\n");
    auto bad_box = [&]<class D>(const char* policy, const char* what, auto&& spoil) {
        auto boxes = to_elements<D>(random_boxes(10, 3, 0, 1, 0.1));
        spoil(boxes);
        std::printf("| %s | %s | %s |\n", what, policy, error_of<D>(boxes).c_str());
    };
    auto box_cases = [&]<class D>(const char* policy) {
        using T = typename D::Element::coordinate_type;
        bad_box.template operator()<D>(policy, "N = 0", [](auto& b) { b.clear(); });
        bad_box.template operator()<D>(policy, "NaN lower.y of element 3",
                                       [](auto& b) { b[3].lower.y = std::numeric_limits<T>::quiet_NaN(); });
        bad_box.template operator()<D>(policy, "+Inf upper.z of element 9",
                                       [](auto& b) { b[9].upper.z = std::numeric_limits<T>::infinity(); });
        bad_box.template operator()<D>(policy, "-Inf lower.x of element 0",
                                       [](auto& b) { b[0].lower.x = -std::numeric_limits<T>::infinity(); });
        bad_box.template operator()<D>(policy, "inverted x of element 5",
                                       [](auto& b) { b[5].lower.x = b[5].upper.x + 1; });
    };
    box_cases.template operator()<SurfaceArea<float>>("area<float>");
    box_cases.template operator()<Volume<double>>("volume<double>");
    bad_box.template operator()<SurfaceArea<double>>("area<double>", "upper.y = 1e160 of element 2 (beyond 2^508)",
                                                     [](auto& b) { b[2].upper.y = 1e160; });
    bad_box.template operator()<Volume<double>>("volume<double>", "lower.z = -1e103 of element 6 (beyond 2^340)",
                                                [](auto& b) { b[6].lower.z = -1e103; });
    auto point_cases = [&]<class D>(const char* policy) {
        auto points = to_elements<D>(random_boxes(10, 3, 0, 1, 0));
        points[4][1] = std::numeric_limits<double>::quiet_NaN();
        std::printf("| NaN coordinate 1 of element 4 | %s | %s |\n", policy, error_of<D>(points).c_str());
        points = to_elements<D>(random_boxes(10, 3, 0, 1, 0));
        points[7][2] = -std::numeric_limits<double>::infinity();
        std::printf("| -Inf coordinate 2 of element 7 | %s | %s |\n", policy, error_of<D>(points).c_str());
        points = to_elements<D>(random_boxes(10, 3, 0, 1, 0));
        points[1][0] = 1e300;
        std::printf("| coordinate 0 = 1e300 of element 1 | %s | %s |\n", policy, error_of<D>(points).c_str());
    };
    point_cases.template operator()<Ward<P3>>("ward");
    point_cases.template operator()<Centroid<P3>>("centroid");
    point_cases.template operator()<Diameter<P3>>("diameter");
    point_cases.template operator()<ConvexHullVolume<P3>>("hull volume");

    std::printf("\n### Malformed CSV point files (read_csv_points)\n\n| input | message |\n|---|---|\n");
    const std::string long_line = std::string(2'000'000, '1');
    std::string many_columns;
    for (int i = 0; i < 100; ++i) many_columns += "1,";
    many_columns += "1\n" + many_columns.substr(2); // 101 columns, then 100
    for (const std::string& text :
         {std::string("x,y\n1,2\n3\n"), std::string("1,2\n3,4,5\n"), std::string("1,2\n3,"), std::string("1,nan\n"),
          std::string("1,2\ninf,3\n"), std::string("1,2\n3,abc\n"), std::string("1,2\n3,4x\n"),
          std::string("1,2\n1e999,3\n"), std::string("1,2\n\n3,4\n"), std::string(""), std::string("x,y\n"),
          std::string("1,,2\n"), std::string("0x10,2\n"), many_columns, long_line, std::string("1,2\n") + long_line,
          std::string("1,2\n3,4\0\n", 9)})
        std::printf("| %s | %s |\n", printable(text).c_str(), csv_error(text).c_str());
    std::printf("\n%zu of the case rows failed.\n", failures);
    return failures == 0 ? 0 : 1;
}
