#pragma once
// Quake III Arena levels (.bsp): our own reader. Library agglo::scene_files. Reentrant.

#include <agglo/scene/scene.hpp>

#include <cstdint>
#include <span>
#include <string>

namespace agglo {

/// Each 3x3 Bezier patch of a Quake III level becomes bezier_patch_level x bezier_patch_level
/// cells of two triangles (128 triangles). Fixed, not adaptive as in the game's renderer, so a
/// level's triangle count is a property of the file alone.
inline constexpr int bezier_patch_level = 8;

/// Reads a Quake III Arena level (IBSP version 46, also used by OpenArena; format as in
/// "Unofficial Quake 3 Map Specs", Proudfoot 2000): vertices (lump 10, 44-byte drawVert),
/// mesh vertices (lump 11), faces (lump 13, 104 bytes). Polygon (1) and mesh (3) faces give
/// the triangles of their meshverts; a patch (2) of width x height control points is cut into
/// 3x3 biquadratic Bezier patches, each tessellated into bezier_patch_level^2 cells (corners
/// land exactly on the control points); billboards (4) are skipped. The first player start of
/// the entity lump is the viewpoint. Everything is checked before it is used: header,
/// version, each lump within the file and a whole number of records, face type, ranges and
/// counts, every index, finite vertices, patch sizes (odd, at least 3, width x height
/// vertices) and the total triangle count (at most 4 per byte of the file and
/// max_scene_triangles, so a small file never allocates much). Throws InputError "NAME: lump L
/// (what), face F: field ...". O(file size + triangles).
[[nodiscard]] Scene load_bsp(std::span<const std::uint8_t> bytes, std::string name);

} // namespace agglo
