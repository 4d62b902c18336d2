// agglo: command-line front end of the agglo engine. Exit codes: 0 success, 2 bad usage or
// bad input (one "agglo: error: ..." line on stderr), 1 an internal error (a bug in agglo).

#include "commands.hpp"

#include <agglo/config.hpp>
#include <agglo/core/error.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace {

/// 'agglo --help': every command of all_commands, with its positionals and its summary.
std::string main_usage() {
    std::string text = "Usage: agglo COMMAND [ARGS...]\n"
                       "\n"
                       "Exact greedy agglomerative clustering (Walter et al., RT 2008).\n"
                       "\n"
                       "Commands:\n";
    for (const agglo::cli::Command* command : agglo::app::all_commands()) {
        std::string line = "  " + std::string(command->name) + " " + agglo::cli::positional_synopsis(*command);
        line.append(line.size() + 2 <= 19 ? 19 - line.size() : 2, ' ');
        text.append(line).append(command->summary).append("\n");
    }
    return text + "\nRun 'agglo COMMAND --help' for the options of a command, 'agglo --version' for the version.\n";
}

/// "build, cluster, ... or time": the commands, for the unknown-command message.
std::string command_names() {
    const auto commands = agglo::app::all_commands();
    std::string names;
    for (std::size_t i = 0; i < commands.size(); ++i)
        names.append(i == 0 ? "" : i + 1 == commands.size() ? " or " : ", ").append(commands[i]->name);
    return names;
}

int report_error(const char* kind, const std::exception& error, int exit_code) {
    std::fprintf(stderr, "agglo: %s: %s\n", kind, error.what());
    return exit_code;
}

int dispatch(const std::vector<std::string>& words) {
    if (words.empty()) throw agglo::InputError("missing command (see 'agglo --help')");
    const std::string& name = words.front();
    if (name == "-h" || name == "--help" || name == "help") {
        std::fputs(main_usage().c_str(), stdout);
        return 0;
    }
    if (name == "--version") {
        std::printf("agglo %s\n", AGGLO_VERSION_STRING);
        return 0;
    }
    const auto commands = agglo::app::all_commands();
    const auto command =
        std::find_if(commands.begin(), commands.end(), [&](const agglo::cli::Command* c) { return c->name == name; });
    if (command == commands.end())
        throw agglo::InputError("unknown command '" + name + "' (expected " + command_names() +
                                "; see 'agglo --help')");
    return agglo::cli::run(**command, std::span(words).subspan(1));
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
