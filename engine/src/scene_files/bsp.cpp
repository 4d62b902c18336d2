// Quake III Arena levels (IBSP version 46, as OpenArena ships them): the triangles of the
// drawable faces. Format: "Unofficial Quake 3 Map Specs" (Proudfoot, 2000); record layouts
// as in the game's qfiles.h (dheader_t, drawVert_t, dsurface_t). Every number read from the
// file is checked before it is used: the file is untrusted input (and fuzzed).

#include <agglo/scene/scene.hpp>
#include <agglo/scene_files/bsp.hpp>

#include <agglo/core/error.hpp>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace agglo {

namespace {

constexpr std::size_t header_bytes = 8 + 17 * 8; // magic, version, 17 lump directory entries
constexpr std::int32_t bsp_version = 46;
constexpr std::size_t vertex_bytes = 44; // drawVert_t: xyz, st, lightmap st, normal, colour
constexpr std::size_t meshvert_bytes = 4;
constexpr std::size_t face_bytes = 104; // dsurface_t

enum Lump : int { entity_lump = 0, vertex_lump = 10, meshvert_lump = 11, face_lump = 13 };
enum FaceType : std::int32_t { polygon = 1, patch = 2, mesh = 3, billboard = 4 };

/// Little-endian reads at a byte offset the caller has checked to be inside `bytes`.
std::uint32_t read_u32(std::span<const std::uint8_t> bytes, std::size_t at) {
    return std::uint32_t(bytes[at]) | std::uint32_t(bytes[at + 1]) << 8 | std::uint32_t(bytes[at + 2]) << 16 |
           std::uint32_t(bytes[at + 3]) << 24;
}
std::int32_t read_i32(std::span<const std::uint8_t> bytes, std::size_t at) {
    return std::bit_cast<std::int32_t>(read_u32(bytes, at));
}
float read_f32(std::span<const std::uint8_t> bytes, std::size_t at) {
    return std::bit_cast<float>(read_u32(bytes, at));
}

const char* lump_name(int lump) {
    switch (lump) {
    case entity_lump: return "entities";
    case vertex_lump: return "vertexes";
    case meshvert_lump: return "meshverts";
    case face_lump: return "faces";
    default: return "?";
    }
}

/// One lump's records, after its directory entry was checked against the file.
struct LumpView {
    std::span<const std::uint8_t> bytes;
    std::size_t count = 0;
};

/// The fields of one face that the triangles depend on (dsurface_t).
struct Face {
    std::int32_t type, first_vertex, vertex_count, first_meshvert, meshvert_count, patch_width, patch_height;
};

class BspReader {
public:
    BspReader(std::span<const std::uint8_t> bytes, std::string name) : file_(bytes), name_(std::move(name)) {}

    Scene read() {
        check_header();
        vertices_ = lump(vertex_lump, vertex_bytes);
        meshverts_ = lump(meshvert_lump, meshvert_bytes);
        faces_ = lump(face_lump, face_bytes);
        positions_ = read_positions();

        // Count first, so that the allocation is known to be reasonable before it is made.
        std::size_t total = 0;
        const std::size_t limit = std::min(max_scene_triangles, 4 * file_.size());
        for (std::size_t f = 0; f < faces_.count; ++f) {
            total += triangles_of(checked_face(f));
            if (total > limit)
                throw error("lump 13 (faces): faces 0 to " + std::to_string(f) + " already make " +
                            std::to_string(total) + " triangles, more than the limit of " + std::to_string(limit) +
                            (limit < max_scene_triangles ? " (4 per byte of the file)" : ""));
        }
        if (total == 0) throw error("no triangles (no polygon, mesh or patch faces)");
        Scene scene{name_, {}};
        scene.triangles.reserve(total);
        for (std::size_t f = 0; f < faces_.count; ++f) {
            const Face face = checked_face(f);
            if (face.type == polygon || face.type == mesh) add_meshvert_triangles(f, face, scene.triangles);
            else if (face.type == patch) add_patch_triangles(face, scene.triangles);
        }
        scene.viewpoint = player_start(lump(entity_lump, 1).bytes);
        return scene;
    }

private:
    /// The eye of the first player start in the entity text ({ "key" "value" ... } blocks):
    /// its "origin" raised to eye height, z up. None when there is no start or its origin is not
    /// three finite numbers: the viewpoint is a courtesy, the triangles do not depend on it.
    static std::optional<Viewpoint> player_start(std::span<const std::uint8_t> text_bytes) {
        const std::string_view text(reinterpret_cast<const char*>(text_bytes.data()), text_bytes.size());
        constexpr float eye_height = 26; // above the origin, as the game's default view height
        for (std::size_t open = text.find('{'); open != std::string_view::npos; open = text.find('{', open + 1)) {
            const std::size_t close = text.find('}', open);
            if (close == std::string_view::npos) break;
            const std::string_view entity = text.substr(open, close - open);
            const auto value_of = [&](std::string_view quoted) -> std::string_view { // quoted: "\"key\""
                const std::size_t at = entity.find(quoted);
                if (at == std::string_view::npos) return {};
                const std::size_t begin = entity.find('"', at + quoted.size());
                const std::size_t end = begin == std::string_view::npos ? begin : entity.find('"', begin + 1);
                return end == std::string_view::npos ? std::string_view{} : entity.substr(begin + 1, end - begin - 1);
            };
            const std::string_view kind = value_of("\"classname\"");
            if (kind != "info_player_deathmatch" && kind != "info_player_start") continue;
            glm::vec3 origin{};
            std::string_view rest = value_of("\"origin\"");
            for (int k = 0; k < 3; ++k) {
                while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
                const auto [end, failure] = std::from_chars(rest.data(), rest.data() + rest.size(), origin[k]);
                if (failure != std::errc{} || !std::isfinite(origin[k])) return std::nullopt;
                rest.remove_prefix(std::size_t(end - rest.data()));
            }
            return Viewpoint{origin + glm::vec3(0, 0, eye_height), glm::vec3(0, 0, 1)};
        }
        return std::nullopt;
    }

    InputError error(const std::string& what) const { return InputError(name_ + ": " + what); }
    InputError face_error(std::size_t face, const std::string& what) const {
        return error("lump 13 (faces), face " + std::to_string(face) + ": " + what);
    }

    void check_header() const {
        if (file_.size() < header_bytes)
            throw error("truncated: " + std::to_string(file_.size()) + " bytes, a header needs " +
                        std::to_string(header_bytes));
        if (std::memcmp(file_.data(), "IBSP", 4) != 0) throw error("not a Quake III level: magic is not 'IBSP'");
        if (const std::int32_t version = read_i32(file_, 4); version != bsp_version)
            throw error("version " + std::to_string(version) + " is not " + std::to_string(bsp_version) +
                        " (Quake III Arena, OpenArena)");
    }

    /// The records of a lump: offset and length non-negative, inside the file, a whole number
    /// of records.
    LumpView lump(int index, std::size_t record_bytes) const {
        const std::size_t entry = 8 + 8 * std::size_t(index);
        const std::int64_t offset = read_i32(file_, entry), length = read_i32(file_, entry + 4);
        const std::string where = "lump " + std::to_string(index) + " (" + lump_name(index) + "): ";
        if (offset < 0 || length < 0)
            throw error(where + "negative offset " + std::to_string(offset) + " or length " + std::to_string(length));
        if (std::uint64_t(offset) + std::uint64_t(length) > file_.size())
            throw error(where + "offset " + std::to_string(offset) + " + length " + std::to_string(length) +
                        " runs past the end of the file (" + std::to_string(file_.size()) + " bytes)");
        if (std::size_t(length) % record_bytes != 0)
            throw error(where + "length " + std::to_string(length) + " is not a multiple of the record size " +
                        std::to_string(record_bytes));
        return {file_.subspan(std::size_t(offset), std::size_t(length)), std::size_t(length) / record_bytes};
    }

    std::vector<glm::vec3> read_positions() const {
        std::vector<glm::vec3> positions(vertices_.count);
        for (std::size_t v = 0; v < vertices_.count; ++v)
            for (int k = 0; k < 3; ++k) {
                const float value = read_f32(vertices_.bytes, v * vertex_bytes + 4 * std::size_t(k));
                if (!std::isfinite(value))
                    throw error("lump 10 (vertexes), vertex " + std::to_string(v) + ": position." + "xyz"[k] + " is " +
                                (std::isnan(value) ? "NaN" : "infinite"));
                positions[v][k] = value;
            }
        return positions;
    }

    /// Face `f` with its type, vertex range, meshvert range and patch size checked (the meshvert
    /// values themselves are checked as they are used).
    Face checked_face(std::size_t f) const {
        const std::size_t at = f * face_bytes;
        auto field = [&](std::size_t offset) { return read_i32(faces_.bytes, at + offset); };
        const Face face{field(8), field(12), field(16), field(20), field(24), field(96), field(100)};
        if (face.type < polygon || face.type > billboard)
            throw face_error(f, "type " + std::to_string(face.type) +
                                    " is not 1 (polygon), 2 (patch), 3 (mesh) or 4 (billboard)");
        if (face.type == billboard) return face;
        auto check_range = [&](const char* first_name, std::int32_t first, const char* count_name, std::int32_t count,
                               std::size_t available, const char* lump) {
            if (first < 0 || count < 0 || std::uint64_t(first) + std::uint64_t(count) > available)
                throw face_error(f, std::string(first_name) + " " + std::to_string(first) + " + " + count_name + " " +
                                        std::to_string(count) + " is outside lump " + lump + " (" +
                                        std::to_string(available) + " records)");
        };
        check_range("vertex", face.first_vertex, "n_vertexes", face.vertex_count, vertices_.count, "10 (vertexes)");
        if (face.type == patch) {
            const std::int32_t w = face.patch_width, h = face.patch_height;
            if (w < 3 || h < 3 || w % 2 == 0 || h % 2 == 0)
                throw face_error(f, "patch size " + std::to_string(w) + " x " + std::to_string(h) +
                                        " is not odd and at least 3 x 3");
            if (std::int64_t(w) * h != face.vertex_count)
                throw face_error(f, "patch size " + std::to_string(w) + " x " + std::to_string(h) +
                                        " does not match n_vertexes " + std::to_string(face.vertex_count));
        } else {
            check_range("meshvert", face.first_meshvert, "n_meshverts", face.meshvert_count, meshverts_.count,
                        "11 (meshverts)");
            if (face.meshvert_count % 3 != 0)
                throw face_error(f, "n_meshverts " + std::to_string(face.meshvert_count) + " is not a multiple of 3");
        }
        return face;
    }

    static std::size_t triangles_of(const Face& face) {
        if (face.type == polygon || face.type == mesh) return std::size_t(face.meshvert_count) / 3;
        if (face.type == patch)
            return (std::size_t(face.patch_width - 1) / 2) * (std::size_t(face.patch_height - 1) / 2) * 2 *
                   bezier_patch_level * bezier_patch_level;
        return 0;
    }

    /// Meshvert values are offsets from the face's first vertex, and must stay among its vertices.
    void add_meshvert_triangles(std::size_t f, const Face& face, std::vector<Triangle>& out) const {
        glm::vec3 corner[3];
        for (std::int32_t k = 0; k < face.meshvert_count; ++k) {
            const std::size_t m = std::size_t(face.first_meshvert) + std::size_t(k);
            const std::int32_t offset = read_i32(meshverts_.bytes, m * meshvert_bytes);
            if (offset < 0 || offset >= face.vertex_count)
                throw face_error(f, "meshvert " + std::to_string(m) + " (lump 11): offset " + std::to_string(offset) +
                                        " is outside the face's n_vertexes " + std::to_string(face.vertex_count));
            corner[k % 3] = positions_[std::size_t(face.first_vertex) + std::size_t(offset)];
            if (k % 3 == 2) out.push_back({corner[0], corner[1], corner[2]});
        }
    }

    /// The patch's (width-1)/2 x (height-1)/2 biquadratic pieces, each sampled on a
    /// (level+1)^2 grid: B0 = (1-t)^2, B1 = 2t(1-t), B2 = t^2, in double, rounded once. At
    /// t = 0 and t = 1 the weights are exactly (1, 0, 0) and (0, 0, 1), so the corners are the
    /// control points themselves.
    void add_patch_triangles(const Face& face, std::vector<Triangle>& out) const {
        constexpr int level = bezier_patch_level;
        const int width = face.patch_width;
        auto control = [&](int column, int row) {
            return glm::dvec3(positions_[std::size_t(face.first_vertex) + std::size_t(row) * std::size_t(width) +
                                         std::size_t(column)]);
        };
        std::vector<glm::vec3> grid(std::size_t(level + 1) * (level + 1));
        for (int piece_row = 0; piece_row + 2 < face.patch_height; piece_row += 2)
            for (int piece_column = 0; piece_column + 2 < width; piece_column += 2) {
                for (int j = 0; j <= level; ++j) {
                    const double v = double(j) / level;
                    const double bv[3] = {(1 - v) * (1 - v), 2 * v * (1 - v), v * v};
                    for (int i = 0; i <= level; ++i) {
                        const double u = double(i) / level;
                        const double bu[3] = {(1 - u) * (1 - u), 2 * u * (1 - u), u * u};
                        glm::dvec3 point(0.0);
                        for (int r = 0; r < 3; ++r)
                            for (int c = 0; c < 3; ++c)
                                point += control(piece_column + c, piece_row + r) * (bu[c] * bv[r]);
                        grid[std::size_t(j) * (level + 1) + std::size_t(i)] = glm::vec3(point);
                    }
                }
                for (int j = 0; j < level; ++j)
                    for (int i = 0; i < level; ++i) {
                        const glm::vec3& p00 = grid[std::size_t(j) * (level + 1) + std::size_t(i)];
                        const glm::vec3& p10 = grid[std::size_t(j) * (level + 1) + std::size_t(i) + 1];
                        const glm::vec3& p01 = grid[std::size_t(j + 1) * (level + 1) + std::size_t(i)];
                        const glm::vec3& p11 = grid[std::size_t(j + 1) * (level + 1) + std::size_t(i) + 1];
                        out.push_back({p00, p10, p11});
                        out.push_back({p00, p11, p01});
                    }
            }
    }

    std::span<const std::uint8_t> file_;
    std::string name_;
    LumpView vertices_, meshverts_, faces_;
    std::vector<glm::vec3> positions_;
};

} // namespace

Scene load_bsp(std::span<const std::uint8_t> bytes, std::string name) {
    return BspReader(bytes, std::move(name)).read();
}

} // namespace agglo
