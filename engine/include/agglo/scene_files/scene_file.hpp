#pragma once
// Mesh files through assimp (OBJ, PLY, STL, glTF) and our own OFF reader, by extension.
// Library agglo::scene_files (needs assimp and libzip), separate from agglo::engine so that
// only its users need them. Reentrant: one assimp Importer per call, no shared state.

#include <agglo/scene/scene.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace agglo {

/// Loads a scene file by its extension (.bsp with load_bsp, the others as meshes). Node
/// transforms of the file are applied; points and lines are ignored; polygons are split into
/// triangles. Only the importer of the file's own format reads it. Throws InputError "PATH:
/// problem" for a missing or unreadable file, an unknown extension, a file that cannot be
/// parsed, a NaN or infinite vertex (naming mesh, vertex and coordinate) or a file without
/// triangles. The scene's name is `path` as given.
[[nodiscard]] Scene load_scene_file(const std::filesystem::path& path);

/// Parses a mesh held in memory; `extension` ("obj", "ply", "off", "stl", "gltf", "glb")
/// names the format. A .gltf in memory can only use embedded (data: URI) buffers. Errors as
/// load_scene_file, naming `name`.
[[nodiscard]] Scene load_mesh_bytes(std::span<const std::uint8_t> bytes, std::string_view extension, std::string name);

} // namespace agglo
