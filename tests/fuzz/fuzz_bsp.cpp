// libFuzzer target: agglo::load_bsp on arbitrary bytes, and the same bytes as a .pk3 holding
// a level. Anything but a Scene or an InputError (a crash, a sanitizer report, another
// exception) is a finding. Build: see tests/fuzz/run.sh, or by hand
//   clang++-14 -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -Iengine/include
//     tests/fuzz/fuzz_bsp.cpp engine/src/scene_files/*.cpp engine/src/scene.cpp -lassimp -lzip -ltbb

#include <agglo/core/error.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene_files/bsp.hpp>
#include <agglo/scene_files/pk3.hpp>

#include <cstddef>
#include <cstdint>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::span<const std::uint8_t> bytes(data, size);
    try {
        (void)agglo::load_bsp(bytes, "fuzz.bsp");
    } catch (const agglo::InputError&) {}
    // Inputs starting like a zip also exercise the .pk3 reader and the level inside it.
    if (size >= 4 && data[0] == 'P' && data[1] == 'K') {
        try {
            (void)agglo::load_bsp(agglo::read_pk3_map_bytes(bytes, "maps/fuzz.bsp", "fuzz.pk3"),
                                  "fuzz.pk3:maps/fuzz.bsp");
        } catch (const agglo::InputError&) {}
    }
    return 0;
}
