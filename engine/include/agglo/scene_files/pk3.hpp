#pragma once
// Quake III .pk3 packs (zip archives), read with libzip. Library agglo::scene_files. Reentrant.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo {

/// Largest .bsp entry read out of a .pk3: real levels are below 50 MiB; a zip entry claiming
/// more is refused before any allocation (zip bombs).
inline constexpr std::size_t max_pk3_entry_bytes = 512u << 20;

/// The bytes of entry `map_path` (e.g. "maps/oa_thor.bsp", matched case-insensitively, as
/// the game does) of the zip archive `pk3_path`, checked against its CRC. Throws InputError
/// naming the archive: not a zip, no such entry (listing the maps it has), an entry larger
/// than max_pk3_entry_bytes, a damaged entry.
[[nodiscard]] std::vector<std::uint8_t> read_pk3_map(const std::filesystem::path& pk3_path, std::string_view map_path);

/// read_pk3_map over an archive held in memory; `name` names it in messages.
[[nodiscard]] std::vector<std::uint8_t> read_pk3_map_bytes(std::span<const std::uint8_t> pk3, std::string_view map_path,
                                                           const std::string& name);

/// Names of the entries maps/*.bsp of a .pk3, sorted (what `agglo scenes list` shows).
[[nodiscard]] std::vector<std::string> list_pk3_maps(const std::filesystem::path& pk3_path);

} // namespace agglo
