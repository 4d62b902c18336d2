// Whole-file reads shared by the scene loaders (see file_bytes.hpp).

#include "file_bytes.hpp"

#include <agglo/core/error.hpp>

#include <cerrno>
#include <fstream>
#include <system_error>

namespace agglo::scene_files {

namespace {

InputError cannot_open(const std::filesystem::path& path, int error) {
    return InputError(path.string() +
                      ": cannot open: " + (error != 0 ? std::generic_category().message(error) : "unknown reason"));
}

} // namespace

void check_readable_file(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw InputError(path.string() + ": cannot read: is a directory");
    errno = 0;
    std::ifstream file(path, std::ios::binary);
    if (!file) throw cannot_open(path, errno);
}

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path) {
    check_readable_file(path);
    errno = 0;
    std::ifstream file(path, std::ios::binary);
    if (!file) throw cannot_open(path, errno);
    file.seekg(0, std::ios::end);
    const std::streamoff size = file.tellg();
    if (size < 0) throw InputError(path.string() + ": cannot read: not a regular file");
    if (std::uintmax_t(size) > max_file_bytes)
        throw InputError(path.string() + ": " + std::to_string(size) + " bytes, more than the limit of " +
                         std::to_string(max_file_bytes));
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    file.seekg(0, std::ios::beg);
    file.read(reinterpret_cast<char*>(bytes.data()), size);
    if (file.gcount() != size) throw InputError(path.string() + ": cannot read: the file shrank while it was read");
    return bytes;
}

std::string lower_extension(const std::filesystem::path& path) {
    std::string extension = path.extension().string();
    if (!extension.empty()) extension.erase(0, 1);
    for (char& c : extension)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    return extension;
}

} // namespace agglo::scene_files
