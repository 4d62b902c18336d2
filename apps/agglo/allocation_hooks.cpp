// The replaced global operator new and delete behind AllocationMeter (allocation_meter.hpp):
// plain malloc and free, counting the usable size of each block while a meter runs. Linked into
// the agglo executable only.

#include "allocation_meter.hpp"

#include <malloc.h>

#include <cstdlib>
#include <new>

namespace {

using namespace agglo::app::allocation_detail;

[[maybe_unused]] const bool hooks_installed = [] {
    installed.store(true, std::memory_order_relaxed);
    return true;
}();

void count(void* block, std::ptrdiff_t sign) {
    if (block == nullptr || !counting.load(std::memory_order_relaxed)) return;
    const std::ptrdiff_t bytes = sign * static_cast<std::ptrdiff_t>(malloc_usable_size(block));
    const std::ptrdiff_t now = net_bytes.fetch_add(bytes, std::memory_order_relaxed) + bytes;
    std::ptrdiff_t peak = peak_bytes.load(std::memory_order_relaxed);
    while (now > peak && !peak_bytes.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {}
}

void* allocate(std::size_t size, std::size_t alignment) {
    if (size == 0) size = 1;
    void* block = alignment <= alignof(std::max_align_t)
                      ? std::malloc(size)
                      : std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
    if (block == nullptr) throw std::bad_alloc();
    count(block, 1);
    return block;
}

void release(void* block) noexcept {
    count(block, -1);
    std::free(block);
}

} // namespace

void* operator new(std::size_t size) { return allocate(size, 0); }
void* operator new[](std::size_t size) { return allocate(size, 0); }
void* operator new(std::size_t size, std::align_val_t alignment) { return allocate(size, std::size_t(alignment)); }
void* operator new[](std::size_t size, std::align_val_t alignment) { return allocate(size, std::size_t(alignment)); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
    try {
        return allocate(size, 0);
    } catch (const std::bad_alloc&) {
        return nullptr;
    }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
    try {
        return allocate(size, 0);
    } catch (const std::bad_alloc&) {
        return nullptr;
    }
}
void operator delete(void* block) noexcept { release(block); }
void operator delete[](void* block) noexcept { release(block); }
void operator delete(void* block, std::size_t) noexcept { release(block); }
void operator delete[](void* block, std::size_t) noexcept { release(block); }
void operator delete(void* block, std::align_val_t) noexcept { release(block); }
void operator delete[](void* block, std::align_val_t) noexcept { release(block); }
void operator delete(void* block, std::size_t, std::align_val_t) noexcept { release(block); }
void operator delete[](void* block, std::size_t, std::align_val_t) noexcept { release(block); }
