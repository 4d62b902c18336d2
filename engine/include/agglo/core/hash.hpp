#pragma once
// The one hash of the project: trees, images, scenes and test data.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace agglo {

/// 64-bit FNV-1a (Fowler, Noll, Vo), fed byte by byte in order. Integers go in as their
/// little-endian bytes and floating-point values as the bytes of their bit pattern, so a hash is
/// the same on every platform, build and run. O(1) per byte; a value type, not shared.
class Fnv1a64 {
public:
    Fnv1a64& add_byte(std::uint8_t byte) {
        state_ = (state_ ^ byte) * prime;
        return *this;
    }
    Fnv1a64& add_bytes(std::span<const std::uint8_t> bytes) {
        for (const std::uint8_t b : bytes) add_byte(b);
        return *this;
    }
    Fnv1a64& add(std::uint64_t value) {
        for (int i = 0; i < 8; ++i) add_byte(static_cast<std::uint8_t>(value >> (8 * i)));
        return *this;
    }
    Fnv1a64& add(std::uint32_t value) {
        for (int i = 0; i < 4; ++i) add_byte(static_cast<std::uint8_t>(value >> (8 * i)));
        return *this;
    }
    Fnv1a64& add(double value) { return add(std::bit_cast<std::uint64_t>(value)); }
    Fnv1a64& add(float value) { return add(std::bit_cast<std::uint32_t>(value)); }

    [[nodiscard]] std::uint64_t value() const { return state_; }

private:
    static constexpr std::uint64_t offset_basis = 0xcbf29ce484222325ull;
    static constexpr std::uint64_t prime = 0x100000001b3ull;
    std::uint64_t state_ = offset_basis;
};

} // namespace agglo
