// gpiftc/trig.hpp: the sine and cosine of the models (gpiftc::sin, gpiftc::cos).
//
// double: std::sin, std::cos, always. float: std::sin, std::cos (libm's sinf, cosf), or, with
// GPIFTC_COMPACT_TRIG (target.h states when it is the default), the kernel's own compact pair
// below, which keeps libm's sinf out of a firmware image (newlib's, with its table-driven
// large-argument reduction, is about 4 KiB on a Cortex-M4F; this one is a few hundred bytes).
//
// The compact pair is correct for every float: the argument is reduced exactly to r in
// [-pi/4, pi/4] (carried as hi + lo) by Cody-Waite with fma for |x| < 128, and otherwise, or
// when r would be within 2^-16 of 0, by Payne-Hanek in integer arithmetic (a 224-bit 2/pi), so
// that sin(1e30f) is the sine of that float; the result is a minimax polynomial evaluated in
// float. Its error is at most 1.5 ulp over every float argument (cpp/tests/test_trig.cpp measures
// it against double-precision std::sin and std::cos: a dense grid, the floats next to multiples of
// pi/2, and, with GPIFTC_TRIG_EXHAUSTIVE=1, every float); NaN gives NaN, +-inf gives NaN (as
// std::sin); sin(-0) = -0.
#pragma once

#include "target.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace gpiftc {

namespace detail {

/// 2/pi in binary after 32 zero bits: word j >= 1 holds its bits 32(j-1)+1 ... 32j after the point.
inline constexpr std::uint32_t kTwoOverPiBits[8] = {0x00000000, 0xA2F9836E, 0x4E441529, 0xFC2757D1,
                                                    0xF534DDC0, 0xDB629599, 0x3C439041, 0xFE5163AB};

/// Bits g ... g+31 of kTwoOverPiBits, counted from the first bit of word 0 (0 <= g <= 192).
inline std::uint32_t two_over_pi_bits(int g) {
  const int i = g >> 5, s = g & 31;
  return (kTwoOverPiBits[i] << s) | ((kTwoOverPiBits[i + 1] >> 1) >> (31 - s));
}

inline int leading_zeros64(std::uint64_t v) {  // v != 0
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_clzll(v);
#else
  int n = 0;
  for (int s = 32; s > 0; s >>= 1)
    if (!(v >> (64 - s))) {
      v <<= s;
      n += s;
    }
  return n;
#endif
}

inline float float_from_bits(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}
inline std::uint32_t bits_of(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

/// |x| from its bit pattern a (finite, |x| >= pi/4): the quadrant n (mod 4) and
/// r = |x| - n pi/2 in [-pi/4, pi/4] as hi + lo (hi: its leading 24 bits, lo: the next ones). With
/// |x| = m 2^e (m < 2^24 an integer), |x| 2/pi mod 4 needs only the 96 bits of 2/pi from the weight
/// 2^(-e-1) on: bits of larger weight contribute multiples of 4, and the ones beyond the window
/// less than 2^-61 (every float is farther than 2^-31 from a multiple of pi/2 in these units), so
/// that y = |x| 2/pi mod 4 is exact to 2^-61 in 62-bit fixed point.
inline float reduce_half_pi(std::uint32_t a, unsigned& n, float& lo) {
  const int e = int(a >> 23) - 150;
  const std::uint64_t m = (a & 0x7fffffu) | 0x800000u;
  const int g = e + 30;  // the first window bit, weight 2^(-e-1), in kTwoOverPiBits
  const std::uint32_t w0 = two_over_pi_bits(g), w1 = two_over_pi_bits(g + 32), w2 = two_over_pi_bits(g + 64);
  const std::uint64_t y = (std::uint64_t(std::uint32_t(m) * w0) << 32) + m * w1 + ((m * w2) >> 32);  // y 2^-62
  n = unsigned((y + (std::uint64_t(1) << 61)) >> 62);    // the nearest quadrant (4 wraps to 0)
  const std::uint64_t f = y - (std::uint64_t(n) << 62);  // r 2/pi 2^62 in two's complement, |.| <= 2^61
  const bool negative = f >> 63;
  std::uint64_t mag = negative ? ~f + 1 : f;
  lo = 0.0f;
  if (mag == 0) return 0.0f;
  const int lz = leading_zeros64(mag);
  mag <<= lz;
  // r = (mag 2^-64) (pi/2) 2^(2-lz) = p 2^(-61-lz), pi/2 = 0xC90FDAA2 2^-31 to 2^-32 relative.
  std::uint64_t p = (mag >> 32) * std::uint64_t(0xC90FDAA2u);  // p in [2^62, 2^64)
  int k = -61 - lz;                                            // r = p 2^k, k in [-95, -63]
  if (!(p >> 63)) {
    p <<= 1;
    --k;
  }
  // hi: the leading 24 bits of p, exact; lo: the next 32, rounded.
  const float scale = float_from_bits(std::uint32_t(127 + k + 8) << 23);
  const float hi = float(std::uint32_t(p >> 40)) * (scale * 4294967296.0f);
  lo = float(std::uint32_t(p >> 8)) * scale;
  if (negative) {
    lo = -lo;
    return -hi;
  }
  return hi;
}

/// Minimax polynomials on [-pi/4, pi/4] (relative error of the polynomial: sin 0.07 ulp, cos 0.002
/// ulp), at hi + lo: sin(hi + lo) = sin(hi) + lo cos(hi), cos(hi + lo) = cos(hi) - lo sin(hi),
/// to first order in lo (lo is below an ulp of hi).
inline float sin_kernel(float r, float lo) {
  const float u = r * r;
  return r + (r * u * (-1.666665524e-1f + u * (8.332160302e-3f + u * -1.951528247e-4f)) + lo * (1.0f - 0.5f * u));
}
inline float cos_kernel(float r, float lo) {
  const float u = r * r;
  return 1.0f + (u * (-0.5f + u * (4.166661948e-2f + u * (-1.388668199e-3f + u * 2.438356751e-5f))) - lo * r);
}

/// sin(x) (quarter = 0) or cos(x) (quarter = 1) in float, for every float x.
inline float compact_sin_cos(float x, unsigned quarter) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const std::uint32_t a = bits & 0x7fffffffu;
  if (a >= 0x7f800000u) return x - x;  // NaN stays NaN, +-inf gives NaN
  unsigned n = 0;
  float lo = 0.0f, r = float_from_bits(a);
  if (a >= 0x3f490fdbu) {  // |x| >= pi/4 (0x3f490fdb: pi/4 rounded up)
    bool reduced = false;
    if (a < 0x43000000u) {                                     // |x| < 128, n <= 81: Cody-Waite
      const float fn = float(int(r * 0x1.45f306p-1f + 0.5f));  // round(|x| 2/pi), perhaps off by one at a tie
      const float r1 = std::fma(-fn, 0x1.921fb6p+0f, r);       // exact: both terms are multiples of 2^-24, |r1| < 1
      const float hi = std::fma(-fn, -0x1.777a5cp-25f, r1);    // pi/2 in three floats (to 2^-76)
      if ((bits_of(hi) & 0x7fffffffu) >= 0x37800000u) {        // |r| >= 2^-16: r1 - hi is exact (Sterbenz)
        lo = std::fma(-fn, -0x1.ee59dap-50f, std::fma(-fn, -0x1.777a5cp-25f, r1 - hi));
        r = hi;
        n = unsigned(fn);
        reduced = true;
      }
    }
    if (!reduced) r = reduce_half_pi(a, n, lo);  // large |x|, or |x| within 2^-16 of a multiple of pi/2
  }
  n += quarter;  // cos(|x|) = sin(|x| + pi/2)
  float v = (n & 1u) ? cos_kernel(r, lo) : sin_kernel(r, lo);
  if ((n & 2u) != 0u) v = -v;
  return quarter == 0 && (bits >> 31) ? -v : v;  // sin is odd, cos even
}

}  // namespace detail

/// The compact float sine and cosine (above), whatever GPIFTC_COMPACT_TRIG says.
inline float compact_sin(float x) { return detail::compact_sin_cos(x, 0); }
inline float compact_cos(float x) { return detail::compact_sin_cos(x, 1); }

/// The models' sine and cosine: std::sin, std::cos, except float with GPIFTC_COMPACT_TRIG.
template <class T>
T sin(T x) {
#if defined(GPIFTC_COMPACT_TRIG)
  if constexpr (std::is_same_v<T, float>) return compact_sin(x);
#endif
  using std::sin;
  return sin(x);
}
template <class T>
T cos(T x) {
#if defined(GPIFTC_COMPACT_TRIG)
  if constexpr (std::is_same_v<T, float>) return compact_cos(x);
#endif
  using std::cos;
  return cos(x);
}

}  // namespace gpiftc
