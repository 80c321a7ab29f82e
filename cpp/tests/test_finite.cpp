// The finiteness tests of the real-time path (core.hpp): all_finite over one matrix or several,
// and all_finite_values over scalars, against the bit pattern of each entry (is_finite), for
// float and double, fixed and runtime sizes, with NaN, ±infinity, the largest finite values,
// subnormals and signed zeros in every position. CMakeLists.txt builds this file twice: as the
// kernel is usually built (x − x is tested) and with -ffast-math (the bit pattern is).
#include "check.hpp"

#include <gpiftc/core.hpp>

#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace {

using gpiftc::all_finite;
using gpiftc::all_finite_values;

/// The reference: the exponent field of the IEEE 754 pattern is not all ones.
template <class T>
bool finite_by_bits(T x) {
  if constexpr (sizeof(T) == 8) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return (b & 0x7ff0000000000000ULL) != 0x7ff0000000000000ULL;
  } else {
    std::uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return (b & 0x7f800000U) != 0x7f800000U;
  }
}

template <class T>
std::vector<T> special_values() {
  using L = std::numeric_limits<T>;
  return {T(0),          -T(0),           T(1),
          -T(2.5),       L::max(),        L::lowest(),
          L::min(),      L::denorm_min(), -L::denorm_min(),
          L::infinity(), -L::infinity(),  L::quiet_NaN()};
}

template <class T>
void test_one_matrix() {
  const std::vector<T> values = special_values<T>();
  for (size_t bad = 0; bad < values.size(); ++bad)
    for (int n = 1; n <= 5; ++n)
      for (int at = 0; at < n; ++at) {
        Eigen::Matrix<T, Eigen::Dynamic, 1> v = Eigen::Matrix<T, Eigen::Dynamic, 1>::Constant(n, T(1));
        v(at) = values[bad];
        const bool expected = finite_by_bits(values[bad]);
        CHECK(all_finite(v) == expected);
        Eigen::Matrix<T, 5, 1> fixed = Eigen::Matrix<T, 5, 1>::Constant(T(-3));
        fixed(at) = values[bad];
        CHECK(all_finite(fixed) == expected);
        CHECK(all_finite(fixed.head(n)) == expected);
      }
  CHECK(all_finite(Eigen::Matrix<T, Eigen::Dynamic, 1>()));  // no entry: nothing non-finite
}

template <class T>
void test_several() {
  const std::vector<T> values = special_values<T>();
  using V1 = Eigen::Matrix<T, 1, 1>;
  using V3 = Eigen::Matrix<T, 3, 1>;
  for (T a : values)
    for (T b : values) {
      const bool expected = finite_by_bits(a) && finite_by_bits(b);
      const V1 x = V1::Constant(a);
      V3 y = V3::Constant(T(0.5));
      y(2) = b;
      CHECK(all_finite(x, y) == expected);
      CHECK(all_finite(y, x, V1::Constant(T(7))) == expected);
      CHECK(all_finite_values(a, b) == expected);
      CHECK(all_finite_values(T(1), a, T(-1), b) == expected);
      // Finite values that overflow when added are still finite.
      CHECK(all_finite_values(std::numeric_limits<T>::max(), std::numeric_limits<T>::max(), a) == finite_by_bits(a));
    }
}

}  // namespace

TEST_CASE("test_one_matrix<double>()") { test_one_matrix<double>(); }
TEST_CASE("test_one_matrix<float>()") { test_one_matrix<float>(); }
TEST_CASE("test_several<double>()") { test_several<double>(); }
TEST_CASE("test_several<float>()") { test_several<float>(); }
TEST_CASE("the path this build tests with") {
#if defined(__FAST_MATH__)
  CHECK(!gpiftc::detail::finite_by_difference<double>());
#else
  CHECK(gpiftc::detail::finite_by_difference<double>());
#endif
}
