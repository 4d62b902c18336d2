// `agglo scenes fetch|list`: real test scenes from Debian packages, kept in a cache folder.
// fetch runs apt-get download and dpkg-deb -x (Debian's own tools: the packages are signed
// through apt, and nothing is downloaded from elsewhere); list loads every cached scene.

#include "cli.hpp"
#include "commands.hpp"

#include <agglo/core/error.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene_files/pk3.hpp>
#include <agglo/scene_files/spec.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace agglo::app {

namespace {

namespace fs = std::filesystem;

const std::array<cli::OptionSpec, 2> scenes_options{{
    {"ACTION", "",
     "fetch: download libcgal-demo (CGAL's data meshes, .off) and openarena-088-data (OpenArena levels, .pk3) with "
     "apt-get download, unpack them into the cache (a package already downloaded there is not fetched again)\n"
     "list: print every cached scene spec with its triangle count and load time; a scene that fails to load is "
     "listed with its error",
     "Actions", "", "fetch|list"},
    {"--cache", "DIR", "the cache folder (default $XDG_CACHE_HOME/agglo/scenes, else ~/.cache/agglo/scenes)",
     "Options"},
}};

/// The Debian packages fetched, and where their scenes lie once unpacked.
constexpr const char* cgal_package = "libcgal-demo";
constexpr const char* cgal_data_archive = "usr/share/doc/libcgal-dev/data.tar.gz";
constexpr const char* openarena_package = "openarena-088-data";
constexpr const char* openarena_pack_dir = "usr/share/games/openarena/baseoa";

fs::path default_cache() {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "agglo" / "scenes";
    if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "agglo" / "scenes";
    throw InputError("no cache folder: neither XDG_CACHE_HOME nor HOME is set (use --cache DIR)");
}

/// Runs `argv` in `directory` without a shell (no quoting of paths needed), waits for it.
void run_tool(const std::vector<std::string>& argv, const fs::path& directory) {
    std::string shown;
    for (const std::string& word : argv) shown += (shown.empty() ? "" : " ") + word;
    std::printf("agglo scenes: %s\n", shown.c_str());
    std::fflush(stdout);
    const pid_t child = fork();
    if (child < 0) throw InputError("cannot start '" + shown + "': fork failed");
    if (child == 0) {
        std::vector<char*> words;
        for (const std::string& word : argv) words.push_back(const_cast<char*>(word.c_str()));
        words.push_back(nullptr);
        if (chdir(directory.c_str()) == 0) execvp(words[0], words.data());
        _exit(127);
    }
    int status = 0;
    if (waitpid(child, &status, 0) != child) throw InputError("'" + shown + "': lost the child process");
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw InputError(
            "'" + shown + "' failed (" +
            (WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status)) : "killed by a signal") +
            (WIFEXITED(status) && WEXITSTATUS(status) == 127 ? ": not installed?" : "") + ")");
}

/// The .deb of `package` in `folder` (downloading it first when none is there).
fs::path fetch_package(const std::string& package, const fs::path& folder) {
    auto find = [&]() -> fs::path {
        for (const fs::directory_entry& entry : fs::directory_iterator(folder))
            if (const std::string file = entry.path().filename().string();
                file.starts_with(package + "_") && file.ends_with(".deb"))
                return entry.path();
        return {};
    };
    if (fs::path deb = find(); !deb.empty()) return deb;
    run_tool({"apt-get", "download", package}, folder);
    if (fs::path deb = find(); !deb.empty()) return deb;
    throw InputError("apt-get download " + package + " left no " + package + "_*.deb in " + folder.string());
}

int fetch(const fs::path& cache) {
    const fs::path debs = cache / "debs", unpacked = cache / "unpacked";
    fs::create_directories(debs);
    const fs::path cgal_deb = fetch_package(cgal_package, debs);
    const fs::path openarena_deb = fetch_package(openarena_package, debs);

    fs::remove_all(unpacked);
    fs::create_directories(unpacked);
    run_tool({"dpkg-deb", "-x", fs::absolute(cgal_deb).string(), "."}, unpacked);
    fs::create_directories(cache / "cgal");
    run_tool({"tar", "-xzf", fs::absolute(unpacked / cgal_data_archive).string(), "data/meshes"}, cache / "cgal");
    run_tool({"dpkg-deb", "-x", fs::absolute(openarena_deb).string(), "."}, unpacked);
    fs::create_directories(cache / "openarena");
    for (const fs::directory_entry& entry : fs::directory_iterator(unpacked / openarena_pack_dir))
        if (entry.path().extension() == ".pk3") fs::rename(entry.path(), cache / "openarena" / entry.path().filename());
    fs::remove_all(unpacked);
    std::printf("agglo scenes: cached in %s (see 'agglo scenes list --cache %s')\n", cache.string().c_str(),
                cache.string().c_str());
    return 0;
}

/// Files of `folder` with extension `extension`, sorted (none when the folder is missing).
std::vector<fs::path> files_with_extension(const fs::path& folder, std::string_view extension) {
    std::vector<fs::path> files;
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) return files;
    for (const fs::directory_entry& entry : fs::directory_iterator(folder))
        if (entry.is_regular_file() && entry.path().extension() == extension) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

/// Loads `spec` and prints "TRIANGLES  LOAD_MS  SPEC"; a scene that fails to load is listed
/// with its error instead, so one bad file does not hide the others.
void list_one(const std::string& spec) {
    const auto start = std::chrono::steady_clock::now();
    try {
        const Scene scene = load_scene(spec);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        std::printf("%10zu %9.1f  %s\n", scene.triangles.size(), ms, spec.c_str());
    } catch (const InputError& error) {
        std::printf("%10s %9s  %s  (cannot load: %s)\n", "-", "-", spec.c_str(), error.what());
    }
    std::fflush(stdout);
}

int list(const fs::path& cache) {
    const std::vector<fs::path> meshes = files_with_extension(cache / "cgal" / "data" / "meshes", ".off");
    const std::vector<fs::path> packs = files_with_extension(cache / "openarena", ".pk3");
    if (meshes.empty() && packs.empty())
        throw InputError(cache.string() + ": no cached scenes (run 'agglo scenes fetch --cache " + cache.string() +
                         "')");
    std::printf("%10s %9s  %s\n", "triangles", "load ms", "scene");
    for (const fs::path& mesh : meshes) list_one(mesh.string());
    for (const fs::path& pack : packs)
        for (const std::string& map : list_pk3_maps(pack)) list_one(pack.string() + ":" + map);
    return 0;
}

int run_scenes(const cli::Arguments& arguments) {
    const std::string& action = arguments.positionals[0];
    if (action != "fetch" && action != "list")
        throw InputError("unknown action '" + action + "' (expected fetch or list; see 'agglo scenes --help')");
    const std::optional<std::string> cache_option = arguments.value("--cache");
    const fs::path cache = cache_option ? fs::path(*cache_option) : default_cache();
    try {
        return action == "fetch" ? fetch(cache) : list(cache);
    } catch (const fs::filesystem_error& error) {
        throw InputError(std::string("cache ") + cache.string() + ": " + error.what());
    }
}

} // namespace

const cli::Command& scenes_command() {
    static const cli::Command command{
        "scenes",
        R"(Real scenes for 'agglo build', 'render', 'lightcuts' and 'time', from Debian packages: fetch needs
apt-get, dpkg-deb, tar and the network once; list and the scenes themselves need neither.
)",
        "download real scenes (Debian packages) into a cache, list them",
        {scenes_options.begin(), scenes_options.end()},
        "",
        R"(  agglo scenes fetch
  agglo scenes list
  agglo build ~/.cache/agglo/scenes/openarena/pak6-patch088.pk3:maps/oa_thor.bsp)",
        run_scenes};
    return command;
}

} // namespace agglo::app
