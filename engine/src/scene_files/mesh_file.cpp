// Mesh files through assimp: OBJ, PLY, OFF, STL, glTF 2 (.gltf, .glb). Assimp parses; this
// file checks what it returns (indices, finite coordinates, limits) and flattens the node
// hierarchy into one triangle soup in world space.

#include "mesh_file.hpp"
#include "file_bytes.hpp"

#include <agglo/core/error.hpp>
#include <agglo/scene_files/scene_file.hpp>

#include <assimp/BaseImporter.h>
#include <assimp/Importer.hpp>
#include <assimp/MemoryIOWrapper.h>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace agglo::scene_files {

namespace {

/// Triangulate polygons; drop points and lines (not surfaces, no box to cluster); let assimp
/// check its own output structure (indices, counts) before we read it.
constexpr unsigned import_flags = aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_ValidateDataStructure;

/// Deepest node hierarchy followed: real files nest a few levels; this only bounds the walk.
constexpr std::size_t max_node_depth = 1024;

const char* axis_name(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

/// The triangles of every mesh instance of `scene`, transformed by its node's world matrix.
Scene flatten(const aiScene& scene, const std::string& name) {
    struct Instance {
        const aiNode* node;
        aiMatrix4x4 world;
        std::size_t depth;
    };
    std::vector<std::pair<const aiMesh*, aiMatrix4x4>> instances;
    std::size_t triangle_count = 0;
    std::vector<Instance> pending;
    if (scene.mRootNode) pending.push_back({scene.mRootNode, scene.mRootNode->mTransformation, 0});
    while (!pending.empty()) {
        const Instance at = pending.back();
        pending.pop_back();
        for (unsigned k = 0; k < at.node->mNumMeshes; ++k) {
            const unsigned mesh = at.node->mMeshes[k];
            if (mesh >= scene.mNumMeshes || !scene.mMeshes[mesh])
                throw InputError(name + ": node '" + at.node->mName.C_Str() + "' refers to mesh " +
                                 std::to_string(mesh) + " of " + std::to_string(scene.mNumMeshes));
            const aiMesh& m = *scene.mMeshes[mesh];
            if (!(m.mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
            triangle_count += m.mNumFaces;
            if (triangle_count > max_scene_triangles)
                throw InputError(name + ": more than the limit of " + std::to_string(max_scene_triangles) +
                                 " triangles");
            instances.emplace_back(&m, at.world);
        }
        if (at.depth == max_node_depth && at.node->mNumChildren > 0)
            throw InputError(name + ": node hierarchy deeper than " + std::to_string(max_node_depth) + " levels");
        for (unsigned c = 0; c < at.node->mNumChildren; ++c)
            if (const aiNode* child = at.node->mChildren[c])
                pending.push_back({child, at.world * child->mTransformation, at.depth + 1});
    }

    Scene result{name, {}};
    result.triangles.reserve(triangle_count);
    for (std::size_t i = 0; i < instances.size(); ++i) {
        const aiMesh& mesh = *instances[i].first;
        const aiMatrix4x4& world = instances[i].second;
        const bool identity = world.IsIdentity();
        const std::string mesh_name = "mesh '" + std::string(mesh.mName.C_Str()) + "'";
        if (mesh.mNumVertices > 0 && !mesh.mVertices) throw InputError(name + ": " + mesh_name + " has no positions");
        // Every vertex is checked, used or not: a NaN anywhere means the file is broken.
        for (unsigned v = 0; v < mesh.mNumVertices; ++v)
            for (int axis = 0; axis < 3; ++axis)
                if (const float value = mesh.mVertices[v][unsigned(axis)]; !std::isfinite(value))
                    throw InputError(name + ": " + mesh_name + ", vertex " + std::to_string(v) + ": " +
                                     axis_name(axis) + " is " + (std::isnan(value) ? "NaN" : "infinite"));
        auto position = [&](unsigned face, unsigned index) {
            if (index >= mesh.mNumVertices)
                throw InputError(name + ": " + mesh_name + ", face " + std::to_string(face) + ": vertex index " +
                                 std::to_string(index) + " out of range (" + std::to_string(mesh.mNumVertices) +
                                 " vertices)");
            const aiVector3D p = identity ? mesh.mVertices[index] : world * mesh.mVertices[index];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                throw InputError(name + ": " + mesh_name + ", vertex " + std::to_string(index) +
                                 ": not finite after its node's transform");
            return glm::vec3(p.x, p.y, p.z);
        };
        for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
            const aiFace& face = mesh.mFaces[f];
            if (face.mNumIndices != 3 || !face.mIndices) continue; // a point or a line
            result.triangles.push_back(
                {position(f, face.mIndices[0]), position(f, face.mIndices[1]), position(f, face.mIndices[2])});
        }
    }
    if (result.triangles.empty()) throw InputError(name + ": no triangles");
    return result;
}

/// Checks what assimp 5.2's PLY reader assumes of a header and loops forever without (found
/// by tests/fuzz/fuzz_scene_file.cpp: a NUL byte in "end_header"): "ply" first, then only
/// printable text up to an "end_header" line.
void check_ply_header(std::span<const std::uint8_t> bytes, const std::string& name) {
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (!text.starts_with("ply\n") && !text.starts_with("ply\r\n"))
        throw InputError(name + ": not a PLY file: it does not start with a 'ply' line");
    std::size_t end = text.find("\nend_header");
    for (; end != std::string_view::npos; end = text.find("\nend_header", end + 1)) {
        const std::size_t after = end + 11;
        if (after == text.size() || text[after] == '\n' || text.compare(after, 2, "\r\n") == 0) break;
    }
    if (end == std::string_view::npos) throw InputError(name + ": no 'end_header' line in the PLY header");
    for (std::size_t i = 0; i < end; ++i)
        if (const unsigned char c = static_cast<unsigned char>(text[i]);
            (c < 0x20 || c > 0x7e) && c != '\n' && c != '\r' && c != '\t')
            throw InputError(name + ": byte " + std::to_string(i) + " of the PLY header is not printable text");
}

/// Checks the binary glTF container (glTF 2.0 spec, "GLB File Format Specification"; version
/// 1 as in KHR_binary_glTF) against the real size before assimp trusts its lengths: assimp 5.2
/// allocates what a corrupt chunk length says (found by fuzz_scene_file: a 2 GB request).
void check_glb_container(std::span<const std::uint8_t> bytes, const std::string& name) {
    auto u32 = [&](std::size_t at) {
        return std::uint32_t(bytes[at]) | std::uint32_t(bytes[at + 1]) << 8 | std::uint32_t(bytes[at + 2]) << 16 |
               std::uint32_t(bytes[at + 3]) << 24;
    };
    if (bytes.size() < 20 || std::memcmp(bytes.data(), "glTF", 4) != 0)
        throw InputError(name + ": not a binary glTF file: no 'glTF' header");
    const std::uint32_t version = u32(4), length = u32(8);
    if (version != 1 && version != 2)
        throw InputError(name + ": binary glTF version " + std::to_string(version) + " is not 1 or 2");
    if (length != bytes.size())
        throw InputError(name + ": binary glTF header says " + std::to_string(length) + " bytes, the file has " +
                         std::to_string(bytes.size()));
    if (version == 1) {
        if (std::uint64_t(u32(12)) + 20 > bytes.size())
            throw InputError(name + ": binary glTF content length " + std::to_string(u32(12)) + " runs past the end");
        return;
    }
    for (std::size_t at = 12, chunk = 0; at < bytes.size(); ++chunk) {
        if (bytes.size() - at < 8)
            throw InputError(name + ": binary glTF chunk " + std::to_string(chunk) + ": truncated header");
        const std::uint64_t chunk_length = u32(at);
        if (chunk_length > bytes.size() - at - 8)
            throw InputError(name + ": binary glTF chunk " + std::to_string(chunk) + ": length " +
                             std::to_string(chunk_length) + " runs past the end of the file");
        at += 8 + std::size_t(chunk_length);
    }
}

/// Drops points and lines, and every importer but those of `extension`: when the file's own
/// importer refuses it, assimp 5.2 tries every other format's signature, and one of them may
/// trust what it finds (found by fuzz_scene_file: a .gltf file holding an OFF header with a
/// vertex count of 10^60, which assimp's OFF reader tried to allocate).
void configure(Assimp::Importer& importer, const std::string& extension) {
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    for (std::size_t i = importer.GetImporterCount(); i-- > 0;) {
        Assimp::BaseImporter* format = importer.GetImporter(i);
        std::set<std::string> extensions;
        format->GetExtensionList(extensions);
        if (extensions.count(extension)) continue;
        // UnregisterLoader hands the importer back without deleting it.
        if (importer.UnregisterLoader(format) == aiReturn_SUCCESS) delete format;
    }
}

/// Assimp's reason, with the name it gives a file read from memory ("$$$___magic___$$$.stl")
/// replaced by the file's own.
InputError import_error(const std::string& name, const Assimp::Importer& importer, const std::string& extension = {}) {
    std::string reason = importer.GetErrorString();
    if (reason.empty()) reason = "unknown assimp error";
    const std::string placeholder = AI_MEMORYIO_MAGIC_FILENAME "." + extension;
    for (std::size_t at = reason.find(placeholder); !extension.empty() && at != std::string::npos;
         at = reason.find(placeholder, at + name.size()))
        reason.replace(at, placeholder.size(), name);
    return InputError(name + ": cannot parse: " + reason);
}

} // namespace

bool is_mesh_extension(std::string_view extension) {
    for (const char* known : mesh_extensions)
        if (extension == known) return true;
    return false;
}

Scene load_mesh_path(const std::filesystem::path& path) {
    Assimp::Importer importer;
    configure(importer, lower_extension(path));
    const std::string name = path.string();
    const aiScene* scene = importer.ReadFile(name, import_flags);
    if (!scene) throw import_error(name, importer);
    return flatten(*scene, name);
}

} // namespace agglo::scene_files

namespace agglo {

Scene load_mesh_bytes(std::span<const std::uint8_t> bytes, std::string_view extension, std::string name) {
    if (!scene_files::is_mesh_extension(extension))
        throw InputError(name + ": unknown mesh format '" + std::string(extension) + "' (expected " +
                         scene_files::mesh_extension_list + ")");
    if (bytes.empty()) throw InputError(name + ": empty file");
    if (extension == "off")
        return scene_files::parse_off(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                                      name);
    if (extension == "ply") scene_files::check_ply_header(bytes, name);
    if (extension == "glb") scene_files::check_glb_container(bytes, name);
    const std::string hint(extension);
    Assimp::Importer importer;
    scene_files::configure(importer, hint);
    const aiScene* scene =
        importer.ReadFileFromMemory(bytes.data(), bytes.size(), scene_files::import_flags, hint.c_str());
    if (!scene) throw scene_files::import_error(name, importer, hint);
    return scene_files::flatten(*scene, name);
}

} // namespace agglo
