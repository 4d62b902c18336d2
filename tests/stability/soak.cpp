// agglo_soak: the long randomized stability run (tests/stability/soak.sh runs it).
// Each case is drawn from one 64-bit case seed (printed on failure, replayable with --replay):
// a policy, an input family (the named stiff/degenerate/tie cases of harness.hpp or the
// generators of tests/generators.hpp), an element count, and checks every builder with
// check_case: greedy tree (naive oracle for small N, heap for large), validate(), finite
// heights and summaries, heights = d(children), work within the provable bounds, parallel
// trees bitwise equal at 1, 2, 3 threads. A watchdog aborts with the seed if one case runs
// longer than --hang-seconds (a hang). Exit code 0 only with 0 failures.
//
// Usage: agglo_soak [--cases N] [--seed S] [--hang-seconds T] | --replay CASE_SEED

#include "stability/harness.hpp"

#include <atomic>
#include <charconv>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

using namespace agglo;
using namespace agglo::stability;

namespace {

std::uint64_t mix(std::uint64_t a, std::uint64_t b) { return test::Rng(a * SplitMix64::increment + b).next(); }

struct Tally {
    std::uint64_t cases = 0, tie_heavy = 0, large = 0, builds = 0, failures = 0, elements = 0;
};

/// Runs one case from its seed; returns the problems (empty when every check passed).
std::string run_case(std::uint64_t case_seed, Tally& tally, bool verbose) {
    test::Rng rng(case_seed);
    const std::uint64_t policy = rng.below(9);
    const auto& cases = named_cases();
    // Families: the named cases, then the four generator kinds (tie-heavy: integer grid, duplicates).
    const std::size_t family = rng.below(cases.size() + test::all_set_kinds.size());
    const bool large = rng.below(100) == 0; // 1% of the cases: heap is the oracle
    std::string outcome;
    std::size_t count = 0;
    auto run = [&]<class D>(const char* name) {
        const bool small_only = set_summaries<D>;
        const std::size_t n = small_only ? 1 + rng.below(20) : large ? 500 + rng.below(2500) : 1 + rng.below(100);
        count = n;
        std::vector<typename D::Element> elements;
        std::string family_name;
        bool ties = false;
        if (family < cases.size()) {
            elements = case_elements<D>(cases[family], n, rng.next());
            family_name = cases[family].name;
            ties = std::string(cases[family].group) == "ties" || family_name.find("coincident") != std::string::npos ||
                   family_name.find("near-ties") != std::string::npos ||
                   family_name.find("duplicated") != std::string::npos;
        } else {
            const test::SetKind kind = test::all_set_kinds[family - cases.size()];
            elements = test::make_set<D>(kind, n, rng.next());
            family_name = test::name(kind);
            ties = kind == test::SetKind::integer_grid || kind == test::SetKind::duplicates;
        }
        const CaseResult r = check_case<D>(elements);
        tally.builds += r.runs.size();
        tally.tie_heavy += ties;
        if (verbose)
            for (const Run& b : r.runs)
                std::printf("  %-11s %s %.3f ms depth %zu queries %llu chain %llu visits %llu\n", b.builder.c_str(),
                            b.problem.empty() ? "ok" : b.problem.c_str(), b.seconds * 1e3, b.depth,
                            (unsigned long long)b.stats.best_match_queries, (unsigned long long)b.stats.chain_steps,
                            (unsigned long long)b.stats.nodes_visited);
        if (verbose || !r.ok())
            outcome = std::string(name) + ", " + family_name + ", N = " + std::to_string(n) + ": " +
                      (r.ok() ? "ok" : r.problems());
        if (!r.ok()) outcome = "FAIL " + outcome;
    };
    std::uint64_t k = 0;
    for_each_policy([&]<class D>(const char* name) {
        if (k++ == policy) run.template operator()<D>(name);
    });
    ++tally.cases;
    tally.large += large && count >= 500;
    tally.elements += count;
    return outcome;
}

bool parse(std::string_view text, std::uint64_t& value) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    return ec == std::errc() && end == text.data() + text.size();
}

} // namespace

int main(int argc, char** argv) {
    std::uint64_t cases = 100000, seed = 20261214, hang_seconds = 120, replay = 0;
    bool replaying = false;
    for (int i = 1; i < argc; i += 2) { // flag, value
        const std::string_view arg = argv[i];
        std::uint64_t* target = arg == "--cases"          ? &cases
                                : arg == "--seed"         ? &seed
                                : arg == "--hang-seconds" ? &hang_seconds
                                : arg == "--replay"       ? &replay
                                                          : nullptr;
        replaying |= arg == "--replay";
        if (!target || i + 1 == argc || !parse(argv[i + 1], *target)) {
            std::fprintf(stderr, "usage: agglo_soak [--cases N] [--seed S] [--hang-seconds T] | --replay CASE_SEED\n");
            return 2;
        }
    }
    Tally tally;
    if (replaying) {
        const std::string outcome = run_case(replay, tally, true);
        std::printf("case seed %llu: %s\n", (unsigned long long)replay, outcome.c_str());
        return outcome.starts_with("FAIL") ? 1 : 0;
    }

    // Watchdog: a case that runs past hang_seconds is a hang; report its seed and abort.
    std::atomic<std::uint64_t> current_seed{0}, progress{0};
    std::atomic<bool> done{false};
    std::mutex mutex;
    std::condition_variable wake;
    std::thread watchdog([&] {
        std::uint64_t last = ~0ull;
        std::unique_lock lock(mutex);
        while (!wake.wait_for(lock, std::chrono::seconds(hang_seconds), [&] { return done.load(); })) {
            const std::uint64_t now = progress.load();
            if (now == last) {
                std::printf("HANG: case seed %llu ran over %llu s (replay: agglo_soak --replay %llu)\n",
                            (unsigned long long)current_seed.load(), (unsigned long long)hang_seconds,
                            (unsigned long long)current_seed.load());
                std::fflush(stdout);
                std::_Exit(3);
            }
            last = now;
        }
    });

    std::printf("agglo_soak: %llu cases from seed %llu\n", (unsigned long long)cases, (unsigned long long)seed);
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t i = 0; i < cases; ++i) {
        const std::uint64_t case_seed = mix(seed, i);
        current_seed = case_seed;
        std::string outcome;
        try {
            outcome = run_case(case_seed, tally, false);
        } catch (const std::exception& e) {
            outcome = std::string("FAIL exception outside the builders: ") + e.what();
        }
        progress = i + 1;
        if (outcome.starts_with("FAIL")) {
            ++tally.failures;
            std::printf("case %llu, seed %llu (replay: agglo_soak --replay %llu): %s\n", (unsigned long long)i,
                        (unsigned long long)case_seed, (unsigned long long)case_seed, outcome.c_str());
        }
        if ((i + 1) % 10000 == 0) {
            std::printf("  %llu cases, %llu failures, %.1f s\n", (unsigned long long)(i + 1),
                        (unsigned long long)tally.failures,
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
            std::fflush(stdout);
        }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    done = true;
    wake.notify_all();
    watchdog.join();
    std::printf("agglo_soak: %llu cases (%llu tie-heavy, %llu with N >= 500), %llu builder runs, %llu elements in "
                "all, %llu wrong or failed, 0 hangs, 0 crashes, %.1f s\n",
                (unsigned long long)tally.cases, (unsigned long long)tally.tie_heavy, (unsigned long long)tally.large,
                (unsigned long long)tally.builds, (unsigned long long)tally.elements,
                (unsigned long long)tally.failures, seconds);
    return tally.failures == 0 ? 0 : 1;
}
