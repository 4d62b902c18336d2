// A many-light renderer's light tree: the exact greedy tree of the light-cluster metric over
// point lights, and a Lightcuts cut through it for one shading point, checked against the sum
// over every light.
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/light.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>
#include <agglo/lightcuts/light_sets.hpp>
#include <agglo/lightcuts/light_tree.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

namespace {

using Light = agglo::OmniLight<3>;
using Node = agglo::LightTree<Light>::Node;

// The cut needs one scalar per light; Lightcuts refines on luminance, the mean of the channels.
float luminance(const std::array<float, 3>& rgb) { return (rgb[0] + rgb[1] + rgb[2]) / 3; }

// What one unit of intensity at `light` gives the shading point x with normal n: cosine over
// squared distance (no occlusion and a white diffuse surface, to keep the example short).
double response(const glm::vec3& light, const glm::vec3& x, const glm::vec3& n) {
    const glm::dvec3 to = glm::dvec3(light) - glm::dvec3(x);
    const double d2 = glm::dot(to, to);
    return std::max(0.0, glm::dot(to, glm::dvec3(n))) / (d2 * std::sqrt(d2));
}

// An upper bound of that response over a whole cluster: 1 / (closest distance to its box)^2
// with the cosine bounded by 1. Leaves are exact, so they never need refining.
double bound(const Node& node, const glm::vec3& x) {
    if (node.is_leaf()) return 0;
    const glm::dvec3 gap = glm::max(glm::dvec3(node.position.lower) - glm::dvec3(x),
                                    glm::max(glm::dvec3(0), glm::dvec3(x) - glm::dvec3(node.position.upper)));
    return luminance(node.intensity) / glm::dot(gap, gap); // +inf when x is inside the box: refine
}

} // namespace

int main() {
    // 4000 lights in a slab above a floor at y = 0. LightCluster measures positions in units
    // of the scene size, so the scene is about 1 across.
    const agglo::Box slab{{-0.5f, 0.3f, -0.5f}, {0.5f, 0.6f, 0.5f}};
    const std::vector<Light> lights = agglo::random_omni_lights(slab, 4000);
    // Exact greedy clustering: every exact builder gives this same tree for this metric.
    const agglo::ClusterTree clusters = agglo::LocallyOrderedBuilder::build<agglo::LightCluster<Light>>(lights);
    // The annotated tree a renderer cuts: per node the position box, summed intensity and a
    // representative light chosen in proportion to intensity.
    const agglo::LightTree<Light> tree = agglo::make_light_tree<Light>(clusters, lights);

    // Lightcuts (Walter et al. 2005): start at the root, estimate each cluster by its
    // representative scaled to the cluster's intensity, and split the cluster with the largest
    // error bound until every bound is below error_ratio of the total estimate.
    const glm::vec3 x(0.1f, 0.0f, -0.2f), n(0, 1, 0);
    constexpr double error_ratio = 0.02;
    struct CutNode {
        double bound, estimate;
        agglo::NodeIndex node;
    };
    const auto by_bound = [](const CutNode& a, const CutNode& b) { return a.bound < b.bound; };
    auto make = [&](agglo::NodeIndex i) {
        const Node& node = tree.nodes[i];
        const double estimate = luminance(node.intensity) * response(lights[node.representative].position, x, n);
        return CutNode{bound(node, x), estimate, i};
    };
    std::vector<CutNode> cut{make(tree.root())}; // a max-heap by bound
    double total = cut.front().estimate;
    while (cut.front().bound > error_ratio * total) {
        std::pop_heap(cut.begin(), cut.end(), by_bound);
        const Node& parent = tree.nodes[cut.back().node];
        total -= cut.back().estimate;
        cut.pop_back();
        for (const agglo::NodeIndex child : {parent.left, parent.right}) {
            cut.push_back(make(child));
            total += cut.back().estimate;
            std::push_heap(cut.begin(), cut.end(), by_bound);
        }
    }
    total = 0; // summed afresh: the running sum drifts by each subtraction's rounding
    for (const CutNode& c : cut) total += c.estimate;

    // Check 1, a valid cut: every light lies below exactly one cut node.
    std::vector<int> covered(lights.size(), 0);
    double bounds = 0;
    for (const CutNode& c : cut) {
        bounds += c.bound;
        std::vector<agglo::NodeIndex> stack{c.node};
        while (!stack.empty()) {
            const agglo::NodeIndex i = stack.back();
            stack.pop_back();
            if (tree.nodes[i].is_leaf()) ++covered[i]; // leaf i is light i
            else stack.insert(stack.end(), {tree.nodes[i].left, tree.nodes[i].right});
        }
    }
    int failures = int(std::count_if(covered.begin(), covered.end(), [](int c) { return c != 1; }));
    // Check 2: each cluster's estimate and its true sum both lie in [0, bound], so the cut's
    // error is at most the sum of its bounds; Lightcuts' errors mostly cancel well below that.
    double exact = 0;
    for (const Light& light : lights) exact += luminance(light.intensity) * response(light.position, x, n);
    const double error = std::abs(total - exact);
    if (!(error <= bounds)) ++failures;
    std::printf("%zu lights, cut of %zu nodes: estimate %.6g, exact %.6g, relative error %.4f (bound %.4f)\n",
                lights.size(), cut.size(), total, exact, error / exact, bounds / exact);
    // Check 3: the tree is worth having: the cut is far smaller than the light count.
    if (cut.size() > lights.size() / 4) ++failures;
    if (failures) std::fprintf(stderr, "%d failures\n", failures);
    return failures == 0 ? 0 : 1;
}
