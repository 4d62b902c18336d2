#pragma once
// The random boxes whose build peak_memory.cpp measures, in one place so that its header-only
// twin (data/part_numbering/peak_ab.cpp, which compiles against any commit) builds the same.
#include <agglo/core/box.hpp>
#include <agglo/core/random.hpp>

#include <cstddef>
#include <vector>

inline std::vector<agglo::Box> peak_memory_boxes(std::size_t n) {
    std::vector<agglo::Box> boxes(n);
    agglo::SplitMix64 random(1);
    auto next = [&] { return random.uniform_float(); };
    for (agglo::Box& b : boxes) {
        for (int k = 0; k < 3; ++k) b.lower[k] = next();
        for (int k = 0; k < 3; ++k) b.upper[k] = b.lower[k] + 0.005f * next();
    }
    return boxes;
}
