#include <agglo/dissimilarity/convex_hull_volume.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <set>
#include <tuple>
#include <utility>

namespace agglo {

namespace {

double orient(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
    return glm::dot(glm::cross(b - a, c - a), d - a);
}

bool lexicographic_less(const glm::dvec3& a, const glm::dvec3& b) {
    return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
}

} // namespace

Hull convex_hull(std::vector<glm::dvec3> points) {
    // Sorting first makes the result independent of the order of the inputs, so
    // d(A, B) == d(B, A) exactly.
    std::sort(points.begin(), points.end(), lexicographic_less);
    points.erase(std::unique(points.begin(), points.end()), points.end());
    const std::size_t n = points.size();
    if (n < 4) return {std::move(points), 0.0};

    std::size_t i2 = 0, i3 = 0;
    for (std::size_t k = 2; k < n && i2 == 0; ++k)
        if (glm::cross(points[1] - points[0], points[k] - points[0]) != glm::dvec3(0)) i2 = k;
    for (std::size_t k = 2; i2 != 0 && k < n && i3 == 0; ++k)
        if (k != i2 && orient(points[0], points[1], points[i2], points[k]) != 0) i3 = k;
    if (i3 == 0) return {std::move(points), 0.0}; // collinear or coplanar

    struct Face {
        std::array<std::size_t, 3> v;
        bool alive;
    };
    std::vector<Face> faces;
    const std::array<std::size_t, 4> tetra{0, 1, i2, i3};
    for (int skip = 0; skip < 4; ++skip) {
        std::array<std::size_t, 3> v{};
        int m = 0;
        for (int k = 0; k < 4; ++k)
            if (k != skip) v[m++] = tetra[k];
        // Outward orientation: the tetrahedron's fourth vertex lies below the face.
        if (orient(points[v[0]], points[v[1]], points[v[2]], points[tetra[skip]]) > 0) std::swap(v[1], v[2]);
        faces.push_back({v, true});
    }
    for (std::size_t p = 0; p < n; ++p) {
        if (p == 0 || p == 1 || p == i2 || p == i3) continue;
        std::set<std::pair<std::size_t, std::size_t>> visible_edges;
        for (Face& f : faces) {
            if (!f.alive || orient(points[f.v[0]], points[f.v[1]], points[f.v[2]], points[p]) <= 0) continue;
            f.alive = false;
            for (int e = 0; e < 3; ++e) visible_edges.insert({f.v[e], f.v[(e + 1) % 3]});
        }
        for (const auto& [u, v] : visible_edges)
            if (!visible_edges.count({v, u})) faces.push_back({{u, v, p}, true});
    }
    Hull hull;
    std::vector<std::uint8_t> used(n, 0);
    for (const Face& f : faces) {
        if (!f.alive) continue;
        hull.volume += orient(points[0], points[f.v[0]], points[f.v[1]], points[f.v[2]]);
        for (std::size_t v : f.v) used[v] = 1;
    }
    // In rounded arithmetic the faces of a flat set can sum to a tiny negative volume (about one
    // in ten sets of coplanar points with non-integer coordinates; fuzz_engine found three);
    // the exact volume is never negative, so the clamp only moves towards it. std::max(0.0, v)
    // is +0.0 for v = -0.0 too (DESIGN.md, "Signed zeros").
    hull.volume = std::max(0.0, hull.volume / 6.0);
    for (std::size_t k = 0; k < n; ++k)
        if (used[k]) hull.vertices.push_back(points[k]);
    return hull;
}

} // namespace agglo
