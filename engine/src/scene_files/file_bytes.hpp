#pragma once
// Reading a whole scene file into memory, with the error messages every loader shares.
// Internal to agglo_scene_files.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace agglo::scene_files {

/// Largest file read into memory whole (a .bsp level): real levels are below 50 MiB.
inline constexpr std::uintmax_t max_file_bytes = 1ull << 30;

/// The bytes of `path`. Throws InputError "PATH: cannot open: REASON" (missing, unreadable),
/// "PATH: cannot read: is a directory", or "PATH: N bytes, more than the limit of M".
[[nodiscard]] std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path);

/// Throws the first two errors of read_file_bytes without reading: for files a library opens.
void check_readable_file(const std::filesystem::path& path);

/// The extension of `path` in lower case without the dot ("OBJ" -> "obj"; "" when none).
[[nodiscard]] std::string lower_extension(const std::filesystem::path& path);

} // namespace agglo::scene_files
