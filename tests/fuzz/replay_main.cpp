// Replays files through a libFuzzer entry point without libFuzzer: each argument is a file or a
// folder of files (tests/fuzz/regressions/<target>/). Built with the normal compiler into the
// ctest suite, so every input the fuzzers ever crashed on stays a regression test.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

void replay(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    std::printf("replay %s (%zu bytes)\n", file.string().c_str(), bytes.size());
    std::fflush(stdout);
    (void)LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

} // namespace

int main(int argc, char** argv) {
    std::size_t files = 0;
    for (int i = 1; i < argc; ++i) {
        const std::filesystem::path path = argv[i];
        if (std::filesystem::is_directory(path)) {
            std::vector<std::filesystem::path> sorted;
            for (const auto& entry : std::filesystem::directory_iterator(path))
                if (entry.is_regular_file()) sorted.push_back(entry.path());
            std::sort(sorted.begin(), sorted.end());
            for (const auto& file : sorted) replay(file), ++files;
        } else {
            replay(path);
            ++files;
        }
    }
    std::printf("%zu inputs replayed, no failure\n", files);
    return files > 0 ? 0 : 1;
}
