#include <agglo/optimize/hybrid_top.hpp>

#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/divisive/detail/top_down.hpp>

#include <algorithm>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace agglo {

namespace {

/// Most bins a node may be binned into: far past where more bins stop paying.
constexpr std::size_t max_bins = 1024;

/// The top's build over the kept clusters: item i is the cluster with the i-th smallest element,
/// the leaf i of the top tree.
struct TopState : detail::TopDownNumbering {
    std::vector<Box> boxes;
    std::vector<glm::vec3> centroids;
    std::vector<double> weights;

    explicit TopState(std::size_t clusters)
            : TopDownNumbering(clusters), boxes(clusters), centroids(clusters), weights(clusters) {}
};

struct Bin {
    Box box = empty_box();
    std::size_t count = 0;
    double weight = 0.0;
};

/// BinnedSahBuilder's split with weighted items: the same bins, planes, ties and stable
/// partition, each side's cost its area times its summed weight. A pure function of the range's
/// contents (fixed reduction chunks), whatever ran it.
std::size_t split_binned(TopState& state, std::size_t begin, std::size_t end, std::size_t grain,
                         std::size_t bin_count) {
    const auto& order = state.order;
    const std::size_t halfway = begin + (end - begin) / 2;
    const auto binning = detail::CentroidBins::fit(state.centroids, state.order, begin, end, grain, bin_count);
    if (!binning) return halfway;
    auto bin_of = [&](std::uint32_t item) { return binning->bin_of(state.centroids[item]); };
    const std::vector<Bin> bins = parallel::reduce(
        begin, end, {grain, 0}, std::vector<Bin>(bin_count),
        [&](std::size_t first, std::size_t last, std::vector<Bin>& partial) {
            for (std::size_t i = first; i < last; ++i) {
                Bin& bin = partial[bin_of(order[i])];
                bin.box = box_union(bin.box, state.boxes[order[i]]);
                ++bin.count;
                bin.weight += state.weights[order[i]];
            }
        },
        [](std::vector<Bin>& total, const std::vector<Bin>& partial) {
            for (std::size_t b = 0; b < total.size(); ++b) {
                total[b].box = box_union(total[b].box, partial[b].box);
                total[b].count += partial[b].count;
                total[b].weight += partial[b].weight;
            }
        });

    std::vector<double> right_area(bin_count, 0.0), right_weight(bin_count, 0.0);
    std::vector<std::size_t> right_count(bin_count, 0);
    Box right_box = empty_box();
    std::size_t right_total = 0;
    double right_sum = 0.0;
    for (std::size_t b = bin_count - 1; b > 0; --b) {
        right_box = box_union(right_box, bins[b].box);
        right_total += bins[b].count;
        right_sum += bins[b].weight;
        right_area[b] = right_total ? surface_area(right_box) : 0.0;
        right_count[b] = right_total;
        right_weight[b] = right_sum;
    }
    Box left_box = empty_box();
    std::size_t left_total = 0, best_plane = bin_count;
    double left_sum = 0.0, best_cost = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b + 1 < bin_count; ++b) {
        left_box = box_union(left_box, bins[b].box);
        left_total += bins[b].count;
        left_sum += bins[b].weight;
        if (left_total == 0 || right_count[b + 1] == 0) continue;
        const double cost = surface_area(left_box) * left_sum + right_area[b + 1] * right_weight[b + 1];
        if (cost < best_cost) {
            best_cost = cost;
            best_plane = b;
        }
    }
    if (best_plane == bin_count) return halfway;

    const auto first = state.order.begin() + std::ptrdiff_t(begin);
    const auto middle = std::stable_partition(first, state.order.begin() + std::ptrdiff_t(end),
                                              [&](std::uint32_t item) { return bin_of(item) <= best_plane; });
    return begin + std::size_t(middle - first);
}

/// The full sweep: on each axis the range sorted by centroid (ties by item), every cut between
/// neighbours costed; the cheapest (ties: the lower axis, then the earlier cut) splits it. With
/// a strict total order the parallel sort is one result for every schedule.
std::size_t split_sweep(TopState& state, std::size_t begin, std::size_t end, std::size_t grain) {
    const std::size_t n = end - begin;
    std::vector<std::uint32_t> sorted(n), best_sorted;
    std::vector<double> right_area(n), right_weight(n);
    std::size_t best_cut = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (glm::length_t axis = 0; axis < 3; ++axis) {
        std::copy(state.order.begin() + std::ptrdiff_t(begin), state.order.begin() + std::ptrdiff_t(end),
                  sorted.begin());
        const auto less = [&state, axis](std::uint32_t a, std::uint32_t b) {
            const float ca = state.centroids[a][axis], cb = state.centroids[b][axis];
            return ca < cb || (ca == cb && a < b);
        };
        if (n > grain) parallel::sort(sorted.begin(), sorted.end(), less);
        else std::sort(sorted.begin(), sorted.end(), less);
        Box right_box = empty_box();
        double right_sum = 0.0;
        for (std::size_t i = n; i-- > 1;) {
            right_box = box_union(right_box, state.boxes[sorted[i]]);
            right_sum += state.weights[sorted[i]];
            right_area[i] = surface_area(right_box);
            right_weight[i] = right_sum;
        }
        Box left_box = empty_box();
        double left_sum = 0.0;
        bool better = false;
        for (std::size_t cut = 1; cut < n; ++cut) {
            left_box = box_union(left_box, state.boxes[sorted[cut - 1]]);
            left_sum += state.weights[sorted[cut - 1]];
            const double cost = surface_area(left_box) * left_sum + right_area[cut] * right_weight[cut];
            if (cost < best_cost) {
                best_cost = cost;
                best_cut = cut;
                better = true;
            }
        }
        if (better) std::swap(sorted, best_sorted);
        if (sorted.size() != n) sorted.resize(n);
    }
    if (best_sorted.empty()) return begin + n / 2; // no finite cost (cannot happen for finite boxes)
    std::copy(best_sorted.begin(), best_sorted.end(), state.order.begin() + std::ptrdiff_t(begin));
    return begin + best_cut;
}

/// The input tree measured once, children before parents: each node's box, element count,
/// smallest element and, when `with_terms`, SAH terms (half the internal areas plus the leaves'
/// areas) below it.
struct Measured {
    std::vector<Box> box;
    std::vector<std::uint32_t> size;
    std::vector<NodeIndex> smallest;
    std::vector<double> terms;  ///< empty unless asked for
    double internal_area = 0.0; ///< sum of the internal nodes' surface areas, children first
};

Measured measure(const ClusterTree& tree, std::span<const Box> elements, bool with_terms) {
    const std::size_t nodes = tree.nodes.size();
    Measured m{std::vector<Box>(nodes), std::vector<std::uint32_t>(nodes, 1), std::vector<NodeIndex>(nodes),
               std::vector<double>(with_terms ? nodes : 0, 0.0)};
    for (NodeIndex v = 0; v < elements.size(); ++v) {
        m.box[v] = elements[v];
        m.smallest[v] = v;
        if (with_terms) m.terms[v] = surface_area(elements[v]);
    }
    auto combine = [&](NodeIndex v) {
        const ClusterNode& node = tree.nodes[v];
        m.box[v] = box_union(m.box[node.left], m.box[node.right]);
        m.size[v] = m.size[node.left] + m.size[node.right];
        m.smallest[v] = std::min(m.smallest[node.left], m.smallest[node.right]);
        const double area = surface_area(m.box[v]);
        if (with_terms) m.terms[v] = 0.5 * area + m.terms[node.left] + m.terms[node.right];
        m.internal_area += area;
    };
    // Every builder numbers children before parents: then one sweep in memory order does it.
    bool children_first = true;
    for (std::size_t v = elements.size(); v < nodes && children_first; ++v)
        children_first = tree.nodes[v].left < v && tree.nodes[v].right < v;
    if (children_first) {
        for (auto v = static_cast<NodeIndex>(elements.size()); v < nodes; ++v) combine(v);
        return m;
    }
    std::vector<std::pair<NodeIndex, bool>> stack{{tree.root(), false}};
    while (!stack.empty()) {
        const auto [v, children_done] = stack.back();
        stack.pop_back();
        const ClusterNode& node = tree.nodes[v];
        if (node.is_leaf()) continue;
        if (children_done) {
            combine(v);
            continue;
        }
        stack.push_back({v, true});
        stack.push_back({node.right, false});
        stack.push_back({node.left, false});
    }
    return m;
}

/// The weight of a kept cluster rooted at v in the top's SAH.
double weight_of(const Measured& m, NodeIndex v, HybridTopWeight weight) {
    if (weight == HybridTopWeight::unit) return 1.0;
    if (weight == HybridTopWeight::elements) return double(m.size[v]);
    const double area = surface_area(m.box[v]);
    // A flat box: every area inside is 0 too; cost it as if each node's box were the cluster's.
    return area > 0.0 ? m.terms[v] / area : 1.5 * double(m.size[v]) - 0.5;
}

} // namespace

ClusterTree HybridTopBuilder::build(const ClusterTree& tree, std::span<const Box> elements, const Config& config) {
    if (elements.empty()) throw InputError("hybrid top: no elements");
    check_element_count(elements.size());
    for (std::size_t i = 0; i < elements.size(); ++i) validate_box(elements[i], i);
    if (const Validation v = validate(tree, elements.size(), false); !v)
        throw InputError("hybrid top: not a tree over the " + std::to_string(elements.size()) +
                         " elements: " + v.problem);
    if (config.cluster_size == 0)
        throw InputError("hybrid top: cluster_size 0: a kept cluster holds at least one element");
    if (config.bins == 1 || config.bins > max_bins)
        throw InputError("hybrid top: bins " + std::to_string(config.bins) + " must be 0 (a full sweep) or 2 to " +
                         std::to_string(max_bins));
    const std::size_t n = elements.size(), grain = std::max<std::size_t>(1, config.grain);
    const Measured m = measure(tree, elements, config.weight == HybridTopWeight::subtree_cost);

    // The cut: from the root down, the first node on each path with at most cluster_size elements.
    std::vector<NodeIndex> roots;
    for (std::vector<NodeIndex> pending{tree.root()}; !pending.empty();) {
        const NodeIndex v = pending.back();
        pending.pop_back();
        if (m.size[v] <= config.cluster_size) {
            roots.push_back(v);
        } else {
            pending.push_back(tree.nodes[v].right);
            pending.push_back(tree.nodes[v].left);
        }
    }
    // Items in the order of their smallest elements: the input's numbering and child order do
    // not reach the top.
    std::sort(roots.begin(), roots.end(), [&](NodeIndex a, NodeIndex b) { return m.smallest[a] < m.smallest[b]; });
    const std::size_t k = roots.size();
    TopState state(k);
    parallel::for_chunks(0, k, {grain, 0}, [&](std::size_t first, std::size_t last) {
        for (std::size_t i = first; i < last; ++i) {
            state.boxes[i] = m.box[roots[i]];
            state.centroids[i] = 0.5f * (state.boxes[i].lower + state.boxes[i].upper);
            state.weights[i] = weight_of(m, roots[i], config.weight);
            state.order[i] = static_cast<std::uint32_t>(i);
        }
    });
    if (k > 1) {
        auto split = [&state, &config, grain](std::size_t begin, std::size_t end) {
            return config.bins == 0 ? split_sweep(state, begin, end, grain)
                                    : split_binned(state, begin, end, grain, config.bins);
        };
        detail::build_parallel(state, 0, k, k, grain, split);
    }

    // Reassembly in post-order, left first: top nodes, and below each top leaf its cluster as
    // the input has it. A frame is a top node (K <= id < 2K - 1) or an input node.
    ClusterTree out;
    out.nodes.resize(tree.nodes.size());
    struct Frame {
        NodeIndex node;
        bool top, children_done;
    };
    auto child_frame = [&](NodeIndex top_child) {
        return top_child < k ? Frame{roots[top_child], false, false} : Frame{top_child, true, false};
    };
    std::vector<Frame> stack{k > 1 ? Frame{static_cast<NodeIndex>(2 * k - 2), true, false} : child_frame(0)};
    struct Done {
        NodeIndex id;
        Box box;
    };
    std::vector<Done> done; // the finished subtrees, left below right
    auto next = static_cast<NodeIndex>(n);
    double internal_area = 0.0;
    while (!stack.empty()) {
        const Frame f = stack.back();
        stack.pop_back();
        if (!f.top && tree.nodes[f.node].is_leaf()) {
            done.push_back({f.node, elements[f.node]});
            continue;
        }
        if (!f.children_done) {
            stack.push_back({f.node, f.top, true});
            if (f.top) {
                stack.push_back(child_frame(state.tree.nodes[f.node].right));
                stack.push_back(child_frame(state.tree.nodes[f.node].left));
            } else {
                stack.push_back({tree.nodes[f.node].right, false, false});
                stack.push_back({tree.nodes[f.node].left, false, false});
            }
            continue;
        }
        const Done right = done.back();
        done.pop_back();
        const Done left = done.back();
        const NodeIndex id = next++;
        done.back() = {id, box_union(left.box, right.box)};
        out.nodes[id] = {left.id, right.id, surface_area(done.back().box)};
        internal_area += out.nodes[id].height;
    }
    if (config.stats) {
        HybridTopStats stats;
        stats.clusters = k;
        for (const NodeIndex v : roots) stats.largest = std::max<std::size_t>(stats.largest, m.size[v]);
        stats.cost_before = m.internal_area;
        stats.cost_after = internal_area;
        *config.stats = stats;
    }
    return out;
}

} // namespace agglo
