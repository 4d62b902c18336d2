#include <agglo/core/error.hpp>

#include <cstdio>
#include <limits>

#include <unistd.h>

namespace agglo {

namespace {

std::string gibibytes(double bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f GiB", bytes / double(std::uint64_t(1) << 30));
    return text;
}

} // namespace

std::uint64_t physical_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page_size = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page_size <= 0) return 0;
    return std::uint64_t(pages) * std::uint64_t(page_size);
}

void check_fits_in_memory(std::size_t count, std::size_t value_size, std::string_view what, std::string_view advice) {
    const std::uint64_t memory = physical_memory_bytes();
    const bool overflows = value_size != 0 && count > std::numeric_limits<std::size_t>::max() / value_size;
    if (memory == 0 || (!overflows && count * value_size <= memory)) return;
    std::string message = std::string(what) + " needs " + gibibytes(double(count) * double(value_size)) +
                          "; this machine has " + gibibytes(double(memory)) + " of memory";
    if (!advice.empty()) message += ". " + std::string(advice);
    throw MemoryError(message);
}

} // namespace agglo
