// agglo: command-line front end of the agglo engine. Exit codes: 0 success, 2 bad usage or
// bad input (one "agglo: error: ..." line on stderr), 1 an internal error (a bug in agglo).

#include "commands.hpp"

#include <agglo/config.hpp>
#include <agglo/core/error.hpp>

#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

namespace {

constexpr const char* main_usage =
    "Usage: agglo COMMAND [ARGS...]\n"
    "\n"
    "Exact greedy agglomerative clustering (Walter et al., RT 2008).\n"
    "\n"
    "Commands:\n"
    "  build SCENE      build a BVH over a triangle scene (generated or a file) and report its quality\n"
    "  cluster FILE     cluster the points of a CSV file, write a SciPy linkage matrix\n"
    "  render SCENE     ray cast a scene through a BVH, write a PNG, report rays per second\n"
    "  lightcuts SCENE  render with many lights through a light tree (Lightcuts), measure cut size and error\n"
    "  scenes fetch|list  download real scenes (Debian packages) into a cache, list them\n"
    "  time [SCENE...]  time every builder on 1, 2 and 4 threads, with its error against the greedy tree\n"
    "\n"
    "Run 'agglo COMMAND --help' for the options of a command, 'agglo --version' for the version.\n";

int report_error(const char* kind, const std::exception& error, int exit_code) {
    std::fprintf(stderr, "agglo: %s: %s\n", kind, error.what());
    return exit_code;
}

int dispatch(const std::vector<std::string>& words) {
    if (words.empty()) throw agglo::InputError("missing command (see 'agglo --help')");
    const std::string& command = words.front();
    const std::vector<std::string> rest(words.begin() + 1, words.end());
    if (command == "-h" || command == "--help" || command == "help") {
        std::fputs(main_usage, stdout);
        return 0;
    }
    if (command == "--version") {
        std::printf("agglo %s\n", AGGLO_VERSION_STRING);
        return 0;
    }
    if (command == "build") return agglo::app::run_build(rest);
    if (command == "cluster") return agglo::app::run_cluster(rest);
    if (command == "render") return agglo::app::run_render(rest);
    if (command == "lightcuts") return agglo::app::run_lightcuts(rest);
    if (command == "scenes") return agglo::app::run_scenes(rest);
    if (command == "time") return agglo::app::run_time(rest);
    throw agglo::InputError("unknown command '" + command +
                            "' (expected build, cluster, lightcuts, render, scenes or time; see 'agglo --help')");
}

} // namespace

int main(int argc, char** argv) {
    try {
        return dispatch(std::vector<std::string>(argv + 1, argv + argc));
    } catch (const agglo::InputError& error) {
        return report_error("error", error, 2);
    } catch (const agglo::MemoryError& error) {
        return report_error("error", error, 2);
    } catch (const std::exception& error) {
        return report_error("internal error", error, 1);
    }
}
