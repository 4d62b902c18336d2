#pragma once
// Floating-point rules every policy shares (DESIGN.md, "Floating-point rules").

#include <bit>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace agglo {

/// x with a negative zero replaced by +0.0, every other value (NaN included) unchanged: in
/// round-to-nearest, -0.0 + 0.0 is +0.0 and x + 0.0 is x for every other x. Summaries hold no
/// negative zero, so that min and max, which return their first operand when both compare equal,
/// give the same bits whatever the order of their operands (DESIGN.md, "Signed zeros").
template <std::floating_point T>
[[nodiscard]] constexpr T without_negative_zero(T x) {
    return x + T(0);
}

/// x is an integer below 2^52 in magnitude: then it and its products and sums with other such
/// numbers, while they stay below 2^53, are exact in double (NaN and infinities are not).
[[nodiscard]] inline bool is_small_integer(double x) {
    return std::fabs(x) < 0x1p52 && static_cast<double>(static_cast<std::int64_t>(x)) == x;
}

/// The largest T not above v, for 0 <= v <= the largest finite T: converted, then stepped
/// one ulp down when the conversion rounded up (the bits of a positive float, less one, are
/// the next float towards zero). Branch-free: k-d refits call it once per entry.
template <std::floating_point T>
[[nodiscard]] inline T rounded_down(double v) {
    const T t = static_cast<T>(v);
    if constexpr (sizeof(T) == sizeof(double)) {
        return t; // a double is its own conversion
    } else {
        static_assert(sizeof(T) == sizeof(std::uint32_t));
        return std::bit_cast<T>(std::bit_cast<std::uint32_t>(t) - std::uint32_t(double(t) > v));
    }
}

/// The unsigned integer of x's width whose order is x's order, for x not NaN: a negative x's bits
/// inverted, a positive x's sign bit set, -0.0 mapped as +0.0 (they compare equal). Compared as
/// integers, two keys need no floating-point branch; from_ordered_bits inverts it.
template <std::floating_point T>
[[nodiscard]] constexpr auto ordered_bits(T x) {
    using Bits = std::conditional_t<sizeof(T) == sizeof(std::uint32_t), std::uint32_t, std::uint64_t>;
    static_assert(sizeof(T) == sizeof(Bits), "float or double");
    constexpr Bits sign = Bits(1) << (8 * sizeof(Bits) - 1);
    const Bits bits = std::bit_cast<Bits>(without_negative_zero(x));
    return bits & sign ? Bits(~bits) : Bits(bits | sign);
}
template <std::floating_point T, std::unsigned_integral Bits>
[[nodiscard]] constexpr T from_ordered_bits(Bits ordered) {
    static_assert(sizeof(T) == sizeof(Bits));
    constexpr Bits sign = Bits(1) << (8 * sizeof(Bits) - 1);
    return std::bit_cast<T>(ordered & sign ? Bits(ordered & ~sign) : Bits(~ordered));
}

/// The largest float not above v and the smallest not below it, for any finite double v within
/// float's range: the ends of an interval that must hold v, such as a box around a point
/// computed in double.
[[nodiscard]] inline float float_below(double v) {
    const float f = static_cast<float>(v);
    return double(f) > v ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
[[nodiscard]] inline float float_above(double v) {
    const float f = static_cast<float>(v);
    return double(f) < v ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

} // namespace agglo
