// Builder selection at run time (runtime/build.hpp): every builder through build_boxes, the
// names, point clustering in SciPy's linkage format, and the refusals; the BVH recipe
// (runtime/bvh_recipe.hpp): its stages and its checks.

#include "generators.hpp"
#include "input_error.hpp"

#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/random.hpp>
#include <agglo/io/csv_points.hpp>
#include <agglo/optimize/hybrid_top.hpp>
#include <agglo/optimize/reinsertion.hpp>
#include <agglo/optimize/treelet.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/render/sah_cost.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/runtime/bvh_recipe.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

agglo::PointTable read_text(const std::string& text) {
    std::istringstream input(text);
    return agglo::read_csv_points(input, "points.csv");
}

} // namespace

TEST_CASE("runtime build_boxes: every builder gives the same tree") {
    const std::vector<agglo::Box> boxes = agglo::triangle_boxes(agglo::make_scene("random:400:11").triangles);
    for (const agglo::BoxMetric metric : {agglo::BoxMetric::area, agglo::BoxMetric::volume}) {
        agglo::BuildStats stats;
        const agglo::ClusterTree naive = agglo::build_boxes(agglo::BuilderKind::naive, metric, boxes);
        const agglo::ClusterTree heap = agglo::build_boxes(agglo::BuilderKind::heap, metric, boxes);
        const agglo::ClusterTree local = agglo::build_boxes(agglo::BuilderKind::local, metric, boxes, &stats);
        CHECK(agglo::validate(naive, boxes.size()));
        CHECK(agglo::identical(naive, heap));
        CHECK(agglo::identical(naive, local));
        CHECK(stats.merges == boxes.size() - 1);
        CHECK(stats.best_match_queries > 0);
    }
}

TEST_CASE("runtime PLOC: its radius reaches the builder, a window over every cluster gives the greedy tree") {
    const auto boxes = agglo::test::make_boxes(agglo::test::SetKind::random, 600, 97);
    const agglo::ClusterTree greedy = agglo::build_boxes(agglo::BuilderKind::local, agglo::BoxMetric::area, boxes);
    agglo::ApproximateKnobs everything;
    everything.ploc_radius = static_cast<std::uint32_t>(boxes.size() - 1);
    CHECK(agglo::identical(
        agglo::build_boxes(agglo::BuilderKind::ploc, agglo::BoxMetric::area, boxes, nullptr, everything), greedy));
    agglo::ApproximateKnobs narrow;
    narrow.ploc_radius = 1;
    const agglo::ClusterTree approximate =
        agglo::build_boxes(agglo::BuilderKind::ploc, agglo::BoxMetric::area, boxes, nullptr, narrow);
    CHECK(agglo::validate(approximate, boxes.size(), true));
    CHECK(agglo::foreign_cluster_share(approximate, greedy) > 0.0); // radius 1 misses greedy pairs here

    agglo::PointTable points;
    points.dimension = 2;
    points.values = {0, 0, 1, 1, 3, 2};
    CHECK_THROWS_WITH_AS((void)agglo::cluster_points(agglo::BuilderKind::ploc, agglo::Linkage::ward, points),
                         "the ploc builder builds BVHs over boxes: cluster points with naive, heap, local, "
                         "parallel or flann",
                         agglo::InputError);
    CHECK_THROWS_WITH_AS(
        (void)agglo::build_boxes(agglo::BuilderKind::ploc, agglo::BoxMetric::area, boxes, nullptr, {0}),
        "PLOC radius 0: at least 1 neighbour on each side is needed", agglo::InputError);
}

TEST_CASE("runtime AAC: its knobs reach the builder, one subset over everything gives the greedy tree") {
    const auto boxes = agglo::test::make_boxes(agglo::test::SetKind::random, 600, 98);
    const agglo::ClusterTree greedy = agglo::build_boxes(agglo::BuilderKind::local, agglo::BoxMetric::volume, boxes);
    agglo::ApproximateKnobs everything;
    everything.aac_delta = static_cast<std::uint32_t>(boxes.size() + 1);
    CHECK(agglo::identical(
        agglo::build_boxes(agglo::BuilderKind::aac, agglo::BoxMetric::volume, boxes, nullptr, everything), greedy));
    agglo::ApproximateKnobs fast;
    fast.aac_delta = 4;
    fast.aac_epsilon = 0.2;
    agglo::BuildStats fast_stats, default_stats;
    const agglo::ClusterTree approximate =
        agglo::build_boxes(agglo::BuilderKind::aac, agglo::BoxMetric::volume, boxes, &fast_stats, fast);
    CHECK(agglo::validate(approximate, boxes.size(), false));
    CHECK(agglo::foreign_cluster_share(approximate, greedy) > 0.0);
    (void)agglo::build_boxes(agglo::BuilderKind::aac, agglo::BoxMetric::volume, boxes, &default_stats);
    CHECK(fast_stats.distance_evaluations < default_stats.distance_evaluations); // the knobs arrived

    const agglo::PointTable points{2, {0, 0, 1, 1, 3, 2}};
    CHECK_THROWS_WITH_AS((void)agglo::cluster_points(agglo::BuilderKind::aac, agglo::Linkage::ward, points),
                         "the aac builder builds BVHs over boxes: cluster points with naive, heap, local, "
                         "parallel or flann",
                         agglo::InputError);
    agglo::ApproximateKnobs bad;
    bad.aac_epsilon = 0.75;
    CHECK_THROWS_WITH_AS((void)agglo::build_boxes(agglo::BuilderKind::aac, agglo::BoxMetric::area, boxes, nullptr, bad),
                         "AAC epsilon 0.750000: must lie in [0, 0.5]", agglo::InputError);
}

TEST_CASE("runtime names: builder, metric and linkage parse and print back") {
    CHECK(agglo::parse_builder("heap") == agglo::BuilderKind::heap);
    CHECK(agglo::name_of(agglo::parse_builder("local")) == "local");
    CHECK(agglo::parse_box_metric("volume") == agglo::BoxMetric::volume);
    CHECK(agglo::parse_linkage("centroid") == agglo::Linkage::centroid);
    CHECK_THROWS_WITH_AS(
        (void)agglo::parse_builder("fast"),
        "unknown builder 'fast' (expected naive, heap, local or parallel, or an approximate one: flann)",
        agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::parse_bvh_builder("fast"),
                         "unknown builder 'fast' (expected naive, heap, local or parallel, an approximate one: ploc or "
                         "aac, or a divisive baseline: binned-sah or median)",
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::parse_any_builder("fast"),
                         "unknown builder 'fast' (expected naive, heap, local or parallel, an approximate one: ploc, "
                         "aac or flann, or a divisive baseline: binned-sah or median)",
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::parse_bvh_builder("flann"),
                         "the flann builder clusters points only: use it with agglo cluster", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::parse_builder("median"),
                         "the median builder builds BVHs over boxes: cluster points with naive, heap, local, parallel "
                         "or flann",
                         agglo::InputError);
    CHECK(agglo::parse_builder("flann") == agglo::BuilderKind::flann);
    CHECK(agglo::parse_any_builder("median") == agglo::BuilderKind::median);
    CHECK(agglo::is_approximate(agglo::BuilderKind::flann));
    CHECK(agglo::clusters_points(agglo::BuilderKind::flann));
    CHECK_FALSE(agglo::builds_boxes(agglo::BuilderKind::flann));
    CHECK_FALSE(agglo::clusters_points(agglo::BuilderKind::ploc));
    CHECK(agglo::parse_bvh_builder("ploc") == agglo::BuilderKind::ploc);
    CHECK(agglo::name_of(agglo::BuilderKind::ploc) == "ploc");
    CHECK(agglo::parse_bvh_builder("aac") == agglo::BuilderKind::aac);
    CHECK(agglo::name_of(agglo::BuilderKind::aac) == "aac");
    CHECK(agglo::is_exact(agglo::BuilderKind::parallel));
    CHECK_FALSE(agglo::is_exact(agglo::BuilderKind::ploc));
    CHECK_FALSE(agglo::is_exact(agglo::BuilderKind::aac));
    CHECK(agglo::is_approximate(agglo::BuilderKind::aac));
    CHECK_FALSE(agglo::is_approximate(agglo::BuilderKind::median));
    CHECK_FALSE(agglo::is_exact(agglo::BuilderKind::binned_sah));
    CHECK_THROWS_WITH_AS((void)agglo::parse_box_metric("sah"), "unknown metric 'sah' (expected area or volume)",
                         agglo::InputError);
    CHECK(agglo::parse_linkage("single") == agglo::Linkage::single);
    CHECK(agglo::name_of(agglo::parse_linkage("median")) == "median");
    CHECK_THROWS_WITH_AS(
        (void)agglo::parse_linkage("upgma"),
        "unknown linkage 'upgma' (expected ward, centroid, single, complete, average, weighted or median)",
        agglo::InputError);
}

TEST_CASE("runtime cluster_points + scipy_linkage: Ward on 4 points of a line, by hand") {
    // x = 10, 0, 4, 1 (elements 0..3). Ward d = nA nB / (nA + nB) (cA - cB)^2:
    //   {0}+{1} (elements 1, 3): d = 1/2,           height sqrt(2 d) = 1             -> id 4
    //   {4}+{4} (element 2 with cluster 4, centroid 0.5): d = 2/3 * 3.5^2 = 49/6,
    //                                               height sqrt(49/3)                -> id 5
    //   {10}+{0,1,4} (centroid 5/3): d = 3/4 * (25/3)^2 = 625/12, height sqrt(625/6)
    const agglo::PointTable points = read_text("x\n10\n0\n4\n1\n");
    for (const agglo::BuilderKind builder :
         {agglo::BuilderKind::naive, agglo::BuilderKind::heap, agglo::BuilderKind::local}) {
        const agglo::ClusterTree tree = agglo::cluster_points(builder, agglo::Linkage::ward, points);
        const std::vector<agglo::LinkageRow> z = agglo::scipy_linkage(agglo::Linkage::ward, tree);
        REQUIRE(z.size() == 3);
        CHECK(z[0].id1 == 1);
        CHECK(z[0].id2 == 3);
        CHECK(z[0].height == doctest::Approx(1.0).epsilon(1e-15));
        CHECK(z[0].size == 2);
        CHECK(z[1].id1 == 2);
        CHECK(z[1].id2 == 4);
        CHECK(z[1].height == doctest::Approx(std::sqrt(49.0 / 3.0)).epsilon(1e-15));
        CHECK(z[1].size == 3);
        CHECK(z[2].id1 == 0);
        CHECK(z[2].id2 == 5);
        CHECK(z[2].height == doctest::Approx(std::sqrt(625.0 / 6.0)).epsilon(1e-15));
        CHECK(z[2].size == 4);
    }
}

TEST_CASE("runtime cluster_points + scipy_linkage: centroid heights are centroid distances") {
    // Points (0,0), (0,1), (3,0.5): merge 0+1 at distance 1 (centroid (0, 0.5)), then at 3.
    const agglo::PointTable points = read_text("0,0\n0,1\n3,0.5\n");
    for (const agglo::BuilderKind builder : {agglo::BuilderKind::naive, agglo::BuilderKind::heap}) {
        const std::vector<agglo::LinkageRow> z = agglo::scipy_linkage(
            agglo::Linkage::centroid, agglo::cluster_points(builder, agglo::Linkage::centroid, points));
        REQUIRE(z.size() == 2);
        CHECK((z[0].id1 == 0 && z[0].id2 == 1 && z[0].size == 2));
        CHECK(z[0].height == 1.0);
        CHECK((z[1].id1 == 2 && z[1].id2 == 3 && z[1].size == 3));
        CHECK(z[1].height == 3.0);
    }
}

TEST_CASE("runtime cluster_points with flann: its budget arrives, 0 gives the exact tree in every dimension") {
    for (const std::size_t dimension : {1u, 4u, 16u}) {
        CAPTURE(dimension);
        agglo::PointTable points;
        points.dimension = dimension;
        agglo::SplitMix64 rng(40 + dimension);
        for (std::size_t i = 0; i < 700 * dimension; ++i) points.values.push_back(std::floor(rng.uniform() * 8.0));
        const agglo::ClusterTree greedy =
            agglo::cluster_points(agglo::BuilderKind::local, agglo::Linkage::ward, points);
        agglo::ApproximateKnobs exact, one;
        exact.flann_checks = 0;
        one.flann_checks = 1;
        CHECK(agglo::to_linkage(agglo::cluster_points(agglo::BuilderKind::flann, agglo::Linkage::ward, points, nullptr,
                                                      exact)) == agglo::to_linkage(greedy));
        agglo::BuildStats one_stats, default_stats;
        const agglo::ClusterTree rough =
            agglo::cluster_points(agglo::BuilderKind::flann, agglo::Linkage::ward, points, &one_stats, one);
        CHECK(agglo::validate(rough, 700, false));
        (void)agglo::cluster_points(agglo::BuilderKind::flann, agglo::Linkage::ward, points, &default_stats);
        CHECK(one_stats.distance_evaluations < default_stats.distance_evaluations); // the budget arrived
    }
    const agglo::PointTable points = read_text("0,0\n0,1\n3,0.5\n");
    CHECK_THROWS_WITH_AS((void)agglo::cluster_points(agglo::BuilderKind::flann, agglo::Linkage::centroid, points),
                         "centroid linkage is not reducible: use --builder naive or heap", agglo::InputError);
    const std::vector<agglo::Box> boxes(3, agglo::Box{});
    CHECK_THROWS_WITH_AS((void)agglo::build_boxes(agglo::BuilderKind::flann, agglo::BoxMetric::area, boxes),
                         "the flann builder clusters points under ward linkage only", agglo::InputError);
}

TEST_CASE("runtime cluster_points: refusals name the problem") {
    const agglo::PointTable points = read_text("0,0\n0,1\n3,0.5\n");
    CHECK_THROWS_WITH_AS((void)agglo::cluster_points(agglo::BuilderKind::local, agglo::Linkage::centroid, points),
                         "centroid linkage is not reducible: use --builder naive or heap", agglo::InputError);
    agglo::PointTable wide;
    wide.dimension = 17;
    wide.values.assign(34, 0.0);
    CHECK_THROWS_WITH_AS((void)agglo::cluster_points(agglo::BuilderKind::heap, agglo::Linkage::ward, wide),
                         "points have 17 coordinates; 1 to 16 are supported", agglo::InputError);
    agglo::PointTable ragged;
    ragged.dimension = 2;
    ragged.values.assign(3, 0.0);
    CHECK_THROWS_AS((void)agglo::cluster_points(agglo::BuilderKind::heap, agglo::Linkage::ward, ragged),
                    agglo::InputError);

    // The largest dimension runs, and the builders agree there too.
    agglo::PointTable sixteen;
    sixteen.dimension = 16;
    for (int i = 0; i < 16 * 40; ++i) sixteen.values.push_back(double((i * 7919) % 101));
    const agglo::ClusterTree heap = agglo::cluster_points(agglo::BuilderKind::heap, agglo::Linkage::ward, sixteen);
    const agglo::ClusterTree naive = agglo::cluster_points(agglo::BuilderKind::naive, agglo::Linkage::ward, sixteen);
    CHECK(agglo::validate(heap, 40, false));
    CHECK(agglo::identical(heap, naive));
}

TEST_CASE("runtime build_bvh: each recipe gives the tree of its stages called one after another") {
    const auto boxes = agglo::test::make_boxes(agglo::test::SetKind::random, 700, 41);
    agglo::BvhRecipe recipe;
    recipe.builder = agglo::BuilderKind::aac;
    recipe.knobs.aac_delta = 4;
    recipe.knobs.aac_epsilon = 0.2;
    agglo::ApproximateKnobs knobs;
    knobs.aac_delta = 4;
    knobs.aac_epsilon = 0.2;
    const agglo::ClusterTree built =
        agglo::build_boxes(agglo::BuilderKind::aac, agglo::BoxMetric::area, boxes, nullptr, knobs);
    const agglo::BvhResult plain = agglo::build_bvh(recipe, boxes);
    CHECK(agglo::bitwise_equal(plain.tree, built));
    CHECK(plain.sah_cost == agglo::sah_cost(built, boxes));
    CHECK(plain.build.cost_after == plain.sah_cost);

    recipe.hybrid_size = 4;
    recipe.hybrid_weight = agglo::HybridTopWeight::elements;
    recipe.reinsertion_rounds = 3;
    recipe.treelet_rounds = 2;
    recipe.treelet_leaves = 5;
    recipe.leaf_size = 4;
    agglo::BvhRunOptions keep;
    keep.keep_built = true;
    const agglo::BvhResult staged = agglo::build_bvh(recipe, boxes, keep);
    agglo::HybridTopConfig hybrid;
    hybrid.cluster_size = 4;
    hybrid.weight = agglo::HybridTopWeight::elements;
    agglo::ReinsertionConfig reinsertion;
    reinsertion.rounds = 3;
    agglo::TreeletConfig treelets;
    treelets.rounds = 2;
    treelets.treelet_leaves = 5;
    const agglo::ClusterTree by_hand = agglo::TreeletOptimizer::optimize(
        agglo::ReinsertionOptimizer::optimize(agglo::HybridTopBuilder::build(built, boxes, hybrid), boxes, reinsertion),
        boxes, treelets);
    CHECK(agglo::bitwise_equal(staged.built, built));
    CHECK(agglo::bitwise_equal(staged.tree, by_hand));
    CHECK(staged.hybrid.cost_before == plain.sah_cost);
    CHECK(staged.reinsertion.cost_before == staged.hybrid.cost_after);
    CHECK(staged.treelets.cost_before == staged.reinsertion.cost_after);
    CHECK(staged.sah_cost == agglo::sah_cost(by_hand, boxes));
    agglo::LeafCollapseConfig collapse;
    collapse.max_leaf_size = 4;
    CHECK(staged.leaves.leaf_root == agglo::collapse_leaves(by_hand, boxes, collapse).leaf_root);
    CHECK(staged.collapse.cost_after == staged.leaves.cost);

    // The stages alone over the builder's tree give the same tree.
    CHECK(agglo::bitwise_equal(agglo::optimize_bvh(recipe, built, boxes).tree, by_hand));
}

TEST_CASE("runtime validate(BvhRecipe): each refusal names its field") {
    using agglo::test::contains;
    using agglo::test::input_error;
    const auto refusal = [](const agglo::BvhRecipe& recipe, std::size_t elements = 0) {
        return input_error([&] {
            agglo::validate(recipe, elements);
            return 0;
        });
    };
    agglo::BvhRecipe radius;
    radius.knobs.ploc_radius = 4;
    CHECK(refusal(radius) == "ploc_radius is the search radius of builder ploc; the local builder has none");
    agglo::BvhRecipe delta;
    delta.builder = agglo::BuilderKind::aac;
    delta.knobs.aac_delta = 1;
    CHECK(contains(refusal(delta), "aac_delta: 1 is not from 2 to"));
    agglo::BvhRecipe metric;
    metric.builder = agglo::BuilderKind::median;
    metric.metric = agglo::BoxMetric::volume;
    CHECK(contains(refusal(metric), "metric applies to the agglomerative builders; the median builder"));
    agglo::BvhRecipe leaves;
    leaves.treelet_leaves = 5;
    CHECK(refusal(leaves) == "treelet_leaves applies to treelet_rounds, which is not given");
    agglo::BvhRecipe share;
    share.reinsertion_share = 0.5;
    CHECK(refusal(share) == "reinsertion_share applies to reinsertion_rounds, which is not given");
    for (const double bad : {0.0, -0.25, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
        share.reinsertion_rounds = 1;
        share.reinsertion_share = bad;
        CHECK(contains(refusal(share), "reinsertion_share: "));
        CHECK(contains(refusal(share), " is not above 0 and at most 1"));
    }
    agglo::BvhRecipe binned;
    binned.hybrid_binned = true;
    CHECK(refusal(binned) == "hybrid_binned applies to hybrid_size, which is not given");
    agglo::BvhRecipe naive;
    naive.builder = agglo::BuilderKind::naive;
    CHECK_NOTHROW(agglo::validate(naive, agglo::naive_element_limit));
    CHECK(contains(refusal(naive, agglo::naive_element_limit + 1), "refuses more than 5000 elements, got 5001"));
    agglo::BvhRecipe points;
    points.builder = agglo::BuilderKind::flann;
    CHECK(contains(refusal(points), "the flann builder clusters points only"));
    agglo::BvhRecipe good;
    good.builder = agglo::BuilderKind::ploc;
    good.knobs.ploc_radius = 8;
    good.hybrid_size = 1;
    good.reinsertion_rounds = 8;
    good.treelet_rounds = 3;
    CHECK_NOTHROW(agglo::validate(good, 100));
}

TEST_CASE("runtime build_bvh: a reinsertion share gives the optimizer's tree with that share") {
    const std::vector<agglo::Box> boxes = agglo::test::make_boxes(agglo::test::SetKind::random, 600, 23);
    agglo::BvhRecipe recipe;
    recipe.builder = agglo::BuilderKind::binned_sah;
    recipe.reinsertion_rounds = 3;
    recipe.reinsertion_share = 0.1;
    const agglo::ClusterTree built = agglo::build_boxes(agglo::BuilderKind::binned_sah, agglo::BoxMetric::area, boxes);
    agglo::ReinsertionConfig config;
    config.rounds = 3;
    config.candidate_share = 0.1;
    const agglo::BvhResult shared = agglo::build_bvh(recipe, boxes);
    CHECK(agglo::bitwise_equal(shared.tree, agglo::ReinsertionOptimizer::optimize(built, boxes, config)));
    recipe.reinsertion_share.reset();
    const agglo::BvhResult whole = agglo::build_bvh(recipe, boxes);
    config.candidate_share = 1.0;
    CHECK(agglo::bitwise_equal(whole.tree, agglo::ReinsertionOptimizer::optimize(built, boxes, config)));
    CHECK(shared.reinsertion.cost_after <= shared.reinsertion.cost_before);
    CHECK(shared.reinsertion_stats.searches < whole.reinsertion_stats.searches);
}

TEST_CASE("runtime preset_recipe: every preset is a valid recipe named as it parses") {
    using agglo::test::contains;
    using agglo::test::input_error;
    const std::vector<agglo::Box> boxes = agglo::test::make_boxes(agglo::test::SetKind::random, 800, 29);
    const agglo::BvhResult greedy = agglo::build_bvh(agglo::BvhRecipe{}, boxes);
    for (std::size_t i = 0; i < agglo::bvh_preset_names.size(); ++i) {
        const auto preset = static_cast<agglo::BvhPreset>(i);
        CAPTURE(agglo::name_of(preset));
        CHECK(agglo::parse_bvh_preset(agglo::name_of(preset)) == preset);
        const agglo::BvhRecipe recipe = agglo::preset_recipe(preset);
        CHECK_NOTHROW(agglo::validate(recipe, boxes.size()));
        CHECK(recipe.leaf_size == 0);
        const agglo::BvhResult built = agglo::build_bvh(recipe, boxes);
        CHECK(agglo::validate(built.tree, boxes.size(), false));
        CHECK(built.sah_cost > 0);
    }
    // exact is the default recipe: the greedy tree itself.
    const agglo::BvhRecipe exact = agglo::preset_recipe(agglo::BvhPreset::exact);
    CHECK(exact.builder == agglo::BvhRecipe{}.builder);
    CHECK_FALSE(exact.has_stages());
    CHECK(agglo::bitwise_equal(agglo::build_bvh(exact, boxes).tree, greedy.tree));
    // fast builds without passes; quality runs stages after its build.
    CHECK_FALSE(agglo::preset_recipe(agglo::BvhPreset::fast).has_stages());
    CHECK(agglo::preset_recipe(agglo::BvhPreset::quality).has_stages());
    const std::string unknown = input_error([] { return agglo::parse_bvh_preset("best"); });
    CHECK(unknown == "unknown preset 'best' (expected exact, fast or quality)");
}
