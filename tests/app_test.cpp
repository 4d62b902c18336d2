// The agglo app's own helpers (agglo_app): what its commands parse before the engine runs.

#include "agglo/camera_argument.hpp"
#include "agglo/cli.hpp"
#include "agglo/light_argument.hpp"
#include "agglo/timing.hpp"
#include "input_error.hpp"
#include "temp_folder.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/random.hpp>
#include <agglo/runtime/bvh_recipe.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene_files/spec.hpp>

#include <doctest/doctest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

TEST_CASE("app: --camera takes seven numbers, and names what is wrong") {
    const agglo::Camera camera = agglo::app::parse_camera("1,2,3,0,0.5,-1,45");
    CHECK(camera.eye == glm::vec3(1, 2, 3));
    CHECK(camera.target == glm::vec3(0, 0.5f, -1));
    CHECK(camera.vertical_fov_degrees == 45.0f);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,2,3,0,0,0"),
                         "camera '1,2,3,0,0,0': expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found 6", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,2,3,0,0,0,60,1"), doctest::Contains("found 8"),
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,2,x,0,0,0,60"),
                         "camera '1,2,x,0,0,0,60': 'x' is not a finite number", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,1,1,1,1,1,60"), doctest::Contains("the same point"),
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,2,3,0,0,0,180"), doctest::Contains("between 0 and 180"),
                         agglo::InputError);
}

TEST_CASE("app: --camera @FILE reads the first line that is not blank or a comment") {
    const agglo::test::TempFolder folder{"agglo_app_test"};
    const std::filesystem::path path = folder.path / "view.camera";
    std::string at_path(1, '@');
    at_path += path.string();
    std::ofstream(path) << "# a camera\n\n 1, 2, 3, 0, 0, 0, 50  # eye, target, fov\n";
    const agglo::Camera camera = agglo::app::camera_argument(at_path);
    CHECK(camera.eye == glm::vec3(1, 2, 3));
    CHECK(camera.vertical_fov_degrees == 50.0f);
    std::ofstream(path) << "# nothing\n1,2,3\n";
    CHECK_THROWS_WITH_AS(
        (void)agglo::app::camera_argument(at_path),
        (path.string() + ":2: camera '1,2,3': expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found 3").c_str(),
        agglo::InputError);
    std::filesystem::remove(path);
    CHECK_THROWS_WITH_AS((void)agglo::app::camera_argument(at_path), doctest::Contains("cannot open"),
                         agglo::InputError);
}

TEST_CASE("app: --area-light takes squares, several in one value or a file, and names what is wrong") {
    const glm::vec3 default_power(7.0f);
    const agglo::AreaLight light = agglo::app::parse_area_light("1,2,3,0,0,-2,0.5", default_power);
    CHECK(light.power == default_power);
    CHECK(glm::distance(light.corner + 0.5f * (light.edge_u + light.edge_v), glm::vec3(1, 2, 3)) < 1e-6f);
    CHECK(glm::distance(glm::normalize(glm::cross(light.edge_u, light.edge_v)), glm::vec3(0, 0, -1)) < 1e-6f);
    CHECK(glm::length(light.edge_u) == doctest::Approx(0.5));
    CHECK(agglo::app::parse_area_light("1,2,3,0,1,0,1,4", default_power).power == glm::vec3(4));
    CHECK(agglo::app::parse_area_light("1,2,3,0,1,0,1,4,5,6", default_power).power == glm::vec3(4, 5, 6));
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_area_light("1,2,3,0,1,0,1,4,5", default_power),
                         "area light '1,2,3,0,1,0,1,4,5': expected 7, 8 or 10 numbers "
                         "cx,cy,cz,nx,ny,nz,side[,power|,r,g,b], found 9",
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_area_light("1,2,3,0,0,0,1", default_power),
                         doctest::Contains("the normal nx,ny,nz is zero"), agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_area_light("1,2,3,0,1,0,-1", default_power),
                         doctest::Contains("the side must be positive"), agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_area_light("1,2,3,0,1,0,1,0", default_power),
                         doctest::Contains("the power must not be negative and not all zero"), agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_area_light("1,2,3,0,1,0,1,nan", default_power),
                         doctest::Contains("'nan' is not a finite number"), agglo::InputError);

    CHECK(agglo::app::area_light_argument("0,1,0,0,-1,0,1;5,1,0,0,-1,0,2,3", default_power).size() == 2);
    CHECK_THROWS_WITH_AS((void)agglo::app::area_light_argument("0,1,0,0,-1,0,1;", default_power),
                         "area light '': '' is not a finite number", agglo::InputError);

    const agglo::test::TempFolder folder{"agglo_app_test"};
    const std::filesystem::path path = folder.path / "rig.lights";
    std::string at_path(1, '@');
    at_path += path.string();
    std::ofstream(path) << "# two lights under a ceiling\n0, 1, 0,  0, -1, 0,  1\n\n5, 1, 0, 0, -1, 0, 2, 1, 2, 3\n";
    const std::vector<agglo::AreaLight> lights = agglo::app::area_light_argument(at_path, default_power);
    REQUIRE(lights.size() == 2);
    CHECK(lights[1].power == glm::vec3(1, 2, 3));
    std::ofstream(path) << "0,1,0,0,-1,0,1\n# bad\n0,1,0,0,-1,0\n";
    CHECK_THROWS_WITH_AS((void)agglo::app::area_light_argument(at_path, default_power),
                         (path.string() + ":3: area light '0,1,0,0,-1,0': expected 7, 8 or 10 numbers "
                                          "cx,cy,cz,nx,ny,nz,side[,power|,r,g,b], found 6")
                             .c_str(),
                         agglo::InputError);
    std::ofstream(path) << "# nothing\n";
    CHECK_THROWS_WITH_AS((void)agglo::app::area_light_argument(at_path, default_power),
                         doctest::Contains(": no area light line"), agglo::InputError);
}

namespace {

/// What `agglo time` runs for `settings` on one scene at 1 and 2 threads, one build per row.
agglo::app::TimingOptions one_build_per_row(const std::string& scene,
                                            std::vector<agglo::app::BuilderSetting> settings) {
    agglo::app::TimingOptions options;
    options.scenes = {scene};
    options.threads = {1, 2};
    options.repeat = 1;
    options.settings = std::move(settings);
    return options;
}

} // namespace

TEST_CASE("app: agglo time --optimize: a pass row after each BVH setting, never above its build") {
    agglo::app::TimingOptions options;
    options.scenes = {"random:900:4", "default"};
    options.threads = {1, 2};
    options.repeat = 2;
    options.settings = agglo::app::timing_settings(
        {agglo::BuilderKind::local, agglo::BuilderKind::binned_sah, agglo::BuilderKind::aac, agglo::BuilderKind::flann},
        false, {2, 8});
    // local, binned and both AAC settings each followed by its 2- and 8-round copies; FLANN only
    // clusters points, so it gets none (and no scene row).
    REQUIRE(options.settings.size() == 4 * 3 + 1);
    const agglo::app::TimingResults results = agglo::app::run_timing(options);
    REQUIRE(results.rows.size() == 2 * 4 * 3 * 2);
    std::size_t pass_rows = 0;
    for (std::size_t i = 0; i < results.rows.size(); ++i) {
        const agglo::app::TimingRow& row = results.rows[i];
        CAPTURE(row.scene);
        CAPTURE(agglo::name_of(row.setting.builder));
        CAPTURE(row.setting.pass_rounds);
        CAPTURE(row.threads);
        if (row.setting.pass_rounds == 0) {
            CHECK_FALSE(row.pass_median_seconds);
            continue;
        }
        ++pass_rows;
        REQUIRE(row.pass_median_seconds);
        CHECK(*row.pass_median_seconds >= 0.0);
        // The rows run setting by setting, each at every thread count: the plain build is one
        // (2 rounds) or two (8 rounds) settings back.
        const std::size_t back = (row.setting.pass_rounds == 2 ? 1 : 2) * options.threads.size();
        REQUIRE(i >= back);
        const agglo::app::TimingRow& plain = results.rows[i - back];
        REQUIRE(plain.setting.pass_rounds == 0);
        CHECK(plain.setting.builder == row.setting.builder);
        CHECK(plain.threads == row.threads);
        CHECK(row.cost <= plain.cost);
        CHECK(row.greedy_cost == plain.greedy_cost);
        if (agglo::is_exact(row.setting.builder)) CHECK(row.excess <= 0.0);
    }
    CHECK(pass_rows == 2 * 4 * 2 * 2);
    const nlohmann::json json = nlohmann::json::parse(agglo::app::timing_json(results));
    for (std::size_t i = 0; i < results.rows.size(); ++i) {
        const nlohmann::json& row = json.at("rows")[i];
        CHECK(row.at("pass_rounds") == results.rows[i].setting.pass_rounds);
        CHECK(row.at("pass_median_seconds").is_null() == (results.rows[i].setting.pass_rounds == 0));
    }
    const std::string table = agglo::app::timing_table(results);
    CHECK(table.find("local + pass 8") != std::string::npos);
    CHECK(table.find("pass s") != std::string::npos);
}

TEST_CASE("app: agglo time --hybrid: rows named as the hybrid top, each pass after it never above it") {
    agglo::app::TimingOptions options = one_build_per_row(
        "random:900:4",
        agglo::app::timing_settings({agglo::BuilderKind::local, agglo::BuilderKind::flann}, false, {2}, {8, 64}));
    // local, its pass, then per size the hybrid and the hybrid with the pass; FLANN alone.
    REQUIRE(options.settings.size() == 2 + 2 * 2 + 1);
    for (const auto& [index, hybrid_size, pass_rounds] :
         {std::tuple{2, 8u, 0u}, std::tuple{3, 8u, 2u}, std::tuple{4, 64u, 0u}, std::tuple{6, 0u, 0u}}) {
        const int row = index;
        CAPTURE(row);
        CHECK(options.settings[std::size_t(index)].hybrid_size == hybrid_size);
        CHECK(options.settings[std::size_t(index)].pass_rounds == pass_rounds);
    }
    const agglo::app::TimingResults results = agglo::app::run_timing(options);
    REQUIRE(results.rows.size() == 6 * 2);
    for (std::size_t i = 0; i < results.rows.size(); ++i) {
        const agglo::app::TimingRow& row = results.rows[i];
        CAPTURE(i);
        CHECK(row.hybrid_median_seconds.has_value() == (row.setting.hybrid_size > 0));
        CHECK(row.greedy_cost == results.rows[0].greedy_cost);
        // A hybrid row with a pass comes one setting (two rows) after the same hybrid without.
        if (row.setting.hybrid_size > 0 && row.setting.pass_rounds > 0) {
            const agglo::app::TimingRow& hybrid = results.rows[i - 2];
            REQUIRE(hybrid.setting.hybrid_size == row.setting.hybrid_size);
            REQUIRE(hybrid.setting.pass_rounds == 0);
            CHECK(row.cost <= hybrid.cost);
        }
    }
    const std::string table = agglo::app::timing_table(results);
    CHECK(table.find("local + hybrid top S=8 ") != std::string::npos);
    CHECK(table.find("local + hybrid top S=64 + pass 2 ") != std::string::npos);
    CHECK(table.find("hybrid s") != std::string::npos);
    const nlohmann::json json = nlohmann::json::parse(agglo::app::timing_json(results));
    for (std::size_t i = 0; i < results.rows.size(); ++i) {
        const nlohmann::json& row = json.at("rows")[i];
        CHECK(row.at("hybrid_cluster_size") == results.rows[i].setting.hybrid_size);
        CHECK(row.at("hybrid_median_seconds").is_null() == (results.rows[i].setting.hybrid_size == 0));
    }
}

TEST_CASE("app: agglo time --treelets: a treelet row after each BVH row, never above it") {
    const agglo::app::TimingOptions options = one_build_per_row(
        "random:900:5",
        agglo::app::timing_settings({agglo::BuilderKind::local, agglo::BuilderKind::flann}, false, {2}, {8}, 3));
    // local, local + treelets, local + pass, local + pass + treelets, the same four over the
    // hybrid top; FLANN alone.
    REQUIRE(options.settings.size() == 8 + 1);
    for (std::size_t s = 0; s < 8; ++s) {
        CAPTURE(s);
        CHECK(options.settings[s].treelet_rounds == (s % 2 == 1 ? 3u : 0u));
        CHECK(options.settings[s].pass_rounds == (s % 4 >= 2 ? 2u : 0u));
        CHECK(options.settings[s].hybrid_size == (s >= 4 ? 8u : 0u));
    }
    CHECK(options.settings[8].treelet_rounds == 0);
    const agglo::app::TimingResults results = agglo::app::run_timing(options);
    REQUIRE(results.rows.size() == 8 * 2);
    for (std::size_t i = 0; i < results.rows.size(); ++i) {
        const agglo::app::TimingRow& row = results.rows[i];
        CAPTURE(i);
        CHECK(row.pass_median_seconds.has_value() == row.setting.has_pass());
        if (row.setting.treelet_rounds == 0) continue;
        // The same setting without treelets is one setting (two rows) back.
        const agglo::app::TimingRow& before = results.rows[i - 2];
        REQUIRE(before.setting.treelet_rounds == 0);
        REQUIRE(before.setting.pass_rounds == row.setting.pass_rounds);
        REQUIRE(before.setting.hybrid_size == row.setting.hybrid_size);
        CHECK(row.cost <= before.cost);
    }
    const std::string table = agglo::app::timing_table(results);
    CHECK(table.find("local + treelets 3 ") != std::string::npos);
    CHECK(table.find("local + hybrid top S=8 + pass 2 + treelets 3 ") != std::string::npos);
    const nlohmann::json json = nlohmann::json::parse(agglo::app::timing_json(results));
    for (std::size_t i = 0; i < results.rows.size(); ++i)
        CHECK(json.at("rows")[i].at("treelet_rounds") == results.rows[i].setting.treelet_rounds);
    const std::string csv = agglo::app::timing_csv(results);
    CHECK(csv.find(",pass_rounds,treelet_rounds,threads,") != std::string::npos);
}

TEST_CASE("app: agglo time with build's recipe: the rows are the trees build_bvh gives, knobs replace defaults") {
    using agglo::BuilderKind;
    agglo::BuilderKnobs knobs;
    knobs.ploc_radius = 3;
    knobs.aac_epsilon = 0.2;
    agglo::app::TimingOptions options = one_build_per_row(
        "random:900:6",
        agglo::app::timing_settings({BuilderKind::local, BuilderKind::ploc, BuilderKind::aac, BuilderKind::binned_sah},
                                    false, {2}, {8}, 1, knobs));
    // Four builders (one AAC setting: delta at its default) times the eight stage combinations.
    REQUIRE(options.settings.size() == 4 * 8);
    CHECK(options.settings[8].knobs.ploc_radius == 3);
    CHECK(options.settings[16].knobs.aac_delta == agglo::ApproximateKnobs{}.aac_delta);
    CHECK(options.settings[16].knobs.aac_epsilon == 0.2);
    options.recipe.metric = agglo::BoxMetric::volume;
    options.recipe.hybrid_weight = agglo::HybridTopWeight::elements;
    options.recipe.treelet_leaves = 4;
    options.recipe.leaf_size = 4;
    // Every exact row is checked against the greedy tree under the same metric (run_timing throws
    // otherwise), so volume reaches both.
    const agglo::app::TimingResults results = agglo::app::run_timing(options);
    REQUIRE(results.rows.size() == 4 * 8 * 2);
    const agglo::Scene scene = agglo::load_scene("random:900:6");
    const std::vector<agglo::Box> boxes = agglo::triangle_boxes(scene.triangles);
    for (std::size_t i = 0; i < results.rows.size(); i += 2) {
        const agglo::app::TimingRow& row = results.rows[i];
        const agglo::app::BuilderSetting& s = row.setting;
        CAPTURE(i);
        agglo::BvhRecipe recipe;
        recipe.builder = s.builder;
        if (!agglo::is_divisive(s.builder)) recipe.metric = agglo::BoxMetric::volume;
        if (s.builder == BuilderKind::ploc) recipe.knobs.ploc_radius = 3;
        if (s.builder == BuilderKind::aac) recipe.knobs.aac_epsilon = 0.2;
        recipe.hybrid_size = s.hybrid_size;
        if (s.hybrid_size > 0) recipe.hybrid_weight = agglo::HybridTopWeight::elements;
        recipe.reinsertion_rounds = s.pass_rounds;
        recipe.treelet_rounds = s.treelet_rounds;
        if (s.treelet_rounds > 0) recipe.treelet_leaves = 4;
        recipe.leaf_size = 4;
        const agglo::BvhResult bvh = agglo::build_bvh(recipe, boxes);
        CHECK(row.cost == bvh.sah_cost);
        REQUIRE(row.collapsed_cost.has_value());
        CHECK(*row.collapsed_cost == bvh.collapse.cost_after);
    }
    const std::string table = agglo::app::timing_table(results);
    CHECK(table.find("every BVH row: metric volume, hybrid weights elements, treelets of 4 leaves, leaf collapse up "
                     "to 4") != std::string::npos);
    const nlohmann::json json = nlohmann::json::parse(agglo::app::timing_json(results));
    CHECK(json.at("recipe").at("metric") == "volume");
    CHECK(json.at("recipe").at("max_leaf_size") == 4);
    CHECK(json.at("rows")[0].at("collapsed_cost") == *results.rows[0].collapsed_cost);
    // A knob of a builder not timed, or with the sweep, is refused by its option.
    CHECK_THROWS_WITH_AS((void)agglo::app::timing_settings({BuilderKind::local}, false, {}, {}, 0, knobs),
                         "option --radius: ploc only, and it is not timed", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::timing_settings({BuilderKind::ploc}, true, {}, {}, 0, knobs),
                         "option --radius: --sweep runs every value of it", agglo::InputError);
}

TEST_CASE("app: --threads lists: sorted, each once, and the bad item named") {
    CHECK(agglo::cli::positive_int_list("--threads", "4,1,2,2", 1024) == std::vector<int>{1, 2, 4});
    CHECK_THROWS_WITH_AS((void)agglo::cli::positive_int_list("--threads", "1,,2", 1024),
                         "option --threads: '1,,2': '' is not an integer from 1 to 1024", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::cli::positive_int_list("--threads", "2,0", 1024),
                         "option --threads: '2,0': '0' is not an integer from 1 to 1024", agglo::InputError);
    CHECK_THROWS_AS((void)agglo::cli::positive_int_list("--threads", "1,2,", 1024), agglo::InputError);
}

TEST_CASE("app: agglo time peer rows: Embree's trees costed as agglo's, where the app has Embree") {
    if (!agglo::app::has_embree_peer()) {
        const std::string message =
            agglo::test::input_error([] { return agglo::app::peer_setting(agglo::app::PeerBuilder::embree_low); });
        CHECK(message == "embree-low: this agglo was built without Embree 3");
        return;
    }
    agglo::app::TimingOptions options;
    options.scenes = {"random:600:9"};
    options.threads = {1, 2};
    options.repeat = 2;
    options.settings = {agglo::app::peer_setting(agglo::app::PeerBuilder::embree_low),
                        agglo::app::peer_setting(agglo::app::PeerBuilder::embree_medium)};
    const agglo::app::TimingResults results = agglo::app::run_timing(options);
    REQUIRE(results.rows.size() == 4);
    agglo::BvhRecipe binned;
    binned.builder = agglo::BuilderKind::binned_sah;
    const std::vector<agglo::Box> boxes = agglo::triangle_boxes(agglo::make_scene("random:600:9").triangles);
    const double greedy = agglo::build_bvh(agglo::BvhRecipe{}, boxes).sah_cost;
    for (const agglo::app::TimingRow& row : results.rows) {
        REQUIRE(row.setting.peer.has_value());
        CHECK(agglo::app::builder_name(row.setting) == agglo::app::setting_name(row.setting));
        CHECK(row.greedy_cost == greedy);
        CHECK(row.cost > 0);
        CHECK(row.excess == doctest::Approx(row.cost / greedy - 1));
        CHECK_FALSE(row.peak_bytes.has_value()); // Embree allocates outside operator new
    }
    // MEDIUM is a binned SAH build: within a few percent of ours, unlike LOW's Morton tree.
    const double ours = agglo::build_bvh(binned, boxes).sah_cost;
    CHECK(results.rows[2].cost == doctest::Approx(ours).epsilon(0.05));
    const nlohmann::json json = nlohmann::json::parse(agglo::app::timing_json(results));
    CHECK(json.at("rows").at(0).at("builder") == "embree-low");
    CHECK(json.at("rows").at(3).at("builder") == "embree-medium");
}

TEST_CASE("app: agglo time preset rows: each preset's whole recipe, named by it") {
    agglo::app::TimingOptions options;
    options.scenes = {"random:500:7"};
    options.threads = {1, 2};
    options.repeat = 1;
    for (std::size_t i = 0; i < agglo::bvh_preset_names.size(); ++i)
        options.settings.push_back(agglo::app::preset_setting(static_cast<agglo::BvhPreset>(i)));
    options.recipe.leaf_size = 4; // shared: the presets take the leaf collapse, nothing else
    const agglo::app::TimingResults results = agglo::app::run_timing(options);
    REQUIRE(results.rows.size() == 2 * agglo::bvh_preset_names.size());
    const std::vector<agglo::Box> boxes = agglo::triangle_boxes(agglo::make_scene("random:500:7").triangles);
    for (const agglo::app::TimingRow& row : results.rows) {
        REQUIRE(row.setting.preset.has_value());
        const agglo::BvhPreset preset = *row.setting.preset;
        CAPTURE(agglo::name_of(preset));
        const agglo::BvhRecipe recipe = agglo::preset_recipe(preset);
        CHECK(row.setting.builder == recipe.builder);
        CHECK(row.setting.pass_rounds == recipe.reinsertion_rounds);
        CHECK(row.setting.treelet_rounds == recipe.treelet_rounds);
        CHECK(row.cost == agglo::build_bvh(recipe, boxes).sah_cost);
        CHECK(row.collapsed_cost.has_value());
        CHECK(agglo::app::setting_name(row.setting)
                  .starts_with("preset " + std::string(agglo::name_of(preset)) + ": " +
                               std::string(agglo::name_of(recipe.builder))));
        if (preset == agglo::BvhPreset::exact) CHECK(row.excess == 0.0);
    }
    const nlohmann::json json = nlohmann::json::parse(agglo::app::timing_json(results));
    CHECK(json.at("rows").at(0).at("preset") == "exact");
    CHECK(json.at("rows").at(5).at("preset") == "quality");
}

TEST_CASE("app: agglo time rows: one per scene, setting and thread count, exact builders at error 0") {
    agglo::app::TimingOptions options;
    const agglo::test::TempFolder folder{"agglo_app_test"};
    const std::string points_file = (folder.path / "points.csv").string();
    {
        std::ofstream out(points_file);
        agglo::SplitMix64 rng(12);
        for (int i = 0; i < 400; ++i) out << rng.uniform() << ',' << rng.uniform() << ',' << rng.uniform() << '\n';
    }
    options.scenes = {"random:700:5", "grid:300", points_file};
    options.threads = {1, 2, 3};
    options.repeat = 2;
    options.settings = agglo::app::timing_settings(agglo::app::default_timing_builders(), true);
    REQUIRE(options.settings.size() ==
            5 + agglo::app::sweep_radii.size() + agglo::app::sweep_aac.size() + agglo::app::sweep_checks.size());
    // Scenes get every setting but FLANN's; the point file the exact builders' and FLANN's.
    std::size_t box_settings = 0, point_settings = 0;
    for (const agglo::app::BuilderSetting& setting : options.settings) {
        box_settings += agglo::builds_boxes(setting.builder);
        point_settings += agglo::clusters_points(setting.builder);
    }
    REQUIRE(point_settings == 3 + agglo::app::sweep_checks.size());
    CHECK(agglo::app::timing_settings({agglo::BuilderKind::aac}, false).size() == agglo::app::aac_settings.size());
    std::size_t progress_calls = 0;
    options.progress = [&](std::size_t done, std::size_t total, const std::string&) {
        ++progress_calls;
        CHECK(done <= total);
    };
    const agglo::app::TimingResults results = agglo::app::run_timing(options);
    const std::size_t expected = (2 * box_settings + point_settings) * 3;
    REQUIRE(results.rows.size() == expected);
    CHECK(progress_calls == expected);
    bool some_approximation_missed = false;
    for (const agglo::app::TimingRow& row : results.rows) {
        CAPTURE(row.scene);
        CAPTURE(agglo::name_of(row.setting.builder));
        CAPTURE(row.threads);
        CHECK(row.min_seconds <= row.median_seconds);
        CHECK(row.median_seconds <= row.max_seconds);
        CHECK(row.oversubscribed == (unsigned(row.threads) > results.machine.cores));
        REQUIRE(row.speedup);
        if (row.threads == 1) CHECK(*row.speedup == 1.0);
        CHECK_FALSE(row.peak_bytes); // the unit tests do not link the allocation hooks
        const bool points = row.scene == points_file;
        CHECK(row.cost_kind == (points ? agglo::app::CostKind::height_sum : agglo::app::CostKind::sah));
        CHECK(row.dimension == 3);
        CHECK(row.elements == (points ? 400u : row.elements));
        CHECK(row.cost > 0.0);
        if (agglo::is_exact(row.setting.builder) ||
            (row.setting.builder == agglo::BuilderKind::flann && row.setting.knobs.flann_checks == 0)) {
            CHECK(row.excess == 0.0);
            CHECK(row.foreign_share == 0.0);
            CHECK(row.cost == row.greedy_cost);
        } else {
            CHECK(row.foreign_share >= 0.0);
            CHECK(row.foreign_share <= 1.0);
            some_approximation_missed |= row.foreign_share > 0.0;
        }
    }
    CHECK(some_approximation_missed); // PLOC at radius 1, AAC, FLANN at 1 check and the divisive trees

    std::istringstream csv(agglo::app::timing_csv(results));
    std::string line;
    std::size_t lines = 0;
    while (std::getline(csv, line)) {
        ++lines;
        // 32 fields: no field here holds a comma (the CPU name would be quoted if it did).
        if (results.machine.cpu.find(',') == std::string::npos) CHECK(std::count(line.begin(), line.end(), ',') == 31);
    }
    CHECK(lines == expected + 1);

    const nlohmann::json json = nlohmann::json::parse(agglo::app::timing_json(results));
    REQUIRE(json.at("rows").size() == expected);
    CHECK(json.at("machine").at("cores") == results.machine.cores);
    CHECK(json.at("repeat") == 2);
    for (std::size_t i = 0; i < expected; ++i) {
        const nlohmann::json& row = json.at("rows")[i];
        CHECK(row.at("builder") == std::string(agglo::name_of(results.rows[i].setting.builder)));
        CHECK(row.at("threads") == results.rows[i].threads);
        CHECK(row.at("peak_bytes").is_null());
        CHECK(row.at("radius").is_null() == (results.rows[i].setting.builder != agglo::BuilderKind::ploc));
        const bool aac = results.rows[i].setting.builder == agglo::BuilderKind::aac;
        CHECK(row.at("delta").is_null() == !aac);
        if (aac) CHECK(row.at("epsilon") == results.rows[i].setting.knobs.aac_epsilon);
        const bool flann = results.rows[i].setting.builder == agglo::BuilderKind::flann;
        CHECK(row.at("checks").is_null() == !flann);
        if (flann) CHECK(row.at("checks") == results.rows[i].setting.knobs.flann_checks);
        CHECK(row.at("cost_kind") == agglo::app::name_of(results.rows[i].cost_kind));
        CHECK(row.at("excess") == results.rows[i].excess);
    }
}
