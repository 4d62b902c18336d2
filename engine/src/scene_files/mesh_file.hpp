#pragma once
// The assimp side of the scene loaders. Internal to agglo_scene_files.

#include <agglo/scene/scene.hpp>

#include <array>
#include <filesystem>
#include <string>
#include <string_view>

namespace agglo::scene_files {

/// Mesh formats read through assimp, by lower-case extension.
inline constexpr std::array<const char*, 6> mesh_extensions{"obj", "ply", "off", "stl", "gltf", "glb"};
inline constexpr const char* mesh_extension_list = ".obj, .ply, .off, .stl, .gltf or .glb";

[[nodiscard]] bool is_mesh_extension(std::string_view extension);

/// Loads a mesh file with assimp's own file system, so that a .gltf finds its .bin buffers
/// and an .obj its material library. The caller has checked that the file can be opened.
[[nodiscard]] Scene load_mesh_path(const std::filesystem::path& path);

/// Parses an OFF text (off_file.cpp); errors name `name` and the line.
[[nodiscard]] Scene parse_off(std::string_view text, const std::string& name);

} // namespace agglo::scene_files
