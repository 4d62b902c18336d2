// Scene files: every assimp format on a small mesh written here, a synthetic Quake III level
// (polygon, mesh and Bezier patch faces) alone and inside a .pk3 made with libzip, the SCENE
// spec, subdivision, and the InputError of each kind of bad input.

#include "input_error.hpp"
#include "temp_folder.hpp"

#include <agglo/core/error.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene/subdivide.hpp>
#include <agglo/scene_files/bsp.hpp>
#include <agglo/scene_files/pk3.hpp>
#include <agglo/scene_files/scene_file.hpp>
#include <agglo/scene_files/spec.hpp>

#include <doctest/doctest.h>
#include <glm/geometric.hpp>
#include <zip.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace {

namespace fs = std::filesystem;

using agglo::test::TempFolder;

using Vertex = std::tuple<float, float, float>;

std::set<Vertex> vertex_set(const agglo::Scene& scene) {
    std::set<Vertex> vertices;
    for (const agglo::Triangle& t : scene.triangles)
        for (const glm::vec3& v : {t.a, t.b, t.c}) vertices.insert({v.x, v.y, v.z});
    return vertices;
}

using agglo::test::check_errors;
using agglo::test::contains;
using agglo::test::input_error;

// ---- a Quake III level writer (IBSP 46: header, lumps 10 vertexes, 11 meshverts, 13 faces) ----

struct BspFace {
    std::int32_t type, first_vertex, vertex_count, first_meshvert, meshvert_count, width = 0, height = 0;
};

struct BspLevel {
    std::vector<glm::vec3> vertices;
    std::vector<std::int32_t> meshverts;
    std::vector<BspFace> faces;
    std::string entities; ///< lump 0, after the faces

    static constexpr std::size_t header = 144;
    std::size_t vertex_offset() const { return header; }
    std::size_t meshvert_offset() const { return header + 44 * vertices.size(); }
    std::size_t face_offset() const { return meshvert_offset() + 4 * meshverts.size(); }
    /// Byte offset of field `byte` of face `f` in bytes().
    std::size_t face_field(std::size_t f, std::size_t byte) const { return face_offset() + 104 * f + byte; }

    std::vector<std::uint8_t> bytes() const {
        const std::size_t entity_offset = face_offset() + 104 * faces.size();
        std::vector<std::uint8_t> out(entity_offset + entities.size(), 0);
        std::memcpy(out.data() + entity_offset, entities.data(), entities.size());
        std::memcpy(out.data(), "IBSP", 4);
        put(out, 4, 46);
        for (int lump = 0; lump < 17; ++lump) put(out, 8 + 8 * std::size_t(lump), std::int32_t(header)); // empty lumps
        auto directory = [&](int lump, std::size_t offset, std::size_t length) {
            put(out, 8 + 8 * std::size_t(lump), std::int32_t(offset));
            put(out, 12 + 8 * std::size_t(lump), std::int32_t(length));
        };
        directory(10, vertex_offset(), 44 * vertices.size());
        directory(11, meshvert_offset(), 4 * meshverts.size());
        directory(13, face_offset(), 104 * faces.size());
        directory(0, entity_offset, entities.size());
        for (std::size_t v = 0; v < vertices.size(); ++v)
            for (int k = 0; k < 3; ++k)
                put(out, vertex_offset() + 44 * v + 4 * std::size_t(k), std::bit_cast<std::int32_t>(vertices[v][k]));
        for (std::size_t m = 0; m < meshverts.size(); ++m) put(out, meshvert_offset() + 4 * m, meshverts[m]);
        for (std::size_t f = 0; f < faces.size(); ++f) {
            const BspFace& face = faces[f];
            const std::array<std::pair<std::size_t, std::int32_t>, 7> fields{{{8, face.type},
                                                                              {12, face.first_vertex},
                                                                              {16, face.vertex_count},
                                                                              {20, face.first_meshvert},
                                                                              {24, face.meshvert_count},
                                                                              {96, face.width},
                                                                              {100, face.height}}};
            for (const auto& [at, value] : fields) put(out, face_field(f, at), value);
        }
        return out;
    }

    static void put(std::vector<std::uint8_t>& out, std::size_t at, std::int32_t value) {
        const auto bits = std::bit_cast<std::uint32_t>(value);
        for (int k = 0; k < 4; ++k) out[at + std::size_t(k)] = std::uint8_t(bits >> (8 * k));
    }
};

/// Height of the test patch over its control grid (column c, row r at x = c, y = r): only the
/// centre control point is raised, to 4, so the surface is z = 4 B1(u) B1(v), B1(t) = 2t(1-t),
/// with x = 2u and y = 2v.
float patch_height(float x, float y) {
    const double u = x / 2.0, v = y / 2.0;
    return float(4 * (2 * u * (1 - u)) * (2 * v * (1 - v)));
}

/// A quad polygon (2 triangles), a one-triangle mesh, a 3x3 patch (128), a billboard (none).
BspLevel sample_level() {
    BspLevel level;
    level.vertices = {{10, 0, 0}, {11, 0, 0}, {11, 1, 0}, {10, 1, 0}, // polygon
                      {20, 0, 5}, {21, 0, 5}, {20, 1, 5}};            // mesh
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) level.vertices.push_back({float(c), float(r), c == 1 && r == 1 ? 4.0f : 0.0f});
    level.vertices.push_back({99, 99, 99}); // the billboard's
    level.meshverts = {0, 1, 2, 0, 2, 3, 0, 1, 2};
    level.faces = {{1, 0, 4, 0, 6}, {3, 4, 3, 6, 3}, {2, 7, 9, 0, 0, 3, 3}, {4, 16, 1, 0, 0}};
    return level;
}

constexpr std::size_t sample_level_triangles = 2 + 1 + 2 * agglo::bezier_patch_level * agglo::bezier_patch_level;

/// A zip archive (as a .pk3) with the given entries, written with libzip.
void write_zip(const fs::path& path, const std::vector<std::pair<std::string, std::vector<std::uint8_t>>>& entries) {
    int code = 0;
    zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
    REQUIRE(archive != nullptr);
    for (const auto& [name, data] : entries) {
        zip_source_t* source = zip_source_buffer(archive, data.data(), data.size(), 0);
        REQUIRE(source != nullptr);
        REQUIRE(zip_file_add(archive, name.c_str(), source, ZIP_FL_OVERWRITE) >= 0);
    }
    REQUIRE(zip_close(archive) == 0); // the buffers are read here, while `entries` is alive
}

std::string base64(const std::vector<std::uint8_t>& data) {
    constexpr const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < data.size(); i += 3) {
        const std::uint32_t n = std::uint32_t(data[i]) << 16 |
                                (i + 1 < data.size() ? std::uint32_t(data[i + 1]) << 8 : 0) |
                                (i + 2 < data.size() ? std::uint32_t(data[i + 2]) : 0);
        out += alphabet[n >> 18 & 63];
        out += alphabet[n >> 12 & 63];
        out += i + 1 < data.size() ? alphabet[n >> 6 & 63] : '=';
        out += i + 2 < data.size() ? alphabet[n & 63] : '=';
    }
    return out;
}

/// glTF 2.0 of one triangle (0,0,0) (1,0,0) (0,2,0) under a node translated by (10, 0, 0);
/// `uri` names its 36-byte position buffer, absent for a .glb's BIN chunk.
std::string gltf_json(const std::string& uri) {
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
           R"("nodes":[{"mesh":0,"translation":[10,0,0]}],)"
           R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
           R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,2,0]}],)"
           R"("bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36)" +
           (uri.empty() ? std::string() : R"(,"uri":")" + uri + "\"") + "}]}";
}

std::vector<std::uint8_t> triangle_buffer() {
    const std::array<float, 9> positions{0, 0, 0, 1, 0, 0, 0, 2, 0};
    std::vector<std::uint8_t> bytes(sizeof positions);
    std::memcpy(bytes.data(), positions.data(), bytes.size());
    return bytes;
}

std::vector<std::uint8_t> glb_file() {
    std::string json = gltf_json("");
    while (json.size() % 4 != 0) json += ' ';
    const std::vector<std::uint8_t> bin = triangle_buffer(); // 36 bytes: already aligned
    std::vector<std::uint8_t> out;
    auto u32 = [&](std::uint32_t value) {
        for (int k = 0; k < 4; ++k) out.push_back(std::uint8_t(value >> (8 * k)));
    };
    u32(0x46546C67); // "glTF"
    u32(2);
    u32(std::uint32_t(12 + 8 + json.size() + 8 + bin.size()));
    u32(std::uint32_t(json.size()));
    u32(0x4E4F534A); // "JSON"
    out.insert(out.end(), json.begin(), json.end());
    u32(std::uint32_t(bin.size()));
    u32(0x004E4942); // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
}

const std::set<Vertex> tetrahedron{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

} // namespace

TEST_CASE("scene files: OBJ, PLY, OFF, STL, glTF and GLB load with their triangles and coordinates") {
    const TempFolder folder{"agglo_scene_file_test"};
    const std::string tetra_faces = "0 1 2\n0 1 3\n0 2 3\n1 2 3\n";

    const agglo::Scene off =
        agglo::load_scene_file(folder.write("tetra.off", "OFF\n# a comment\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 " +
                                                             std::string("0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n")));
    CHECK(off.triangles.size() == 4);
    CHECK(vertex_set(off) == tetrahedron);
    CHECK(off.name == (folder.path / "tetra.off").string());

    // A quad and a triangle: the quad is split in two.
    const agglo::Scene obj = agglo::load_scene_file(
        folder.write("quad.OBJ", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3 4\nf 1 2 5\nl 1 3\n"));
    CHECK(obj.triangles.size() == 3);
    CHECK(vertex_set(obj) == std::set<Vertex>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}});

    const agglo::Scene ply = agglo::load_scene_file(folder.write(
        "tetra.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                     "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
                     "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n"));
    CHECK(ply.triangles.size() == 4);
    CHECK(vertex_set(ply) == tetrahedron);

    const agglo::Scene stl = agglo::load_scene_file(folder.write(
        "two.stl", "solid two\n"
                   "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
                   "facet normal 0 1 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 1 0 0\nendloop\nendfacet\n"
                   "endsolid two\n"));
    CHECK(stl.triangles.size() == 2);
    CHECK(vertex_set(stl) == tetrahedron);

    // glTF: the node's translation is applied; the buffer is an embedded data: URI.
    const std::set<Vertex> moved{{10, 0, 0}, {11, 0, 0}, {10, 2, 0}};
    const agglo::Scene gltf = agglo::load_scene_file(
        folder.write("one.gltf", gltf_json("data:application/octet-stream;base64," + base64(triangle_buffer()))));
    CHECK(gltf.triangles.size() == 1);
    CHECK(vertex_set(gltf) == moved);
    // ... and an external .bin next to it.
    folder.write("one.bin", triangle_buffer());
    CHECK(vertex_set(agglo::load_scene_file(folder.write("external.gltf", gltf_json("one.bin")))) == moved);

    const agglo::Scene glb = agglo::load_scene_file(folder.write("one.glb", glb_file()));
    CHECK(glb.triangles.size() == 1);
    CHECK(vertex_set(glb) == moved);
    const std::vector<std::uint8_t> glb_bytes = glb_file();
    CHECK(vertex_set(agglo::load_mesh_bytes(glb_bytes, "glb", "memory.glb")) == moved);
    // A chunk length past the end (assimp would allocate what it says: found by fuzzing).
    std::vector<std::uint8_t> lying = glb_bytes;
    lying[12 + 3] = 0x7f;
    CHECK(contains(input_error([&] { return agglo::load_mesh_bytes(lying, "glb", "lying.glb"); }),
                   "lying.glb: binary glTF chunk 0: length 21"));
    lying.pop_back();
    CHECK(input_error([&] { return agglo::load_mesh_bytes(lying, "glb", "short.glb"); }) ==
          "short.glb: binary glTF header says " + std::to_string(glb_bytes.size()) + " bytes, the file has " +
              std::to_string(lying.size()));

    // load_scene takes the same paths.
    CHECK(agglo::load_scene((folder.path / "tetra.off").string()).triangles.size() == 4);
}

TEST_CASE("scene files: bad mesh files are InputErrors naming the file and the problem") {
    const TempFolder folder{"agglo_scene_file_test"};
    const fs::path nan_off = folder.write("nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
    CHECK(contains(input_error([&] { return agglo::load_scene_file(nan_off); }), "nan.off:4: "));
    CHECK(contains(input_error([&] { return agglo::load_scene_file(nan_off); }), "vertex 1: y is NaN"));
    const fs::path inf_obj = folder.write("inf.obj", "v 0 0 0\nv 1 0 inf\nv 0 1 0\nf 1 2 3\n");
    CHECK(contains(input_error([&] { return agglo::load_scene_file(inf_obj); }), "vertex 1: z is infinite"));

    const fs::path missing = folder.path / "no-such.off";
    CHECK(input_error([&] { return agglo::load_scene_file(missing); }) ==
          missing.string() + ": cannot open: No such file or directory");
    const fs::path directory = folder.path / "a-folder.obj";
    fs::create_directories(directory);
    CHECK(input_error([&] { return agglo::load_scene_file(directory); }) ==
          directory.string() + ": cannot read: is a directory");
    CHECK(contains(input_error([&] { return agglo::load_scene_file(folder.path / "mesh.xyz"); }),
                   "mesh.xyz: unknown scene file extension '.xyz' (expected .obj, .ply"));
    CHECK(
        contains(input_error([&] { return agglo::load_scene_file(folder.write("points.obj", "v 0 0 0\nv 1 0 0\n")); }),
                 "points.obj: "));
    const fs::path junk_ply = folder.write("junk.ply", "this is not a ply file");
    CHECK(input_error([&] { return agglo::load_scene_file(junk_ply); }) ==
          junk_ply.string() + ": not a PLY file: it does not start with a 'ply' line");
    // Headers assimp 5.2 would loop on forever (found by fuzz_scene_file): refused first.
    const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n";
    CHECK(contains(input_error([&] {
                       return agglo::load_scene_file(folder.write(
                           "nul.ply", std::string("ply\nform\0at", 12) + header.substr(8) + "end_header\n0 0 0\n"));
                   }),
                   "nul.ply: byte 8 of the PLY header is not printable text"));
    CHECK(contains(
        input_error([&] { return agglo::load_scene_file(folder.write("open.ply", header + "end_headers\n")); }),
        "open.ply: no 'end_header' line in the PLY header"));
    CHECK(contains(
        input_error([&] { return agglo::load_scene_file(folder.write("bad.ply", header + "end_header\n1 2\n")); }),
        "bad.ply: "));
    // Only the file's own format reads it: an OFF text (with a vertex count assimp's OFF reader
    // would allocate) in a .gltf or .obj file is that format's error (found by fuzz_scene_file).
    const std::string off_text = "OFF\n3 666666666666666666666666666666 1 0\n0 1 0\n";
    CHECK(contains(input_error([&] { return agglo::load_scene_file(folder.write("off.gltf", off_text)); }),
                   "off.gltf: cannot parse: "));
    CHECK(contains(input_error([&] { return agglo::load_scene_file(folder.write("off.stl", off_text)); }),
                   "off.stl: cannot parse: Failed to determine STL storage representation for " +
                       (folder.path / "off.stl").string() + "."));
    // OFF is read by our own reader (assimp 5.2 clamps bad indices): every kind of mistake.
    auto off_error = [&](const std::string& text) {
        return input_error([&] { return agglo::load_scene_file(folder.write("bad.off", text)); });
    };
    const std::string bad_off = (folder.path / "bad.off").string();
    check_errors(
        {
            {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
             bad_off + ":6: face 0: vertex index '7' is not an integer from 0 to 3 - 1"},
            {"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", bad_off + ": expected 2 faces, the file ends after 1"},
            {"OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", bad_off + ": expected 1 faces, the file ends after 0"},
            {"OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0\n", bad_off + ":6: vertex 3: expected 3 coordinates"},
            {"OFF\n3 1 0\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n", bad_off + ":4: vertex 1: z 'x' is not a number"},
            {"OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", bad_off + ":6: face 0: 2 vertices, at least 3 expected"},
            {"OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", bad_off + ":6: face 0: 4 vertex indices expected, 3 found"},
            {"OFF\n99999999 1 0\n0 0 0\n", bad_off + ":2: 99999999 vertices and 1 faces cannot fit in 23 bytes"},
            {"4OFF\n", bad_off + ":1: '4OFF' is not a 3D OFF variant (OFF, COFF, NOFF, CNOFF, STOFF...)"},
            {"OFF\n", bad_off + ": the file ends before the counts line"},
        },
        off_error);
    // Colours after the coordinates and the indices (CGAL's mesh_with_colors.off), counts on
    // the keyword line, comments, CRLF and a pentagon (3 triangles, a fan).
    const agglo::Scene coloured = agglo::load_scene_file(
        folder.write("colour.off", "COFF 5 1 0 # counts here\r\n0 0 0 255 0 0\r\n1 0 0 #red\r\n1 1 0\r\n0.5 2 0\r\n0 1 "
                                   "0\r\n5 0 1 2 3 4 0.5 0.5 0.5\r\n"));
    CHECK(coloured.triangles.size() == 3);
    CHECK(coloured.triangles[2].c == glm::vec3(0, 1, 0));
    const std::vector<std::uint8_t> nothing;
    CHECK(input_error([&] { return agglo::load_mesh_bytes(nothing, "stl", "empty.stl"); }) == "empty.stl: empty file");
    CHECK(contains(input_error([&] { return agglo::load_mesh_bytes(nothing, "3ds", "x.3ds"); }),
                   "x.3ds: unknown mesh format '3ds'"));
}

TEST_CASE("scene files: a Quake III level's first player start is its viewpoint, eye height up z") {
    BspLevel level = sample_level();
    CHECK_FALSE(agglo::load_bsp(level.bytes(), "none.bsp").viewpoint.has_value()); // no entities
    level.entities = "{\n\"classname\" \"worldspawn\"\n}\n{\n\"origin\" \"-64 128.5 24\"\n"
                     "\"classname\" \"info_player_deathmatch\"\n}\n{\n\"classname\" \"info_player_deathmatch\"\n"
                     "\"origin\" \"1 2 3\"\n}\n";
    const agglo::Scene scene = agglo::load_bsp(level.bytes(), "start.bsp");
    REQUIRE(scene.viewpoint.has_value());
    CHECK(scene.viewpoint->eye == glm::vec3(-64, 128.5f, 24 + 26));
    CHECK(scene.viewpoint->up == glm::vec3(0, 0, 1));
    CHECK(scene.triangles.size() == sample_level_triangles); // the entities change no triangle
    // A start whose origin is not three finite numbers is ignored, as is an unclosed entity.
    for (const char* text : {"{ \"classname\" \"info_player_start\" \"origin\" \"1 2\" }",
                             "{ \"classname\" \"info_player_start\" \"origin\" \"1 nan 2\" }",
                             "{ \"classname\" \"info_player_start\" \"origin\" \"1 2 3\" "}) {
        level.entities = text;
        CHECK_FALSE(agglo::load_bsp(level.bytes(), "bad.bsp").viewpoint.has_value());
    }
}

TEST_CASE("scene files: a synthetic Quake III level with polygon, mesh and Bezier patch faces") {
    const BspLevel level = sample_level();
    const agglo::Scene scene = agglo::load_bsp(level.bytes(), "sample.bsp");
    REQUIRE(scene.triangles.size() == sample_level_triangles);
    CHECK(scene.name == "sample.bsp");
    // Faces in file order: the polygon's fan, then the mesh triangle, then the patch.
    CHECK(scene.triangles[0].a == glm::vec3(10, 0, 0));
    CHECK(scene.triangles[0].b == glm::vec3(11, 0, 0));
    CHECK(scene.triangles[0].c == glm::vec3(11, 1, 0));
    CHECK(scene.triangles[1].c == glm::vec3(10, 1, 0));
    CHECK(scene.triangles[2].a == glm::vec3(20, 0, 5));
    CHECK(scene.triangles[2].c == glm::vec3(20, 1, 5));

    // Every patch vertex lies on the surface; its corners are the corner control points,
    // exactly; the centre sample (u = v = 1/2) is (1, 1, 4 * 1/2 * 1/2).
    std::set<Vertex> patch_vertices;
    for (std::size_t t = 3; t < scene.triangles.size(); ++t)
        for (const glm::vec3& v : {scene.triangles[t].a, scene.triangles[t].b, scene.triangles[t].c}) {
            patch_vertices.insert({v.x, v.y, v.z});
            CHECK(v.x >= 0.0f);
            CHECK(v.x <= 2.0f);
            CHECK(v.z == doctest::Approx(patch_height(v.x, v.y)).epsilon(1e-6));
        }
    CHECK(patch_vertices.size() == std::size_t(agglo::bezier_patch_level + 1) * (agglo::bezier_patch_level + 1));
    for (const Vertex& corner : {Vertex{0, 0, 0}, Vertex{2, 0, 0}, Vertex{0, 2, 0}, Vertex{2, 2, 0}, Vertex{1, 1, 1}})
        CHECK(patch_vertices.contains(corner));

    // A 5x3 patch is two 3x3 pieces side by side: twice the triangles.
    BspLevel wide;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 5; ++c) wide.vertices.push_back({float(c), float(r), 0.0f});
    wide.faces = {{2, 0, 15, 0, 0, 5, 3}};
    CHECK(agglo::load_bsp(wide.bytes(), "wide.bsp").triangles.size() ==
          std::size_t(4 * agglo::bezier_patch_level * agglo::bezier_patch_level));

    // The same level as a bare .bsp file, through the SCENE spec.
    const TempFolder folder{"agglo_scene_file_test"};
    const fs::path file = folder.write("sample.bsp", level.bytes());
    CHECK(agglo::load_scene(file.string()).triangles.size() == sample_level_triangles);
}

TEST_CASE("scene files: bad Quake III levels are InputErrors naming lump, face and field") {
    const BspLevel good = sample_level();
    auto error_of = [](const std::vector<std::uint8_t>& bytes) {
        return input_error([&] { return agglo::load_bsp(bytes, "bad.bsp"); });
    };
    auto poked = [&](std::size_t at, std::int32_t value) {
        std::vector<std::uint8_t> bytes = good.bytes();
        BspLevel::put(bytes, at, value);
        return bytes;
    };
    std::vector<std::uint8_t> bytes = good.bytes();

    CHECK(error_of(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 100)) ==
          "bad.bsp: truncated: 100 bytes, a header needs 144");
    CHECK(contains(error_of(std::vector<std::uint8_t>(bytes.begin(), bytes.end() - 1)),
                   "bad.bsp: lump 13 (faces): offset " + std::to_string(good.face_offset()) +
                       " + length 416 runs past the end"));
    bytes[0] = 'X';
    CHECK(error_of(bytes) == "bad.bsp: not a Quake III level: magic is not 'IBSP'");
    CHECK(contains(error_of(poked(4, 47)), "bad.bsp: version 47 is not 46"));
    CHECK(contains(error_of(poked(8 + 8 * 10 + 4, 45)),
                   "lump 10 (vertexes): length 45 is not a multiple of the record size 44"));
    CHECK(contains(error_of(poked(8 + 8 * 11, -4)), "lump 11 (meshverts): negative offset -4"));
    CHECK(contains(error_of(poked(good.face_field(1, 8), 9)), "lump 13 (faces), face 1: type 9 is not 1 (polygon)"));
    CHECK(contains(error_of(poked(good.face_field(0, 24), 5)), "face 0: n_meshverts 5 is not a multiple of 3"));
    CHECK(
        contains(error_of(poked(good.face_field(1, 20), 7)), "face 1: meshvert 7 + n_meshverts 3 is outside lump 11"));
    CHECK(contains(error_of(poked(good.face_field(0, 12), 15)), "face 0: vertex 15 + n_vertexes 4 is outside lump 10"));
    CHECK(contains(error_of(poked(good.face_field(0, 16), -1)), "face 0: vertex 0 + n_vertexes -1"));
    CHECK(contains(error_of(poked(good.meshvert_offset() + 4 * 2, 4)),
                   "face 0: meshvert 2 (lump 11): offset 4 is outside the face's n_vertexes 4"));
    CHECK(
        contains(error_of(poked(good.face_field(2, 96), 4)), "face 2: patch size 4 x 3 is not odd and at least 3 x 3"));
    CHECK(contains(error_of(poked(good.face_field(2, 100), 1)), "face 2: patch size 3 x 1 is not odd"));
    CHECK(contains(error_of(poked(good.face_field(2, 16), 8)), "face 2: patch size 3 x 3 does not match n_vertexes 8"));
    // A billboard's fields are not read: nothing to check.
    CHECK(agglo::load_bsp(poked(good.face_field(3, 12), 1 << 30), "ok.bsp").triangles.size() == sample_level_triangles);

    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    CHECK(error_of(poked(good.vertex_offset() + 44 * 5 + 4, std::bit_cast<std::int32_t>(nan))) ==
          "bad.bsp: lump 10 (vertexes), vertex 5: position.y is NaN");
    CHECK(error_of(poked(good.vertex_offset() + 44 * 16 + 8, std::bit_cast<std::int32_t>(-inf))) ==
          "bad.bsp: lump 10 (vertexes), vertex 16: position.z is infinite");

    BspLevel billboards_only;
    billboards_only.vertices = {{0, 0, 0}};
    billboards_only.faces = {{4, 0, 1, 0, 0}};
    CHECK(contains(error_of(billboards_only.bytes()), "bad.bsp: no triangles"));

    // Many faces sharing one large patch would make far more triangles than the file has
    // bytes (2000 x 32768 here): refused before anything is allocated.
    BspLevel shared;
    for (int r = 0; r < 33; ++r)
        for (int c = 0; c < 33; ++c) shared.vertices.push_back({float(c), float(r), 0.0f});
    shared.faces.assign(2000, BspFace{2, 0, 33 * 33, 0, 0, 33, 33});
    CHECK(contains(error_of(shared.bytes()), "bad.bsp: lump 13 (faces): faces 0 to 31 already make 1048576 triangles, "
                                             "more than the limit of"));
}

TEST_CASE("scene files: a .pk3 with two levels gives the one asked for") {
    const TempFolder folder{"agglo_scene_file_test"};
    BspLevel small;
    small.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    small.meshverts = {0, 1, 2};
    small.faces = {{1, 0, 3, 0, 3}};
    const fs::path pk3 = folder.path / "pack.pk3";
    write_zip(
        pk3,
        {{"maps/small.bsp", small.bytes()}, {"maps/sample.bsp", sample_level().bytes()}, {"readme.txt", {'h', 'i'}}});

    CHECK(agglo::list_pk3_maps(pk3) == std::vector<std::string>{"maps/sample.bsp", "maps/small.bsp"});
    CHECK(agglo::read_pk3_map(pk3, "maps/small.bsp") == small.bytes());
    const agglo::Scene sample = agglo::load_scene(pk3.string() + ":maps/sample.bsp");
    CHECK(sample.triangles.size() == sample_level_triangles);
    CHECK(sample.name == pk3.string() + ":maps/sample.bsp");
    const agglo::Scene small_scene = agglo::load_scene(pk3.string() + ":MAPS/Small.BSP"); // as the game: any case
    CHECK(small_scene.triangles.size() == 1);

    CHECK(input_error([&] { return agglo::load_scene(pk3.string() + ":maps/other.bsp"); }) ==
          pk3.string() + ": no entry 'maps/other.bsp' (it has maps/sample.bsp, maps/small.bsp)");
    CHECK(contains(input_error([&] { return agglo::load_scene(pk3.string() + ":readme.txt"); }),
                   ":readme.txt: truncated: 2 bytes"));
    CHECK(contains(input_error([&] { return agglo::load_scene(pk3.string() + ":"); }), "missing map after ':'"));
    const fs::path not_zip = folder.write("fake.pk3", "PK\x03\x04 but not really a zip archive");
    CHECK(contains(input_error([&] { return agglo::read_pk3_map(not_zip, "maps/x.bsp"); }),
                   "fake.pk3: cannot open as a zip archive: "));
    CHECK(input_error([&] { return agglo::read_pk3_map(folder.path / "none.pk3", "maps/x.bsp"); }) ==
          (folder.path / "none.pk3").string() + ": cannot open: No such file or directory");

    // The same archive from memory (the fuzzing entry point).
    std::ifstream in(pk3, std::ios::binary);
    const std::vector<std::uint8_t> zip_bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(agglo::read_pk3_map_bytes(zip_bytes, "maps/small.bsp", "memory.pk3") == small.bytes());
}

TEST_CASE("scene files: the SCENE spec dispatches to generators, files and subdivision") {
    CHECK(agglo::load_scene("grid:10").triangles.size() == 10);
    CHECK(agglo::load_scene("random:7:3").name == "random:7:3");
    CHECK(contains(input_error([] { return agglo::load_scene("random:abc"); }), "N 'abc' is not a positive integer"));
    CHECK(contains(
        input_error([] { return agglo::load_scene("cornell"); }),
        "scene 'cornell': unknown scene 'cornell' (expected default, random:N[:SEED], grid:N, subdivide:K:SCENE"));
    CHECK(contains(input_error([] { return agglo::load_scene("subdivide:x:grid:3"); }),
                   "K 'x' is not an integer from 0 to 12"));
    CHECK(contains(input_error([] { return agglo::load_scene("subdivide:13:grid:3"); }), "K '13' is not an integer"));
    CHECK(contains(input_error([] { return agglo::load_scene("subdivide:2"); }), "expected subdivide:K:SCENE"));
    CHECK(contains(input_error([] { return agglo::load_scene("subdivide:12:grid:10"); }),
                   "exceeds the limit of 100000000"));
    CHECK(contains(input_error([] { return agglo::load_scene("no-such-dir/level.pk3:maps/x.bsp"); }),
                   "no-such-dir/level.pk3: cannot open: No such file or directory"));

    const agglo::Scene base = agglo::load_scene("random:50:9");
    const agglo::Scene twice = agglo::load_scene("subdivide:2:random:50:9");
    CHECK(twice.name == "subdivide:2:random:50:9");
    REQUIRE(twice.triangles.size() == 16 * base.triangles.size());
    CHECK(agglo::load_scene("subdivide:0:random:50:9").triangles.size() == 50);
    // Same surface: each group of 16 covers its parent's area (up to rounding), and every
    // corner of the parent is still a vertex.
    auto area = [](const agglo::Triangle& t) { return 0.5 * double(glm::length(glm::cross(t.b - t.a, t.c - t.a))); };
    for (std::size_t i = 0; i < base.triangles.size(); ++i) {
        double sum = 0;
        for (std::size_t k = 0; k < 16; ++k) sum += area(twice.triangles[16 * i + k]);
        CHECK(sum == doctest::Approx(area(base.triangles[i])).epsilon(1e-4));
    }
    // No cracks: two triangles sharing an edge get the same midpoint.
    const agglo::Scene pair{"pair", {{{0, 0, 0}, {1, 0, 0}, {0.3f, 0.7f, 0}}, {{0.3f, 0.7f, 0}, {1, 0, 0}, {1, 1, 0}}}};
    const agglo::Scene split = agglo::subdivide(pair, 1);
    CHECK(split.triangles[1].c == split.triangles[4 + 0].b); // midpoint of the shared edge, from both sides
}
