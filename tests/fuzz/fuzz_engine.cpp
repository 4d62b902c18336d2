// libFuzzer target: the engine API on arbitrary element sets. The bytes choose a policy, an
// element count N (0..47) and how the remaining bytes become coordinates: raw float/double bit
// patterns (NaN, Inf, denormals, huge values), small integers (ties), scaled mantissas over the
// whole exponent range, or raw bits with sorted box faces (mostly valid boxes).
// Contract checked: input that a policy's validate() rejects makes every builder throw
// agglo::InputError with the same "element I: field ..." message; valid input gives, from every
// accepting builder, the greedy tree (checked against the naive builder), finite summaries, no
// NaN height, heights = d(children) bit for bit, bitwise-equal parallel trees at 1, 2, 3
// threads and work within the provable bounds (tests/stability/harness.hpp, check_case), and
// the same trees bit for bit when every -0.0 is made +0.0 (check_zero_signs). Every
// height must be finite: the box metrics measure in double, and coordinates beyond a metric's
// range (double boxes past 2^508 or 2^340, double points past 2^480 or 2^300) are an InputError.

#include "stability/harness.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using namespace agglo;
using namespace agglo::stability;

[[noreturn]] void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz_engine: %s\n", what.c_str());
    std::abort();
}

/// Reads coordinates from the fuzzer's bytes, zero once they run out.
class ByteSource {
public:
    ByteSource(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
    std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
    template <class T>
    T raw() {
        T v{};
        unsigned char b[sizeof(T)];
        for (auto& c : b) c = byte();
        std::memcpy(&v, b, sizeof(T));
        return v;
    }
    /// One coordinate of scalar type T in the given mode.
    template <class T>
    T value(int mode) {
        switch (mode) {
        case 1: return T(byte() % 8);
        case 2: {
            const int mantissa = static_cast<std::int8_t>(byte());
            const int span = std::numeric_limits<T>::max_exponent - std::numeric_limits<T>::min_exponent +
                             std::numeric_limits<T>::digits;
            const int exponent = std::numeric_limits<T>::min_exponent - std::numeric_limits<T>::digits +
                                 int(raw<std::uint16_t>() % unsigned(span));
            return std::ldexp(T(mantissa), exponent - 7);
        }
        default: return raw<T>();
        }
    }

private:
    const std::uint8_t* data_;
    std::size_t size_;
    std::size_t pos_ = 0;
};

/// The InputError message of `validate` on the first bad element, or empty when all are good.
template <class D>
std::string expected_error(const std::vector<typename D::Element>& elements) {
    if (elements.empty()) return "empty input: N = 0, at least one element is needed";
    try {
        for (std::size_t i = 0; i < elements.size(); ++i) D::validate(elements[i], i);
    } catch (const InputError& e) {
        return e.what();
    }
    return {};
}

template <class D>
void expect_input_error(const std::vector<typename D::Element>& elements, const std::string& expected) {
    auto attempt = [&](const char* builder, auto&& build) {
        try {
            (void)build();
        } catch (const InputError& e) {
            if (expected != e.what())
                fail(std::string(builder) + ": InputError '" + e.what() + "', expected '" + expected + "'");
            return;
        } catch (const std::exception& e) {
            fail(std::string(builder) + ": threw a non-InputError: " + e.what());
        }
        fail(std::string(builder) + ": accepted bad input ('" + expected + "')");
    };
    stability::for_each_exact_builder<D>(elements, 2, attempt);
}

template <class D>
void run_policy(ByteSource& in, std::size_t n, int mode) {
    using E = typename D::Element;
    std::vector<E> elements(n);
    for (E& e : elements) {
        if constexpr (requires { e.lower; }) {
            using T = typename D::Element::coordinate_type;
            for (int k = 0; k < 3; ++k) {
                T a = in.value<T>(mode), b = in.value<T>(mode);
                if (mode == 3 && b < a) std::swap(a, b);
                e.lower[k] = a;
                e.upper[k] = (mode == 1 || mode == 2) ? a + std::fabs(b) : b;
            }
        } else {
            using T = typename PointTraits<E>::Scalar;
            for (std::size_t k = 0; k < PointTraits<E>::dimension; ++k)
                e[static_cast<decltype(0)>(k)] = in.value<T>(mode);
        }
    }
    const std::string error = expected_error<D>(elements);
    if (!error.empty()) return expect_input_error<D>(elements, error);
    // The hull volume is non-decreasing as computed only for small integer coordinates (its
    // header): elsewhere only the builders that are exact for any dissimilarity are compared.
    constexpr bool hull = std::is_same_v<D, ConvexHullVolume<glm::vec3>>;
    const CaseResult r = check_case<D>(elements, true, Overflow::forbid, !hull || mode == 1);
    if (!r.ok()) fail("N = " + std::to_string(n) + ", mode " + std::to_string(mode) + ": " + r.problems());
    if (!hull || mode == 1)
        if (const std::string zeros = check_zero_signs<D>(elements); !zeros.empty())
            fail("N = " + std::to_string(n) + ", mode " + std::to_string(mode) + ": " + zeros);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ByteSource in(data, size);
    const std::uint8_t head = in.byte();
    const int mode = (head >> 4) % 4;
    std::size_t n = in.byte() % 48;
    switch (head % 10) {
    case 0: run_policy<SurfaceArea<float>>(in, n, mode); break;
    case 1: run_policy<SurfaceArea<double>>(in, n, mode); break;
    case 2: run_policy<Volume<float>>(in, n, mode); break;
    case 3: run_policy<Volume<double>>(in, n, mode); break;
    case 4: run_policy<Ward<P3>>(in, n, mode); break;
    case 5: run_policy<Ward<glm::vec3>>(in, n, mode); break;
    case 6: run_policy<Centroid<P3>>(in, n, mode); break;
    case 7: run_policy<Centroid<glm::vec3>>(in, n, mode); break;
    case 8: run_policy<Diameter<P3>>(in, n % 24, mode); break;
    default: run_policy<ConvexHullVolume<glm::vec3>>(in, n % 16, mode); break;
    }
    return 0;
}
