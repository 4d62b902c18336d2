#pragma once
// The small command-line parser every agglo subcommand shares (no external CLI library).

#include <cstddef>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo::cli {

/// One option a subcommand accepts: `name` with its dashes ("--builder"); a non-empty
/// `value_name` means it takes a value ("--builder heap" or "--builder=heap"), else it is a flag.
/// `help` is its description (wrapped by option_help) and `group` the heading it is listed under.
struct OptionSpec {
    std::string_view name;
    std::string_view value_name;
    std::string_view help = {};
    std::string_view group = {};
};

/// The option groups of a command, one after another, as one table for parse.
[[nodiscard]] std::vector<OptionSpec> options_of(std::initializer_list<std::span<const OptionSpec>> groups);

/// The help lines of `options`: a "GROUP:" heading wherever the group changes, then per option
/// "  --name VALUE" and its help, wrapped at 100 columns.
[[nodiscard]] std::string option_help(std::span<const OptionSpec> options);

/// What a subcommand was given. Options appear at most once; `help` is set when -h or --help
/// appeared anywhere, in which case nothing else was checked.
struct Arguments {
    std::vector<std::string> positionals;
    std::map<std::string, std::string, std::less<>> values;
    std::set<std::string, std::less<>> flags;
    bool help = false;

    [[nodiscard]] std::optional<std::string> value(std::string_view option) const;
    [[nodiscard]] bool flag(std::string_view option) const { return flags.contains(option); }
};

/// Parses `args`, the words after the subcommand `command` ("agglo build"), against `options`,
/// expecting exactly `positional_names.size()` positional arguments ("--" ends the options), or
/// any number from size() - 1 on when the last name ends in "..." ("SCENE...").
/// Throws InputError, pointing at "COMMAND --help", for an unknown option, a missing value, a
/// repeated option, a missing or an unexpected positional argument.
[[nodiscard]] Arguments parse(std::string_view command, std::span<const std::string> args,
                              std::span<const OptionSpec> options, std::span<const std::string_view> positional_names);

/// The value of a required option, or an InputError naming it.
[[nodiscard]] std::string required_value(std::string_view command, const Arguments& arguments, std::string_view option);

/// `text` as an integer in [1, max], or an InputError naming the option and the bad value.
[[nodiscard]] int positive_int(std::string_view option, std::string_view text, int max);

/// `text` as a number in [low, high], or an InputError naming the option and the bad value.
[[nodiscard]] double number_in(std::string_view option, std::string_view text, double low, double high);

/// The comma-separated items of `text`, empty ones included ("a,,b" -> a, "", b).
[[nodiscard]] std::vector<std::string_view> split_list(std::string_view text);

/// `text` as a comma-separated list of integers in [1, max] ("1,2,4"), sorted, each once; an
/// InputError naming the option, the list and the bad item otherwise.
[[nodiscard]] std::vector<int> positive_int_list(std::string_view option, std::string_view text, int max);

/// The most threads a command's arena may have (--threads).
inline constexpr int max_threads = 1024;

/// --threads N (1 to 1024; default 1): the threads of the arena a command runs in.
[[nodiscard]] inline int thread_count(const Arguments& arguments) {
    return positive_int("--threads", arguments.value("--threads").value_or("1"), max_threads);
}

} // namespace agglo::cli
