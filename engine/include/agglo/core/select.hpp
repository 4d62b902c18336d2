#pragma once
// Selection of the n-th element, for the median cuts of the k-d tree.

#include <algorithm>
#include <bit>
#include <cstddef>
#include <utility>

namespace agglo {

/// std::nth_element's contract on [first, last) -- *nth is the element a sort would put there,
/// none before it is greater, none after it is less -- by quickselect with a branch-free Lomuto
/// partition: a median cut's comparisons are coin flips, which a branch mispredicts half the
/// time. The pivot is the median of three, or Tukey's ninther above 128 elements, since keys
/// often come in runs. Falls back to std::nth_element after 2 log2(n) rounds, so O(n) in the
/// worst case as well; `less` must be a strict weak order (distinct keys partition best).
/// Deterministic: the same input gives the same arrangement. Not thread-safe on one range.
template <class Record, class Less>
void select_nth(Record* first, Record* nth, Record* last, Less less) {
    auto median_of_3 = [&](Record* a, Record* b, Record* c) { // sorts the three, the median into *b
        if (less(*b, *a)) std::swap(*a, *b);
        if (less(*c, *b)) std::swap(*b, *c);
        if (less(*b, *a)) std::swap(*a, *b);
    };
    for (int budget = 2 * int(std::bit_width(std::size_t(last - first))); budget > 0 && last - first > 8; --budget) {
        const std::ptrdiff_t n = last - first, step = n / 8;
        Record* const middle = first + n / 2;
        if (n > 128) {
            median_of_3(first, first + step, first + 2 * step);
            median_of_3(middle - step, middle, middle + step);
            median_of_3(last - 1 - 2 * step, last - 1 - step, last - 1);
            median_of_3(first + step, middle, last - 1 - step);
        } else {
            median_of_3(first, middle, last - 1);
        }
        std::swap(*first, *middle);
        const Record pivot = *first;
        // [first + 1, smaller) holds the records below the pivot, [smaller, p) the others.
        Record* smaller = first + 1;
        for (Record* p = first + 1; p < last; ++p) {
            const bool below = less(*p, pivot); // before the copy: no store-to-load stall
            const Record record = *p;
            *p = *smaller;
            *smaller = record;
            smaller += below;
        }
        Record* const at = smaller - 1;
        std::swap(*first, *at);
        if (at == nth) return;
        if (nth < at) last = at;
        else first = at + 1;
    }
    std::nth_element(first, nth, last, less);
}

} // namespace agglo
