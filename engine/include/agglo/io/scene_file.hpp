#pragma once
// Scenes from files: meshes through assimp (OBJ, PLY, OFF, STL, glTF), Quake III levels
// (.bsp, alone or inside a .pk3 zip) by our own reader, and the spec the apps accept.
//
// Library agglo::scene_files (CMake target agglo_scene_files; component `scene_files` of the
// installed package), separate from agglo::engine so that only its users need assimp and
// libzip. Every function here is reentrant: no shared state, any number of threads may load
// different scenes at once (one assimp Importer per call).

#include <agglo/frontend/scene.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo {

/// Each 3x3 Bezier patch of a Quake III level becomes bezier_patch_level x bezier_patch_level
/// cells of two triangles (128 triangles). Fixed, not adaptive as in the game's renderer, so a
/// level's triangle count is a property of the file alone.
inline constexpr int bezier_patch_level = 8;

/// Largest number of triangles a loaded (or subdivided) scene may have, as for generated ones.
inline constexpr std::size_t max_scene_triangles = 100'000'000;

/// Largest .bsp entry read out of a .pk3: real levels are below 50 MiB; a zip entry claiming
/// more is refused before any allocation (zip bombs).
inline constexpr std::size_t max_pk3_entry_bytes = 512u << 20;

/// The scene of a SCENE argument, as `agglo build` takes it:
///   default, random:N[:SEED], grid:N      the built-in generators (make_scene);
///   subdivide:K:SCENE                     SCENE with every triangle split into 4, K times;
///   PATH.obj .ply .off .stl .gltf .glb    a mesh file (load_scene_file; case-insensitive);
///   PATH.bsp                              a Quake III level file;
///   PATH.pk3:maps/NAME.bsp                a level inside a .pk3 (zip) pack.
/// A spec whose first ':'-field is not a generator name and contains '.' or '/' is a path.
/// Throws InputError naming the spec, the file and what is wrong.
[[nodiscard]] Scene load_scene(std::string_view spec);

/// Loads a mesh file by its extension (.bsp with load_bsp, the others with assimp). Node
/// transforms of the file are applied; points and lines are ignored; polygons are split into
/// triangles. Throws InputError "PATH: problem" for a missing or unreadable file, an unknown
/// extension, a file assimp cannot parse, a NaN or infinite vertex (naming mesh, vertex and
/// coordinate) or a file without triangles. The scene's name is `path` as given.
[[nodiscard]] Scene load_scene_file(const std::filesystem::path& path);

/// Parses a mesh held in memory; `extension` ("obj", "ply", "off", "stl", "gltf", "glb")
/// tells assimp the format. A .gltf in memory can only use embedded (data: URI) buffers.
/// Errors as load_scene_file, naming `name`.
[[nodiscard]] Scene load_mesh_bytes(std::span<const std::uint8_t> bytes, std::string_view extension, std::string name);

/// Reads a Quake III Arena level (IBSP version 46, also used by OpenArena; format as in
/// "Unofficial Quake 3 Map Specs", Proudfoot 2000): vertices (lump 10, 44-byte drawVert),
/// mesh vertices (lump 11), faces (lump 13, 104 bytes). Polygon (1) and mesh (3) faces give
/// the triangles of their meshverts; a patch (2) of width x height control points is cut into
/// 3x3 biquadratic Bezier patches, each tessellated into bezier_patch_level^2 cells (corners
/// land exactly on the control points); billboards (4) are skipped. Everything is checked
/// before it is used: header, version, each lump within the file and a whole number of
/// records, face type, ranges and counts, every index, finite vertices, patch sizes (odd,
/// at least 3, width x height vertices) and the total triangle count (at most 4 per byte of
/// the file and max_scene_triangles, so a small file never allocates much). Throws
/// InputError "NAME: lump L (what), face F: field ...". O(file size + triangles).
[[nodiscard]] Scene load_bsp(std::span<const std::uint8_t> bytes, std::string name);

/// The bytes of entry `map_path` (e.g. "maps/oa_thor.bsp", matched case-insensitively, as
/// the game does) of the zip archive `pk3_path`, read with libzip and checked against its
/// CRC. Throws InputError naming the archive: not a zip, no such entry (listing the maps it
/// has), an entry larger than max_pk3_entry_bytes, a damaged entry.
[[nodiscard]] std::vector<std::uint8_t> read_pk3_map(const std::filesystem::path& pk3_path, std::string_view map_path);

/// read_pk3_map over an archive held in memory; `name` names it in messages.
[[nodiscard]] std::vector<std::uint8_t> read_pk3_map_bytes(std::span<const std::uint8_t> pk3, std::string_view map_path,
                                                           const std::string& name);

/// Names of the entries maps/*.bsp of a .pk3, sorted (what `agglo scenes list` shows).
[[nodiscard]] std::vector<std::string> list_pk3_maps(const std::filesystem::path& pk3_path);

/// Splits each triangle into 4 at its edge midpoints, `levels` times: N * 4^levels
/// triangles on the same surfaces, for scaling runs on real geometry. A midpoint is
/// (p + q) * 0.5f, the same for both triangles of a shared edge, so no cracks appear. Throws
/// InputError when the result would exceed max_scene_triangles. O(result size).
[[nodiscard]] Scene subdivide(const Scene& scene, int levels);

} // namespace agglo
