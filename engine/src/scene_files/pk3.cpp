// Quake III .pk3 packs: plain zip archives (PKWARE APPNOTE), read with libzip. Only the
// entry asked for is decompressed, in bounded chunks, and libzip checks its CRC-32.

#include "file_bytes.hpp"

#include <agglo/core/error.hpp>
#include <agglo/scene_files/pk3.hpp>

#include <zip.h>

#include <algorithm>
#include <memory>

namespace agglo {

namespace {

struct ArchiveCloser {
    void operator()(zip_t* archive) const { zip_discard(archive); } // read-only: nothing to write back
};
struct EntryCloser {
    void operator()(zip_file_t* entry) const { zip_fclose(entry); }
};
using Archive = std::unique_ptr<zip_t, ArchiveCloser>;
using Entry = std::unique_ptr<zip_file_t, EntryCloser>;

std::string zip_error_text(int code) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    std::string text = zip_error_strerror(&error);
    zip_error_fini(&error);
    return text;
}

Archive open_archive_file(const std::filesystem::path& path) {
    scene_files::check_readable_file(path);
    int code = 0;
    zip_t* archive = zip_open(path.c_str(), ZIP_RDONLY, &code);
    if (!archive) throw InputError(path.string() + ": cannot open as a zip archive: " + zip_error_text(code));
    return Archive(archive);
}

Archive open_archive_bytes(std::span<const std::uint8_t> bytes, const std::string& name) {
    zip_error_t error;
    zip_error_init(&error);
    zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
    if (!source) {
        const std::string text = zip_error_strerror(&error);
        zip_error_fini(&error);
        throw InputError(name + ": cannot open as a zip archive: " + text);
    }
    zip_t* archive = zip_open_from_source(source, ZIP_RDONLY, &error);
    if (!archive) {
        zip_source_free(source); // on failure the source stays ours
        const std::string text = zip_error_strerror(&error);
        zip_error_fini(&error);
        throw InputError(name + ": cannot open as a zip archive: " + text);
    }
    zip_error_fini(&error);
    return Archive(archive);
}

bool is_map_entry(std::string_view entry) {
    auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
    std::string text(entry);
    std::transform(text.begin(), text.end(), text.begin(), lower);
    return text.starts_with("maps/") && text.ends_with(".bsp") && text.find('/', 5) == std::string::npos;
}

std::vector<std::string> map_entries(zip_t* archive) {
    std::vector<std::string> maps;
    const zip_int64_t entries = zip_get_num_entries(archive, 0);
    for (zip_int64_t i = 0; i < entries; ++i)
        if (const char* entry = zip_get_name(archive, zip_uint64_t(i), ZIP_FL_ENC_GUESS); entry && is_map_entry(entry))
            maps.emplace_back(entry);
    std::sort(maps.begin(), maps.end());
    return maps;
}

std::vector<std::uint8_t> read_entry(zip_t* archive, std::string_view map_path, const std::string& name) {
    const std::string wanted(map_path);
    const zip_int64_t index = zip_name_locate(archive, wanted.c_str(), ZIP_FL_NOCASE | ZIP_FL_ENC_GUESS);
    if (index < 0) {
        const std::vector<std::string> maps = map_entries(archive);
        std::string known;
        for (std::size_t i = 0; i < maps.size() && i < 8; ++i) known += (i ? ", " : "") + maps[i];
        if (maps.size() > 8) known += ", ... (" + std::to_string(maps.size()) + " maps)";
        throw InputError(name + ": no entry '" + wanted + "' (" +
                         (maps.empty() ? std::string("the archive has no maps/*.bsp") : "it has " + known) + ")");
    }
    zip_stat_t stat;
    zip_stat_init(&stat);
    if (zip_stat_index(archive, zip_uint64_t(index), 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE))
        throw InputError(name + ": entry '" + wanted + "': no size in the directory: " + zip_strerror(archive));
    if (stat.size > max_pk3_entry_bytes)
        throw InputError(name + ": entry '" + wanted + "': " + std::to_string(stat.size) +
                         " bytes, more than the limit of " + std::to_string(max_pk3_entry_bytes));
    const Entry entry(zip_fopen_index(archive, zip_uint64_t(index), 0));
    if (!entry) throw InputError(name + ": entry '" + wanted + "': cannot open: " + zip_strerror(archive));
    // Grown as data arrives rather than sized by the directory's claim, so a lying directory
    // costs no more memory than the data really decompressed.
    std::vector<std::uint8_t> bytes;
    constexpr std::size_t chunk = 1u << 20;
    for (;;) {
        const std::size_t at = bytes.size();
        bytes.resize(at + chunk);
        const zip_int64_t got = zip_fread(entry.get(), bytes.data() + at, chunk);
        if (got < 0) throw InputError(name + ": entry '" + wanted + "': damaged: " + zip_file_strerror(entry.get()));
        bytes.resize(at + std::size_t(got));
        if (got == 0) break;
        if (bytes.size() > stat.size)
            throw InputError(name + ": entry '" + wanted + "': more data than the " + std::to_string(stat.size) +
                             " bytes the directory states");
    }
    if (bytes.size() != stat.size)
        throw InputError(name + ": entry '" + wanted + "': " + std::to_string(bytes.size()) + " bytes instead of " +
                         std::to_string(stat.size));
    return bytes;
}

} // namespace

std::vector<std::uint8_t> read_pk3_map(const std::filesystem::path& pk3_path, std::string_view map_path) {
    const Archive archive = open_archive_file(pk3_path);
    return read_entry(archive.get(), map_path, pk3_path.string());
}

std::vector<std::uint8_t> read_pk3_map_bytes(std::span<const std::uint8_t> pk3, std::string_view map_path,
                                             const std::string& name) {
    const Archive archive = open_archive_bytes(pk3, name);
    return read_entry(archive.get(), map_path, name);
}

std::vector<std::string> list_pk3_maps(const std::filesystem::path& pk3_path) {
    const Archive archive = open_archive_file(pk3_path);
    return map_entries(archive.get());
}

} // namespace agglo
