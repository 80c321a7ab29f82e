// gpiftc/random.hpp: a specified Gaussian source for measurement noise, so that a seeded noisy run
// gives the same numbers on every toolchain. std::normal_distribution is implementation-defined
// (libstdc++, libc++ and MSVC use different algorithms), and std::log is not required to round the
// same way everywhere; this source uses only IEEE-754 basic operations, sqrt and frexp/ldexp.
//
// Specification (tests/reference_impl.py implements it independently, bit for bit):
//   state:   xoshiro256** 1.0 (Blackman & Vigna, 2018), its four words filled by splitmix64 from the
//            64-bit seed;
//   uniform: u = (x >> 11) · 2⁻⁵³ in [0, 1), mapped to v = 2u − 1 in [−1, 1);
//   normal:  Marsaglia's polar method: draw (v₁, v₂) until 0 < s = v₁² + v₂² < 1, then return
//            v₁·m and keep v₂·m for the next call, m = sqrt(−2 log(s) / s), with log = portable_log.
// Bit-reproducibility assumes IEEE-754 double without FMA contraction (-ffp-contract=off, the
// default of GCC in ISO mode) and without -ffast-math.
#pragma once

#include <cmath>
#include <cstdint>

namespace gpiftc {

/// splitmix64: one step of the seed expander (Steele, Lea & Flood, 2014).
inline std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// xoshiro256** 1.0: 64-bit output, period 2²⁵⁶ − 1.
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed = 0) { this->seed(seed); }
  void seed(std::uint64_t seed) {
    for (auto& w : s_) w = splitmix64(seed);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// u in [0, 1) with 53 random bits.
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

/// Natural logarithm of a positive finite x from basic operations only (a few ulp accurate):
/// x = m·2ᵉ with m in [√½, √2), log x = 2 atanh((m − 1)/(m + 1)) + e ln 2.
inline double portable_log(double x) {
  int e = 0;
  double m = std::frexp(x, &e);  // m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m = m * 2.0;
    e -= 1;
  }
  const double z = (m - 1.0) / (m + 1.0);  // |z| <= 0.1716
  const double z2 = z * z;
  // atanh(z)/z = Σ z²ᵏ/(2k+1), k = 0…12 (the next term is below 1e-19), Horner from the top.
  double sum = 1.0 / 25.0;
  for (int k = 11; k >= 0; --k) sum = sum * z2 + 1.0 / double(2 * k + 1);
  const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;  // fdlibm's split
  return double(e) * ln2_hi + (2.0 * z * sum + double(e) * ln2_lo);
}

/// Standard normal deviates: Marsaglia's polar method on xoshiro256** (see the header comment).
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed = 0) : uniform_(seed) {}
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double v1 = 0.0, v2 = 0.0, s = 0.0;
    do {
      v1 = 2.0 * uniform_.uniform() - 1.0;
      v2 = 2.0 * uniform_.uniform() - 1.0;
      s = v1 * v1 + v2 * v2;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * portable_log(s) / s);
    spare_ = v2 * m;
    has_spare_ = true;
    return v1 * m;
  }

 private:
  Xoshiro256 uniform_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace gpiftc
