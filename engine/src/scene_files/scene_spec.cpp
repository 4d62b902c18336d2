// The SCENE argument of the apps (load_scene) and loading a scene file by its extension
// (load_scene_file).

#include "file_bytes.hpp"
#include "mesh_file.hpp"

#include <agglo/core/error.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene/subdivide.hpp>
#include <agglo/scene_files/bsp.hpp>
#include <agglo/scene_files/pk3.hpp>
#include <agglo/scene_files/scene_file.hpp>
#include <agglo/scene_files/spec.hpp>

#include <charconv>

namespace agglo {

namespace {

/// Largest K of subdivide:K:SCENE: 4^12 = 16.7 million triangles per input triangle, already
/// past the scene limit for any real input.
constexpr int max_subdivision_levels = 12;

constexpr const char* spec_forms = "default, random:N[:SEED], grid:N, subdivide:K:SCENE, a mesh file (.obj, .ply, "
                                   ".off, .stl, .gltf, .glb), a level (.bsp) or FILE.pk3:maps/NAME.bsp";

bool is_generator(std::string_view kind) { return kind == "default" || kind == "random" || kind == "grid"; }

std::string lower(std::string_view text) {
    std::string out(text);
    for (char& c : out)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    return out;
}

} // namespace

Scene load_scene_file(const std::filesystem::path& path) {
    const std::string extension = scene_files::lower_extension(path);
    if (extension == "bsp") return load_bsp(scene_files::read_file_bytes(path), path.string());
    // Formats without references to other files are read from memory, after our own checks.
    if (extension == "off" || extension == "ply" || extension == "stl" || extension == "glb")
        return load_mesh_bytes(scene_files::read_file_bytes(path), extension, path.string());
    if (!scene_files::is_mesh_extension(extension))
        throw InputError(path.string() + ": unknown scene file extension '" +
                         (extension.empty() ? std::string() : "." + extension) + "' (expected " +
                         scene_files::mesh_extension_list + ", .bsp or FILE.pk3:maps/NAME.bsp)");
    scene_files::check_readable_file(path);
    return scene_files::load_mesh_path(path);
}

Scene load_scene(std::string_view spec) {
    const std::string_view kind = spec.substr(0, spec.find(':'));
    if (is_generator(kind)) return make_scene(spec);
    if (kind == "subdivide") {
        const std::string_view rest = spec.substr(kind.size() + (kind.size() < spec.size() ? 1 : 0));
        const std::size_t colon = rest.find(':');
        if (kind.size() == spec.size() || colon == std::string_view::npos)
            throw InputError("scene '" + std::string(spec) + "': expected subdivide:K:SCENE");
        const std::string_view levels_text = rest.substr(0, colon);
        int levels = -1;
        const auto [end, ec] = std::from_chars(levels_text.data(), levels_text.data() + levels_text.size(), levels);
        if (ec != std::errc{} || end != levels_text.data() + levels_text.size() || levels < 0 ||
            levels > max_subdivision_levels)
            throw InputError("scene '" + std::string(spec) + "': K '" + std::string(levels_text) +
                             "' is not an integer from 0 to " + std::to_string(max_subdivision_levels));
        return subdivide(load_scene(rest.substr(colon + 1)), levels);
    }
    const std::string lowered = lower(spec);
    if (const std::size_t pack = lowered.find(".pk3:"); pack != std::string::npos) {
        const std::filesystem::path pk3(std::string(spec.substr(0, pack + 4)));
        const std::string_view map = spec.substr(pack + 5);
        if (map.empty())
            throw InputError("scene '" + std::string(spec) + "': missing map after ':' (e.g. maps/NAME.bsp)");
        return load_bsp(read_pk3_map(pk3, map), std::string(spec));
    }
    if (spec.find_first_of("./") != std::string_view::npos) return load_scene_file(std::filesystem::path(spec));
    throw InputError("scene '" + std::string(spec) + "': unknown scene '" + std::string(kind) + "' (expected " +
                     spec_forms + ")");
}

} // namespace agglo
