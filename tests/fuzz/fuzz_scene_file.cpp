// libFuzzer target: the mesh loaders on arbitrary bytes. The first byte picks the format
// (obj, ply, off, stl, gltf, glb), the rest is the file. Only a Scene or an InputError may
// come back. Build as fuzz_bsp.cpp (clang++-14 -fsanitize=fuzzer,address,undefined).

#include <agglo/core/error.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene_files/scene_file.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    constexpr std::array<std::string_view, 6> formats{"obj", "ply", "off", "stl", "gltf", "glb"};
    const std::string_view format = formats[data[0] % formats.size()];
    try {
        (void)agglo::load_mesh_bytes(std::span<const std::uint8_t>(data + 1, size - 1), format,
                                     "fuzz." + std::string(format));
    } catch (const agglo::InputError&) {}
    return 0;
}
