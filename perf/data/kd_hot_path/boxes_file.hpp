#pragma once
// The .boxes files that dump_boxes.cpp writes (float x 6 per triangle, native byte order), read
// back by the header-only A/B programs (ab_bench.cpp, part_numbering/counters.cpp).
#include <agglo/core/box.hpp>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

inline std::vector<agglo::Box> read_boxes(const char* path) {
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<agglo::Box> boxes(bytes.size() / sizeof(agglo::Box));
    std::copy(bytes.begin(), bytes.begin() + std::ptrdiff_t(boxes.size() * sizeof(agglo::Box)),
              reinterpret_cast<char*>(boxes.data()));
    return boxes;
}
