// agglo_bench_bvh's output: the Markdown tables of perf/RESULTS.md and one JSON line per scene.

#include "bench_bvh_tables.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

namespace agglo_bench {

namespace {

std::string fixed(double value, int digits) {
    if (value < 0) return "-";
    char text[64];
    std::snprintf(text, sizeof(text), "%.*f", digits, value);
    return text;
}

std::string with_commas(std::size_t value) {
    std::string digits = std::to_string(value), out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

/// A short table name: a file's stem, a level's map name; generators as given.
std::string display_name(const std::string& spec) {
    if (spec.starts_with("subdivide:")) {
        const std::size_t colon = spec.find(':', 10);
        if (colon != std::string::npos) return spec.substr(0, colon + 1) + display_name(spec.substr(colon + 1));
    }
    if (spec.find('/') == std::string::npos && spec.find('.') == std::string::npos) return spec;
    std::string name = spec.substr(spec.find_last_of('/') + 1);
    if (const std::size_t dot = name.find_last_of('.'); dot != std::string::npos && dot > 0) name.resize(dot);
    return name;
}

/// A tree's SAH cost and ray time over Embree MEDIUM's, and whether they meet the goal of the
/// pass tables (<= 0.92x and <= 0.95x).
struct AgainstMedium {
    double sah, ray;
    bool goal_met;
};

AgainstMedium against_medium(const SceneResult& r, Column column, Traced traced) {
    const double sah = r.sah[column] / r.sah[medium_2t], ray = r.render_ms[traced] / r.render_ms[traced_medium];
    return {sah, ray, sah <= 0.92 && ray <= 0.95};
}

/// A table's header row and alignment row.
void print_columns(const char* header, const char* alignment) { std::printf("%s\n%s\n", header, alignment); }

/// A table's title, then its header and alignment rows.
void print_head(const char* title, const char* header, const char* alignment) {
    std::printf("\n### %s\n\n", title);
    print_columns(header, alignment);
}

std::string ratio(double a, double b) { return a < 0 || b <= 0 ? "-" : fixed(a / b, 3); }

/// The build times of every column.
void print_build_time(const std::vector<SceneResult>& results, const Options& o) {
    std::printf("\n### Build time, ms (median of %d; 1T/2T = threads)\n\n", o.reps);
    std::printf("| scene | triangles |");
    for (const char* name : column_names) std::printf(" %s |", name);
    std::printf("\n|---|---:|");
    for (int c = 0; c < column_count; ++c) std::printf("---:|");
    std::printf("\n");
    for (const SceneResult& r : results) {
        std::printf("| %s | %s |", display_name(r.scene).c_str(), with_commas(r.triangles).c_str());
        for (double ms : r.build_ms) std::printf(" %s |", fixed(ms, ms < 100 ? 2 : 1).c_str());
        std::printf("\n");
    }
}

/// The SAH costs and the ratios between them.
void print_sah(const std::vector<SceneResult>& results) {
    std::printf(
        "\n### SAH cost (agglo::sah_cost: traversal 0.5, intersection 1, one triangle per leaf) and ratios\n\n");
    std::printf(
        "| scene | agglomerative | binned SAH | Embree LOW | Embree MEDIUM | Embree HIGH | agglo / binned SAH | "
        "agglo / Embree HIGH SAH | parallel 2T / Embree MEDIUM 2T build | agglo / binned ray time |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const SceneResult& r : results) {
        std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", display_name(r.scene).c_str(),
                    fixed(r.sah[local], 2).c_str(), fixed(r.sah[binned_1t], 2).c_str(), fixed(r.sah[low_2t], 2).c_str(),
                    fixed(r.sah[medium_2t], 2).c_str(), fixed(r.sah[high_2t], 2).c_str(),
                    ratio(r.sah[local], r.sah[binned_1t]).c_str(), ratio(r.sah[local], r.sah[high_2t]).c_str(),
                    ratio(r.build_ms[parallel_2t], r.build_ms[medium_2t]).c_str(),
                    ratio(r.render_ms[traced_agglo], r.render_ms[traced_binned]).c_str());
    }
}

/// The approximate builders against the greedy tree and Embree MEDIUM.
void print_approximate(const std::vector<SceneResult>& results) {
    std::printf("\n### Approximate builders against the exact greedy tree and Embree MEDIUM (goal: SAH excess "
                "<= 2%% at <= 1.0x Embree MEDIUM's build time, at 1 and at 2 threads)\n\n");
    std::printf("| scene | setting | SAH cost | excess over greedy | build / Embree MEDIUM 1T | build / Embree MEDIUM "
                "2T | goal met |\n");
    std::printf("|---|---|---:|---:|---:|---:|---|\n");
    for (const SceneResult& r : results)
        for (const ApproximateColumn& a : approximate_columns) {
            const int c = a.one_thread;
            const double excess = r.sah[local] > 0 ? r.sah[c] / r.sah[local] - 1.0 : 0.0;
            const double one = r.build_ms[c] / r.build_ms[medium_1t], two = r.build_ms[c + 1] / r.build_ms[medium_2t];
            std::string setting = column_names[c];
            setting.resize(setting.size() - 3); // without " 1T"
            std::printf("| %s | %s | %s | %+.2f%% | %s | %s | %s |\n", display_name(r.scene).c_str(), setting.c_str(),
                        fixed(r.sah[c], 2).c_str(), 100.0 * excess, fixed(one, 3).c_str(), fixed(two, 3).c_str(),
                        excess <= 0.02 && one <= 1.0 && two <= 1.0 ? "yes" : "no");
        }
}

/// Ray casting through every traced tree.
void print_rays(const std::vector<SceneResult>& results, const Options& o) {
    std::printf(
        "\n### Ray casting with our tracer (%dx%d, %d spp, eye + shadow rays, %d threads; time median of %d)\n\n",
        o.width, o.height, o.spp, o.render_threads, o.reps);
    std::printf(
        "| scene | rays | ms agglo | ms binned | ms greedy + pass | ms Embree MED | ms Embree HIGH | nodes/ray "
        "agglo | binned | greedy + pass | Embree MED | Embree HIGH | tri tests/ray agglo | binned | greedy + pass "
        "| Embree MED | Embree HIGH |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const SceneResult& r : results) {
        std::printf("| %s | %s |", display_name(r.scene).c_str(), with_commas(r.rays).c_str());
        for (int t = 0; t < traced_hybrid; ++t) std::printf(" %s |", fixed(r.render_ms[t], 1).c_str());
        for (int t = 0; t < traced_hybrid; ++t) std::printf(" %s |", fixed(r.nodes_per_ray[t], 2).c_str());
        for (int t = 0; t < traced_hybrid; ++t) std::printf(" %s |", fixed(r.tests_per_ray[t], 2).c_str());
        std::printf("\n");
    }
}

/// The SAH leaf collapse of the greedy and the Embree MEDIUM tree.
void print_leaf_collapse(const std::vector<SceneResult>& results) {
    print_head("SAH leaf collapse (render/leaf_collapse.hpp: up to 8 triangles per leaf, traversal 0.5, "
               "intersection 1), apart from the one-triangle-per-leaf tables",
               "| scene | greedy SAH, 1 / leaf | greedy + leaves SAH | Embree MEDIUM SAH, 1 / leaf | MEDIUM + leaves "
               "SAH | leaves / triangles greedy, MEDIUM | ray ms greedy + leaves | MEDIUM + leaves | ratio | "
               "nodes/ray greedy + leaves, MEDIUM + leaves | tri tests/ray | collapse ms greedy, MEDIUM |",
               "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (const SceneResult& r : results) {
        const double n = double(r.triangles);
        std::printf(
            "| %s | %s | %s | %s | %s | %s, %s | %s | %s | %s | %s, %s | %s, %s | %s, %s |\n",
            display_name(r.scene).c_str(), fixed(r.sah[local], 2).c_str(),
            fixed(r.collapsed_sah[collapsed_greedy], 2).c_str(), fixed(r.sah[medium_2t], 2).c_str(),
            fixed(r.collapsed_sah[collapsed_medium], 2).c_str(),
            fixed(double(r.leaf_count[collapsed_greedy]) / n, 3).c_str(),
            fixed(double(r.leaf_count[collapsed_medium]) / n, 3).c_str(),
            fixed(r.render_ms[traced_agglo_leaves], 1).c_str(), fixed(r.render_ms[traced_medium_leaves], 1).c_str(),
            ratio(r.render_ms[traced_agglo_leaves], r.render_ms[traced_medium_leaves]).c_str(),
            fixed(r.nodes_per_ray[traced_agglo_leaves], 2).c_str(),
            fixed(r.nodes_per_ray[traced_medium_leaves], 2).c_str(),
            fixed(r.tests_per_ray[traced_agglo_leaves], 2).c_str(),
            fixed(r.tests_per_ray[traced_medium_leaves], 2).c_str(), fixed(r.collapse_ms[collapsed_greedy], 2).c_str(),
            fixed(r.collapse_ms[collapsed_medium], 2).c_str());
    }
}

/// Greedy + pass against Embree MEDIUM.
void print_pass(const std::vector<SceneResult>& results) {
    std::printf("\n### Greedy + pass (%u rounds of reinsertion, then %u treelet sweeps) against Embree MEDIUM (last "
                "column: SAH cost <= 0.92x and ray time <= 0.95x Embree MEDIUM's)\n\n",
                pass_rounds, treelet_rounds);
    print_columns(
        "| scene | greedy SAH | greedy + pass SAH | Embree MEDIUM SAH | SAH / MEDIUM | ray ms / MEDIUM | "
        "local build + pass 1T / MEDIUM 1T | parallel 2T + pass 2T / MEDIUM 2T | pass ms 1T / 2T | goal met |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|");
    for (const SceneResult& r : results) {
        const auto [sah, ray, goal_met] = against_medium(r, pass_1t, traced_pass);
        std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s |\n", display_name(r.scene).c_str(),
                    fixed(r.sah[local], 2).c_str(), fixed(r.sah[pass_1t], 2).c_str(),
                    fixed(r.sah[medium_2t], 2).c_str(), fixed(sah, 3).c_str(), fixed(ray, 3).c_str(),
                    ratio(r.build_ms[local] + r.build_ms[pass_1t], r.build_ms[medium_1t]).c_str(),
                    ratio(r.build_ms[parallel_2t] + r.build_ms[pass_2t], r.build_ms[medium_2t]).c_str(),
                    fixed(r.build_ms[pass_1t], 1).c_str(), fixed(r.build_ms[pass_2t], 1).c_str(),
                    goal_met ? "yes" : "no");
    }
}

/// Greedy + hybrid top, then + pass, against Embree MEDIUM.
void print_hybrid(const std::vector<SceneResult>& results) {
    std::printf("\n### Greedy + hybrid top (S = %zu, optimize/hybrid_top.hpp), then + pass (%u + %u), against "
                "Embree MEDIUM (the same test in the last column)\n\n",
                hybrid_cluster_size, pass_rounds, treelet_rounds);
    print_columns("| scene | greedy SAH | hybrid SAH | hybrid + pass SAH | hybrid / MEDIUM SAH | hybrid + pass / "
                  "MEDIUM SAH | hybrid ray ms / MEDIUM | hybrid + pass ray ms / MEDIUM | local + hybrid + pass 1T / "
                  "MEDIUM 1T | parallel 2T + hybrid 2T + pass 2T / MEDIUM 2T | hybrid ms 1T / 2T | goal met (hybrid + "
                  "pass) |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|");
    for (const SceneResult& r : results) {
        const auto [sah, ray, goal_met] = against_medium(r, hybrid_pass_1t, traced_hybrid_pass);
        std::printf(
            "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s |\n", display_name(r.scene).c_str(),
            fixed(r.sah[local], 2).c_str(), fixed(r.sah[hybrid_1t], 2).c_str(), fixed(r.sah[hybrid_pass_1t], 2).c_str(),
            ratio(r.sah[hybrid_1t], r.sah[medium_2t]).c_str(), fixed(sah, 3).c_str(),
            ratio(r.render_ms[traced_hybrid], r.render_ms[traced_medium]).c_str(), fixed(ray, 3).c_str(),
            ratio(r.build_ms[local] + r.build_ms[hybrid_1t] + r.build_ms[hybrid_pass_1t], r.build_ms[medium_1t])
                .c_str(),
            ratio(r.build_ms[parallel_2t] + r.build_ms[hybrid_2t] + r.build_ms[hybrid_pass_2t], r.build_ms[medium_2t])
                .c_str(),
            fixed(r.build_ms[hybrid_1t], 1).c_str(), fixed(r.build_ms[hybrid_2t], 1).c_str(), goal_met ? "yes" : "no");
    }
}

/// The presets against Embree MEDIUM: exact (the local column at 1 thread, the parallel one at 2:
/// the same tree), fast and quality (agglo::preset_recipe), each build and passes together.
void print_presets(const std::vector<SceneResult>& results) {
    print_head("The presets against Embree MEDIUM (goals: fast within 2% of the greedy SAH at <= 0.5x MEDIUM's "
               "time; quality <= 0.97x MEDIUM's SAH on meshes, <= 0.86x on levels, at <= 5x its time)",
               "| scene | preset | SAH cost | / greedy | / Embree MEDIUM | build + passes 1T / MEDIUM 1T | 2T / MEDIUM "
               "2T | ray ms | / MEDIUM ray |",
               "|---|---|---:|---:|---:|---:|---:|---:|---:|");
    struct Row {
        const char* name;
        Column one, two;
        Traced traced;
    };
    const std::array<Row, 3> rows{{{"exact (local 1T, parallel 2T)", local, parallel_2t, traced_agglo},
                                   {"fast", fast_1t, fast_2t, traced_fast},
                                   {"quality", quality_1t, quality_2t, traced_quality}}};
    for (const SceneResult& r : results)
        for (const Row& row : rows)
            std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", display_name(r.scene).c_str(), row.name,
                        fixed(r.sah[row.one], 2).c_str(), ratio(r.sah[row.one], r.sah[local]).c_str(),
                        ratio(r.sah[row.one], r.sah[medium_2t]).c_str(),
                        ratio(r.build_ms[row.one], r.build_ms[medium_1t]).c_str(),
                        ratio(r.build_ms[row.two], r.build_ms[medium_2t]).c_str(),
                        fixed(r.render_ms[row.traced], 1).c_str(),
                        ratio(r.render_ms[row.traced], r.render_ms[traced_medium]).c_str());
}

/// Embree HIGH with spatial splits.
void print_spatial(const std::vector<SceneResult>& results) {
    print_head("Embree HIGH with spatial splits (splitPrimitive: agglo::split_bounds clips the triangle; room for "
               "2x references), the strongest divisive reference: its leaves hold pieces of triangles",
               "| scene | references / triangles | SAH cost (over the pieces) | / Embree MEDIUM SAH | greedy + pass / "
               "spatial SAH | hybrid + pass / spatial SAH | ray ms | / MEDIUM ray | greedy + pass / spatial ray | "
               "hybrid + pass / spatial ray | build ms 1T / 2T | / MEDIUM 1T, 2T | same at 1T and 2T |",
               "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|");
    for (const SceneResult& r : results) {
        std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s, %s | %s |\n",
                    display_name(r.scene).c_str(), fixed(double(r.spatial_references) / double(r.triangles), 3).c_str(),
                    fixed(r.spatial_sah, 2).c_str(), ratio(r.spatial_sah, r.sah[medium_2t]).c_str(),
                    ratio(r.sah[pass_1t], r.spatial_sah).c_str(), ratio(r.sah[hybrid_pass_1t], r.spatial_sah).c_str(),
                    fixed(r.render_ms[traced_spatial], 1).c_str(),
                    ratio(r.render_ms[traced_spatial], r.render_ms[traced_medium]).c_str(),
                    ratio(r.render_ms[traced_pass], r.render_ms[traced_spatial]).c_str(),
                    ratio(r.render_ms[traced_hybrid_pass], r.render_ms[traced_spatial]).c_str(),
                    fixed(r.spatial_ms[0], 1).c_str(), fixed(r.spatial_ms[1], 1).c_str(),
                    ratio(r.spatial_ms[0], r.build_ms[medium_1t]).c_str(),
                    ratio(r.spatial_ms[1], r.build_ms[medium_2t]).c_str(), r.spatial_1t_2t_same ? "yes" : "no");
    }
}

/// What was checked, and what Embree did, per scene.
void print_checks(const std::vector<SceneResult>& results, const Options& o) {
    std::printf("\nChecks passed: heap = locally-ordered = parallel tree (identical)%s; parallel, binned SAH, "
                "PLOC, AAC, the pass, the hybrid and the presets bit-identical at 1 and 2 threads; the passes never "
                "raise the SAH cost; every tree valid; every traced BVH gives the same image and "
                "primary hits.\n",
                o.skip_heap ? " (heap skipped)" : "");
    for (const SceneResult& r : results) {
        std::printf(
            "- %s: Embree threads seen (1T/2T builds) low %d/%d, medium %d/%d, high %d/%d; Embree trees same "
            "at 1T and 2T: %s; same in every repetition: %s; HIGH tree = MEDIUM tree: %s; LOW leaves "
            "re-identified by box (Embree's known bug, GitHub embree#240): %zu; image hash %016llx\n",
            display_name(r.scene).c_str(), r.threads_seen[low_1t], r.threads_seen[low_2t], r.threads_seen[medium_1t],
            r.threads_seen[medium_2t], r.threads_seen[high_1t], r.threads_seen[high_2t],
            r.embree_1t_2t_same ? "yes" : "no",
            std::all_of(r.deterministic.begin(), r.deterministic.end(), [](bool b) { return b; }) ? "yes" : "no",
            r.high_equals_medium ? "yes" : "no", r.low_relabelled, static_cast<unsigned long long>(r.image_hash));
    }
}

} // namespace

void print_tables(const std::vector<SceneResult>& results, const Options& o) {
    print_build_time(results, o);
    print_sah(results);
    print_approximate(results);
    print_rays(results, o);
    print_leaf_collapse(results);
    print_pass(results);
    print_hybrid(results);
    print_presets(results);
    print_spatial(results);
    print_checks(results, o);
}

std::string json_line(const SceneResult& r, const Options& o) {
    using nlohmann::ordered_json;
    auto measured = [](double v) { return v < 0 ? ordered_json(nullptr) : ordered_json(v); }; // -1: not run
    ordered_json json;
    json["scene"] = r.scene;
    json["triangles"] = r.triangles;
    json["reps"] = o.reps;
    for (int c = 0; c < column_count; ++c) json["build_ms"][column_keys[c]] = measured(r.build_ms[c]);
    for (int c = 0; c < column_count; ++c) json["sah"][column_keys[c]] = measured(r.sah[c]);
    ordered_json& render = json["render"];
    render["width"] = o.width;
    render["height"] = o.height;
    render["spp"] = o.spp;
    render["threads"] = o.render_threads;
    render["rays"] = r.rays;
    for (int t = 0; t < traced_count; ++t)
        render[traced_keys[t]] = {
            {"ms", r.render_ms[t]}, {"nodes_per_ray", r.nodes_per_ray[t]}, {"tests_per_ray", r.tests_per_ray[t]}};
    for (int k = 0; k < collapsed_count; ++k)
        json["leaf_collapse"][k == collapsed_greedy ? "greedy" : "embree_medium"] = {
            {"sah", r.collapsed_sah[k]}, {"leaves", r.leaf_count[k]}, {"ms", r.collapse_ms[k]}};
    char hash[32];
    std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(r.image_hash));
    json["image_hash"] = hash;
    json["embree_low_relabelled"] = r.low_relabelled;
    json["embree_1t_2t_same"] = r.embree_1t_2t_same;
    json["embree_high_equals_medium"] = r.high_equals_medium;
    json["embree_high_spatial"] = {{"build_ms_1t", r.spatial_ms[0]},
                                   {"build_ms_2t", r.spatial_ms[1]},
                                   {"sah", r.spatial_sah},
                                   {"references", r.spatial_references},
                                   {"same_at_1t_2t", r.spatial_1t_2t_same}};
    return json.dump();
}

} // namespace agglo_bench
