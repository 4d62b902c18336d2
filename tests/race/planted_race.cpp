// A deliberately racy program on agglo's parallel patterns layer: the proof that the race check
// (tests/race/run.sh) can fail. Built like race_check (-fsanitize=thread
// -DAGGLO_PARALLEL_STD_THREADS); under TSan every variant must print
// "WARNING: ThreadSanitizer: data race" and exit non-zero (run.sh sets TSAN_OPTIONS exitcode=66).
//
// Usage: planted_race counter|slot|publish
//   counter  parallel::for_chunks chunks increment one plain shared int
//   slot     a builder-like merge phase with an off-by-one id: pair k writes output slot k / 2,
//            so two chunks write the same std::vector element (the bug the disjoint merge
//            ranges of ParallelLocallyOrderedBuilder's parts rule out)
//   publish  a lock-free list pushed and read with memory_order_relaxed, so the plain payload
//            written before the push is read without a happens-before edge (what release /
//            acquire would order)
// Without TSan the program may well exit 0; it is only meaningful under -fsanitize=thread.

#include <agglo/core/parallel.hpp>

#ifndef AGGLO_PARALLEL_STD_THREADS
#error "planted_race must be built with -DAGGLO_PARALLEL_STD_THREADS (TSan cannot see into TBB)"
#endif

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

namespace {

using agglo::parallel::Schedule;
namespace parallel = agglo::parallel;

/// Keeps a chunk busy long enough that chunks of different workers overlap in time: TSan only
/// reports races between accesses that actually ran unordered by happens-before.
void busy(std::uint64_t n) {
    volatile std::uint64_t sink = 0;
    for (std::uint64_t i = 0; i < n; ++i) sink = sink + i;
}

int counter_race() {
    int shared = 0; // plain int, no synchronisation: the planted race
    for (int repeat = 0; repeat < 20; ++repeat)
        parallel::for_chunks(0, 64, Schedule{1, 17u + unsigned(repeat)}, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                busy(2000);
                ++shared;
            }
        });
    std::printf("planted_race counter: shared = %d (expected %d)\n", shared, 20 * 64);
    return 0;
}

int slot_race() {
    struct Node {
        std::uint32_t left, right;
        double height;
    };
    const std::size_t pairs = 256;
    std::vector<Node> nodes(pairs);
    for (int repeat = 0; repeat < 20; ++repeat)
        parallel::for_chunks(0, pairs, Schedule{1, 29u + unsigned(repeat)}, [&](std::size_t b, std::size_t e) {
            for (std::size_t k = b; k < e; ++k) {
                busy(1000);
                const std::size_t id = k / 2; // BUG: should be k; pairs 2j and 2j+1 collide
                nodes[id] = {std::uint32_t(2 * k), std::uint32_t(2 * k + 1), double(k)};
            }
        });
    std::printf("planted_race slot: nodes[0].left = %u\n", nodes[0].left);
    return 0;
}

int publish_race() {
    constexpr std::uint32_t none = 0xffffffffu;
    const std::size_t n = 512;
    std::vector<std::uint32_t> payload(n, 0), next(n, none);
    std::atomic<std::uint32_t> head{none};
    std::atomic<std::uint64_t> seen{0};
    // Writers push x after writing payload[x]; the invoke'd reader walks the list concurrently.
    parallel::invoke(
        [&] {
            parallel::for_chunks(0, n, Schedule{4, 5}, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) {
                    const auto x = static_cast<std::uint32_t>(i);
                    payload[x] = x + 1; // plain write, should be published by a release
                    std::uint32_t old = head.load(std::memory_order_relaxed);
                    do next[x] = old;
                    while (!head.compare_exchange_weak(old, x, std::memory_order_relaxed, std::memory_order_relaxed));
                }
            });
        },
        [&] {
            // Sweep until every entry has been seen on the list, so the reads of the payload
            // certainly overlap the pushes.
            for (std::size_t length = 0; length < n;) {
                std::uint64_t sum = 0;
                length = 0;
                for (std::uint32_t w = head.load(std::memory_order_relaxed); w != none; w = next[w], ++length)
                    sum += payload[w];
                seen.store(sum, std::memory_order_relaxed);
                std::this_thread::yield();
            }
        });
    std::printf("planted_race publish: seen = %llu\n", static_cast<unsigned long long>(seen.load()));
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    parallel::std_thread_count() = 4;
    const char* which = argc > 1 ? argv[1] : "counter";
    if (std::strcmp(which, "counter") == 0) return counter_race();
    if (std::strcmp(which, "slot") == 0) return slot_race();
    if (std::strcmp(which, "publish") == 0) return publish_race();
    std::fprintf(stderr, "usage: planted_race counter|slot|publish\n");
    return 2;
}
