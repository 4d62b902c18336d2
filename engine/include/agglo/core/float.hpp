#pragma once
// Floating-point rules every policy shares (CONTRIBUTING.md, "Floating-point rules").

#include <concepts>

namespace agglo {

/// x with a negative zero replaced by +0.0, every other value (NaN included) unchanged: in
/// round-to-nearest, -0.0 + 0.0 is +0.0 and x + 0.0 is x for every other x. Summaries hold no
/// negative zero, so that min and max, which return their first operand when both compare equal,
/// give the same bits whatever the order of their operands (CONTRIBUTING.md, "Signed zeros").
template <std::floating_point T>
[[nodiscard]] constexpr T without_negative_zero(T x) {
    return x + T(0);
}

} // namespace agglo
