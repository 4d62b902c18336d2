#pragma once
// The one scratch folder of the tests that write files: per process (ctest runs test cases as
// separate processes at once), removed with everything in it at the end of the test case, even
// when a REQUIRE leaves it early.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace agglo::test {

struct TempFolder {
    std::filesystem::path path;
    /// `prefix`: the test file's name, so that a leftover folder says where it came from.
    explicit TempFolder(const std::string& prefix)
            : path(std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()))) {
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TempFolder() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;
    std::filesystem::path write(const std::string& name, const std::string& content) const {
        std::ofstream(path / name, std::ios::binary) << content;
        return path / name;
    }
    std::filesystem::path write(const std::string& name, const std::vector<std::uint8_t>& content) const {
        std::ofstream(path / name, std::ios::binary)
            .write(reinterpret_cast<const char*>(content.data()), std::streamsize(content.size()));
        return path / name;
    }
};

} // namespace agglo::test
