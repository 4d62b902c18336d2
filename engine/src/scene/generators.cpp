#include <agglo/scene/generators.hpp>

#include <agglo/core/error.hpp>
#include <agglo/core/random.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

namespace agglo {

namespace {

/// Uniform in [low, high): one multiply and one add, both IEEE-rounded the same everywhere.
float uniform(SplitMix64& random, float low, float high) { return low + (high - low) * random.uniform_float(); }

/// Uniform in [low, high)^3. Coordinates are drawn in x, y, z order by separate statements:
/// the order of function arguments is unspecified, and would make the stream platform-dependent.
glm::vec3 uniform_vec3(SplitMix64& random, float low, float high) {
    const float x = uniform(random, low, high);
    const float y = uniform(random, low, high);
    const float z = uniform(random, low, high);
    return {x, y, z};
}

/// Appends the two triangles of each cell of the parallelogram origin + s*edge_u + t*edge_v,
/// s, t in [0, 1], cut into cells_u x cells_v cells. Vertices are computed from the integer cell
/// index (not accumulated), so shared edges of neighbouring cells coincide exactly.
void add_grid(std::vector<Triangle>& out, glm::vec3 origin, glm::vec3 edge_u, glm::vec3 edge_v, int cells_u,
              int cells_v) {
    auto vertex = [&](int i, int j) {
        return origin + edge_u * (float(i) / float(cells_u)) + edge_v * (float(j) / float(cells_v));
    };
    for (int j = 0; j < cells_v; ++j)
        for (int i = 0; i < cells_u; ++i) {
            const glm::vec3 p00 = vertex(i, j), p10 = vertex(i + 1, j);
            const glm::vec3 p01 = vertex(i, j + 1), p11 = vertex(i + 1, j + 1);
            out.push_back({p00, p10, p11});
            out.push_back({p00, p11, p01});
        }
}

/// Number of cells of about `cell` length along an edge of length `length` (at least one).
int cells_along(float length, float cell) { return std::max(1, int(std::lround(length / cell))); }

/// Appends the six faces of the box [lower, upper], each tessellated into cells of about `cell`.
void add_box(std::vector<Triangle>& out, glm::vec3 lower, glm::vec3 upper, float cell) {
    const glm::vec3 size = upper - lower;
    const glm::vec3 dx(size.x, 0, 0), dy(0, size.y, 0), dz(0, 0, size.z);
    const int nx = cells_along(size.x, cell), ny = cells_along(size.y, cell), nz = cells_along(size.z, cell);
    add_grid(out, lower, dx, dy, nx, ny);      // z = lower
    add_grid(out, lower + dz, dx, dy, nx, ny); // z = upper
    add_grid(out, lower, dx, dz, nx, nz);      // y = lower
    add_grid(out, lower + dy, dx, dz, nx, nz); // y = upper
    add_grid(out, lower, dy, dz, ny, nz);      // x = lower
    add_grid(out, lower + dx, dy, dz, ny, nz); // x = upper
}

/// Appends a latitude-longitude sphere; the pole rows use one triangle per cell so that no
/// degenerate (zero-area) triangle is emitted. Angles are evaluated in double and rounded once.
void add_sphere(std::vector<Triangle>& out, glm::vec3 centre, float radius, int stacks, int slices) {
    auto vertex = [&](int stack, int slice) {
        const double polar = std::numbers::pi * stack / stacks;
        const double azimuth = 2 * std::numbers::pi * slice / slices;
        const glm::dvec3 unit(std::sin(polar) * std::cos(azimuth), std::cos(polar),
                              std::sin(polar) * std::sin(azimuth));
        return centre + glm::vec3(unit * double(radius));
    };
    for (int stack = 0; stack < stacks; ++stack)
        for (int slice = 0; slice < slices; ++slice) {
            const glm::vec3 p00 = vertex(stack, slice), p01 = vertex(stack, slice + 1);
            const glm::vec3 p10 = vertex(stack + 1, slice), p11 = vertex(stack + 1, slice + 1);
            if (stack != 0) out.push_back({p00, p10, p01});
            if (stack != stacks - 1) out.push_back({p01, p10, p11});
        }
}

/// Appends a straight staircase climbing along +x: `steps` solid blocks, each one step higher.
void add_staircase(std::vector<Triangle>& out, glm::vec3 base, glm::vec3 step_size, int steps, float cell) {
    for (int k = 0; k < steps; ++k) {
        const glm::vec3 lower = base + glm::vec3(step_size.x * float(k), 0, 0);
        const glm::vec3 upper = lower + glm::vec3(step_size.x, step_size.y * float(k + 1), step_size.z);
        add_box(out, lower, upper, cell);
    }
}

/// Smallest s with s^3 >= n, by integer arithmetic only (no platform-dependent cbrt).
std::uint64_t integer_cube_root_ceil(std::uint64_t n) {
    std::uint64_t s = 0;
    while (s * s * s < n) ++s; // at most ~1000 steps for n <= 10^9
    return s;
}

/// "scene 'SPEC': " -- every make_scene error starts by quoting the whole spec.
InputError scene_error(std::string_view spec, const std::string& what) {
    return InputError("scene '" + std::string(spec) + "': " + what);
}

/// Parses `text` as an unsigned decimal integer (digits only, no sign, no spaces).
bool parse_unsigned(std::string_view text, std::uint64_t& value) {
    if (text.empty()) return false;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    return ec == std::errc{} && end == text.data() + text.size();
}

/// Parses the triangle count N of a spec: a positive integer no larger than the generator limit.
std::size_t parse_count(std::string_view spec, std::string_view text) {
    std::uint64_t count = 0;
    if (!parse_unsigned(text, count) || count == 0)
        throw scene_error(spec, "N '" + std::string(text) + "' is not a positive integer");
    if (count > max_scene_triangles)
        throw scene_error(spec, "N " + std::string(text) + " exceeds the limit of " +
                                    std::to_string(max_scene_triangles) + " triangles");
    return static_cast<std::size_t>(count);
}

/// Splits a spec at ':' into at most `max_fields` fields; more is an error naming the excess.
std::vector<std::string_view> split_spec(std::string_view spec, std::size_t max_fields) {
    std::vector<std::string_view> fields;
    std::size_t start = 0;
    for (;;) {
        const std::size_t colon = spec.find(':', start);
        fields.push_back(spec.substr(start, colon == std::string_view::npos ? colon : colon - start));
        if (colon == std::string_view::npos) break;
        if (fields.size() == max_fields)
            throw scene_error(spec, "unexpected extra field '" + std::string(spec.substr(colon + 1)) + "'");
        start = colon + 1;
    }
    return fields;
}

} // namespace

Scene default_scene() {
    // A 8 x 3 x 6 room (y up) tessellated in 0.1 cells (about 36k triangles), furnished with
    // spheres, boxes, a staircase and a scatter of small cubes (about 14k triangles more):
    // large flat areas, dense curved objects and clutter, as in the paper's test scenes.
    constexpr float cell = 0.1f;
    const glm::vec3 room(8.0f, 3.0f, 6.0f);
    Scene scene{"default", {}};
    std::vector<Triangle>& out = scene.triangles;
    out.reserve(52'000);

    const glm::vec3 dx(room.x, 0, 0), dy(0, room.y, 0), dz(0, 0, room.z);
    const int nx = cells_along(room.x, cell), ny = cells_along(room.y, cell), nz = cells_along(room.z, cell);
    add_grid(out, {0, 0, 0}, dx, dz, nx, nz); // floor
    add_grid(out, dy, dx, dz, nx, nz);        // ceiling
    add_grid(out, {0, 0, 0}, dx, dy, nx, ny); // back wall
    add_grid(out, dz, dx, dy, nx, ny);        // front wall
    add_grid(out, {0, 0, 0}, dz, dy, nz, ny); // left wall
    add_grid(out, dx, dz, dy, nz, ny);        // right wall

    add_sphere(out, {2.0f, 0.8f, 2.0f}, 0.8f, 40, 64);
    add_sphere(out, {5.5f, 0.5f, 4.5f}, 0.5f, 32, 48);
    add_sphere(out, {6.8f, 2.3f, 1.2f}, 0.3f, 24, 32);

    add_box(out, {4.0f, 0.0f, 1.0f}, {5.2f, 0.9f, 2.2f}, 0.15f);  // crate
    add_box(out, {0.5f, 0.0f, 4.2f}, {1.7f, 0.75f, 5.4f}, 0.15f); // table top block
    add_box(out, {3.0f, 0.0f, 5.6f}, {4.5f, 2.2f, 5.95f}, 0.15f); // cupboard by the front wall
    add_staircase(out, {5.6f, 0.0f, 0.2f}, {0.25f, 0.2f, 1.0f}, 9, 0.125f);

    SplitMix64 random(0x5eed'0f'ca11ull);
    for (int k = 0; k < 120; ++k) { // small cubes lying on the floor
        const float size = uniform(random, 0.05f, 0.2f);
        const float x = uniform(random, 0.1f, room.x - 0.3f);
        const float z = uniform(random, 0.1f, room.z - 0.3f);
        const glm::vec3 lower(x, 0.0f, z);
        add_box(out, lower, lower + glm::vec3(size), 0.1f);
    }
    return scene;
}

Scene random_triangles(std::size_t count, std::uint64_t seed) {
    // Edges of 0.01 to 0.03 up to 10^4 triangles; beyond that they shrink with the mean spacing
    // n^(-1/3), so that a million triangles overlap about as little as ten thousand do.
    float scale = 1.0f;
    if (count > 10'000) {
        double root = 1.0; // Newton's iteration for cbrt(10^4 / n): IEEE operations only
        const double target = 1e4 / double(count);
        for (int step = 0; step < 60; ++step) root -= (root * root * root - target) / (3 * root * root);
        scale = static_cast<float>(root);
    }
    SplitMix64 random(seed);
    Scene scene{"random:" + std::to_string(count) + ":" + std::to_string(seed), {}};
    scene.triangles.reserve(count);
    auto inside = [](glm::vec3 p) { return glm::clamp(p, glm::vec3(0.0f), glm::vec3(1.0f)); };
    for (std::size_t i = 0; i < count; ++i) {
        const glm::vec3 corner = uniform_vec3(random, 0.0f, 1.0f);
        const float edge = scale * uniform(random, 0.01f, 0.03f);
        const glm::vec3 to_b = uniform_vec3(random, -1.0f, 1.0f) * edge;
        const glm::vec3 to_c = uniform_vec3(random, -1.0f, 1.0f) * edge;
        scene.triangles.push_back({corner, inside(corner + to_b), inside(corner + to_c)});
    }
    return scene;
}

Scene grid_triangles(std::size_t count) {
    // Triangle i sits in cell (x, y, z) of a side^3 grid with spacing 2, its legs of length 1
    // along two axes chosen by the cell's parity: integer coordinates, exact areas, every
    // distance repeated many times over.
    const std::uint64_t side = integer_cube_root_ceil(count);
    Scene scene{"grid:" + std::to_string(count), {}};
    scene.triangles.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const std::uint64_t x = i % side, y = (i / side) % side, z = i / (side * side);
        const glm::vec3 corner(float(2 * x), float(2 * y), float(2 * z));
        glm::vec3 leg_u(1, 0, 0), leg_v(0, 1, 0);
        switch ((x + y + z) % 3) {
        case 1:
            leg_u = {0, 1, 0};
            leg_v = {0, 0, 1};
            break;
        case 2:
            leg_u = {0, 0, 1};
            leg_v = {1, 0, 0};
            break;
        default: break;
        }
        scene.triangles.push_back({corner, corner + leg_u, corner + leg_v});
    }
    return scene;
}

Scene make_scene(std::string_view spec) {
    const std::vector<std::string_view> fields = split_spec(spec, 3);
    const std::string_view kind = fields[0];
    if (kind == "default") {
        if (fields.size() > 1) throw scene_error(spec, "'default' takes no parameters");
        return default_scene();
    }
    if (kind == "random") {
        if (fields.size() < 2) throw scene_error(spec, "missing N (expected random:N[:SEED])");
        const std::size_t count = parse_count(spec, fields[1]);
        std::uint64_t seed = 1;
        if (fields.size() == 3 && !parse_unsigned(fields[2], seed))
            throw scene_error(spec, "SEED '" + std::string(fields[2]) + "' is not an unsigned 64-bit integer");
        return random_triangles(count, seed);
    }
    if (kind == "grid") {
        if (fields.size() < 2) throw scene_error(spec, "missing N (expected grid:N)");
        if (fields.size() > 2)
            throw scene_error(spec, "unexpected extra field '" + std::string(fields[2]) + "' (expected grid:N)");
        return grid_triangles(parse_count(spec, fields[1]));
    }
    throw scene_error(spec, "unknown scene '" + std::string(kind) + "' (expected default, random:N[:SEED] or grid:N)");
}

} // namespace agglo
