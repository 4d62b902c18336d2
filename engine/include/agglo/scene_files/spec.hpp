#pragma once
// The SCENE argument of the apps: generators, subdivision, mesh files and Quake III levels.
// Library agglo::scene_files (needs assimp and libzip; component `scene_files` of the installed
// package). Reentrant.

#include <agglo/scene/scene.hpp>

#include <string_view>

namespace agglo {

/// The scene of a SCENE argument, as `agglo build` takes it:
///   default, random:N[:SEED], grid:N      the built-in generators (make_scene);
///   subdivide:K:SCENE                     SCENE with every triangle split into 4, K times;
///   PATH.obj .ply .off .stl .gltf .glb    a mesh file (load_scene_file; case-insensitive);
///   PATH.bsp                              a Quake III level file;
///   PATH.pk3:maps/NAME.bsp                a level inside a .pk3 (zip) pack.
/// A spec whose first ':'-field is not a generator name and contains '.' or '/' is a path.
/// Throws InputError naming the spec, the file and what is wrong.
[[nodiscard]] Scene load_scene(std::string_view spec);

} // namespace agglo
