// `agglo time`'s writers: the rows as a table for people, as CSV and as JSON.

#include "timing.hpp"

#include "recipe_options.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

namespace agglo::app {

namespace {

std::string csv_field(const std::string& text) {
    if (text.find_first_of(",\"\n") == std::string::npos) return text;
    std::string quoted = "\"";
    for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
}

std::string number(double value, const char* format = "%.9g") {
    char text[64];
    std::snprintf(text, sizeof text, format, value);
    return text;
}

template <class T>
std::string optional_number(const std::optional<T>& value) {
    if (!value) return "";
    if constexpr (std::is_integral_v<T>) return std::to_string(*value);
    else return number(*value);
}

/// A table's column of optional seconds: " " and the value, or "-" where there is none.
std::string seconds_column(const std::optional<double>& seconds) {
    std::string text(1, ' ');
    return text.append(seconds ? number(*seconds, "%10.4f") : std::string("         -"));
}

/// What every BVH row shares of its recipe, where it differs from the defaults ("metric volume,
/// leaf collapse up to 4"); empty where nothing does.
std::string shared_recipe_text(const BvhRecipe& recipe) {
    std::string text;
    auto add = [&](const std::string& part) { text += (text.empty() ? "" : ", ") + part; };
    if (recipe.metric) add("metric " + std::string(name_of(*recipe.metric)));
    if (recipe.hybrid_weight) add("hybrid weights " + std::string(hybrid_weight_name(*recipe.hybrid_weight)));
    if (recipe.hybrid_binned) add("hybrid top binned");
    if (recipe.treelet_leaves) add("treelets of " + std::to_string(*recipe.treelet_leaves) + " leaves");
    if (recipe.leaf_size > 0) add("leaf collapse up to " + std::to_string(recipe.leaf_size));
    return text;
}

} // namespace

std::string timing_table(const TimingResults& results) {
    std::ostringstream out;
    const MachineInfo& m = results.machine;
    out << "machine: " << m.cores << " cores, " << m.cpu;
    if (m.load_before >= 0)
        out << ", load average " << number(m.load_before, "%.2f") << " before the run"
            << (m.busy() ? " (other load present: timings are noisy)" : "");
    const bool passes = std::any_of(results.rows.begin(), results.rows.end(),
                                    [](const TimingRow& r) { return r.pass_median_seconds.has_value(); });
    const bool hybrids = std::any_of(results.rows.begin(), results.rows.end(),
                                     [](const TimingRow& r) { return r.hybrid_median_seconds.has_value(); });
    const bool collapsed = std::any_of(results.rows.begin(), results.rows.end(),
                                       [](const TimingRow& r) { return r.collapsed_cost.has_value(); });
    out << "\nmedian of " << results.repeat << " builds per row; speedup against the same builder at 1 thread;"
        << " excess: cost over the exact greedy tree's (SAH cost; for points the sum of merge heights);"
        << " foreign: share of clusters not in it"
        << (hybrids ? "; hybrid s: median of the hybrid top after the build, not in the build's times" : "")
        << (passes ? "; pass s: median of the optimizing pass (reinsertion, treelets) after the build, not in the "
                     "build's times"
                   : "")
        << (collapsed ? "; leaf cost: SAH cost after the leaf collapse" : "") << "\n";
    if (const std::string shared = shared_recipe_text(results.recipe); !shared.empty())
        out << "every BVH row: " << shared << "\n";
    std::string scene;
    char line[256];
    for (const TimingRow& r : results.rows) {
        if (r.scene != scene) {
            scene = r.scene;
            if (r.cost_kind == CostKind::sah)
                out << "\nscene " << scene << ": " << r.elements << " triangles, greedy SAH cost "
                    << number(r.greedy_cost, "%.6g") << "\n";
            else
                out << "\npoints " << scene << ": " << r.elements << " in " << r.dimension
                    << " dimensions, Ward linkage, greedy height sum " << number(r.greedy_cost, "%.6g") << "\n";
            std::snprintf(line, sizeof line, "  %-22s %7s %10s %10s %10s %8s%s%s %11s%s %9s %9s %9s%s\n", "builder",
                          "threads", "median s", "min s", "max s", "speedup", hybrids ? "   hybrid s" : "",
                          passes ? "     pass s" : "", r.cost_kind == CostKind::sah ? "SAH cost" : "height sum",
                          collapsed ? "   leaf cost" : "", "excess", "foreign", "peak MiB",
                          r.ray_cost ? "  ray cost" : "");
            out << line;
        }
        const std::string speedup = r.speedup ? number(*r.speedup, "%.2fx") : "-";
        const std::string peak = r.peak_bytes ? number(double(*r.peak_bytes) / (1024.0 * 1024.0), "%.1f") : "n/a";
        const std::string rays = r.ray_cost ? "  " + number(*r.ray_cost, "%8.2f") : "";
        const std::string hybrid = hybrids ? seconds_column(r.hybrid_median_seconds) : "";
        const std::string pass = passes ? seconds_column(r.pass_median_seconds) : "";
        const std::string leaf_cost = !collapsed         ? std::string()
                                      : r.collapsed_cost ? number(*r.collapsed_cost, " %11.6g")
                                                         : std::string("           -");
        std::snprintf(line, sizeof line, "  %-22s %7d %10.4f %10.4f %10.4f %8s%s%s %11.6g%s %8.3f%% %8.3f%% %9s%s%s\n",
                      setting_name(r.setting).c_str(), r.threads, r.median_seconds, r.min_seconds, r.max_seconds,
                      speedup.c_str(), hybrid.c_str(), pass.c_str(), r.cost, leaf_cost.c_str(), 100.0 * r.excess,
                      100.0 * r.foreign_share, peak.c_str(), rays.c_str(), r.oversubscribed ? "  oversubscribed" : "");
        out << line;
    }
    return out.str();
}

std::string timing_csv(const TimingResults& results) {
    std::ostringstream out;
    out << "scene,elements,dimension,builder,radius,delta,epsilon,checks,pass_rounds,treelet_rounds,threads,"
           "oversubscribed,repeat,"
           "median_seconds,min_seconds,max_seconds,pass_median_seconds,hybrid_cluster_size,hybrid_median_seconds,"
           "speedup,cost_kind,cost,greedy_cost,excess,"
           "foreign_share,peak_bytes,ray_cost,collapsed_cost,preset,cores,cpu,load_before\n";
    const MachineInfo& m = results.machine;
    for (const TimingRow& r : results.rows) {
        out << csv_field(r.scene) << ',' << r.elements << ',' << r.dimension << ',' << builder_name(r.setting) << ','
            << (r.setting.builder == BuilderKind::ploc ? std::to_string(r.setting.knobs.ploc_radius) : "") << ','
            << (r.setting.builder == BuilderKind::aac ? std::to_string(r.setting.knobs.aac_delta) : "") << ','
            << (r.setting.builder == BuilderKind::aac ? number(r.setting.knobs.aac_epsilon) : "") << ','
            << (r.setting.builder == BuilderKind::flann ? std::to_string(r.setting.knobs.flann_checks) : "") << ','
            << r.setting.pass_rounds << ',' << r.setting.treelet_rounds << ',' << r.threads << ','
            << (r.oversubscribed ? "true" : "false") << ',' << results.repeat << ',' << number(r.median_seconds) << ','
            << number(r.min_seconds) << ',' << number(r.max_seconds) << ',' << optional_number(r.pass_median_seconds)
            << ',' << r.setting.hybrid_size << ',' << optional_number(r.hybrid_median_seconds) << ','
            << optional_number(r.speedup) << ',' << name_of(r.cost_kind) << ',' << number(r.cost) << ','
            << number(r.greedy_cost) << ',' << number(r.excess) << ',' << number(r.foreign_share) << ','
            << optional_number(r.peak_bytes) << ',' << optional_number(r.ray_cost) << ','
            << optional_number(r.collapsed_cost) << ',' << (r.setting.preset ? name_of(*r.setting.preset) : "") << ','
            << m.cores << ',' << csv_field(m.cpu) << ',' << (m.load_before >= 0 ? number(m.load_before) : "") << '\n';
    }
    return out.str();
}

std::string timing_json(const TimingResults& results) {
    nlohmann::ordered_json json;
    const MachineInfo& m = results.machine;
    json["machine"] = {{"cores", m.cores},
                       {"cpu", m.cpu},
                       {"load_before", m.load_before >= 0 ? nlohmann::ordered_json(m.load_before) : nullptr},
                       {"busy", m.busy()}};
    json["repeat"] = results.repeat;
    const BvhRecipe& recipe = results.recipe;
    json["recipe"] = {{"metric", name_of(recipe.box_metric())},
                      {"hybrid_weight", hybrid_weight_name(recipe.hybrid_weight.value_or(HybridTopWeight::unit))},
                      {"hybrid_binned", recipe.hybrid_binned},
                      {"treelet_leaves", recipe.treelet_leaves.value_or(TreeletConfig{}.treelet_leaves)},
                      {"max_leaf_size", recipe.leaf_size}};
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    auto or_null = [](const auto& value) { return value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(); };
    for (const TimingRow& r : results.rows) {
        const bool ploc = r.setting.builder == BuilderKind::ploc, aac = r.setting.builder == BuilderKind::aac;
        nlohmann::ordered_json row = {
            {"scene", r.scene},
            {"elements", r.elements},
            {"dimension", r.dimension},
            {"builder", builder_name(r.setting)},
            {"radius", ploc ? nlohmann::ordered_json(r.setting.knobs.ploc_radius) : nlohmann::ordered_json()},
            {"delta", aac ? nlohmann::ordered_json(r.setting.knobs.aac_delta) : nlohmann::ordered_json()},
            {"epsilon", aac ? nlohmann::ordered_json(r.setting.knobs.aac_epsilon) : nlohmann::ordered_json()},
            {"checks", r.setting.builder == BuilderKind::flann ? nlohmann::ordered_json(r.setting.knobs.flann_checks)
                                                               : nlohmann::ordered_json()},
            {"pass_rounds", r.setting.pass_rounds},
            {"treelet_rounds", r.setting.treelet_rounds},
            {"threads", r.threads},
            {"oversubscribed", r.oversubscribed},
            {"median_seconds", r.median_seconds},
            {"min_seconds", r.min_seconds},
            {"max_seconds", r.max_seconds},
            {"pass_median_seconds", or_null(r.pass_median_seconds)},
            {"hybrid_cluster_size", r.setting.hybrid_size},
            {"hybrid_median_seconds", or_null(r.hybrid_median_seconds)},
            {"speedup", or_null(r.speedup)},
            {"cost_kind", name_of(r.cost_kind)},
            {"cost", r.cost},
            {"greedy_cost", r.greedy_cost},
            {"excess", r.excess},
            {"foreign_share", r.foreign_share},
            {"peak_bytes", or_null(r.peak_bytes)},
            {"ray_cost", or_null(r.ray_cost)},
            {"collapsed_cost", or_null(r.collapsed_cost)},
            {"preset",
             r.setting.preset ? nlohmann::ordered_json(name_of(*r.setting.preset)) : nlohmann::ordered_json()}};
        rows.push_back(std::move(row));
    }
    json["rows"] = std::move(rows);
    return json.dump() + "\n";
}

} // namespace agglo::app
