// The specified Gaussian source (random.hpp): published xoshiro256** vectors, golden normal
// deviates (tests/test_noise.py computes the same ones with the independent Python implementation),
// the accuracy of portable_log, and the first two moments.
#include "check.hpp"

#include <gpiftc/random.hpp>

#include <cmath>
#include <cstdint>

TEST_CASE("splitmix64(0) and xoshiro256** seeded from it") {
  // splitmix64(0) and xoshiro256** seeded from it: the published reference values.
  std::uint64_t x = 0;
  CHECK(gpiftc::splitmix64(x) == 0xe220a8397b1dcdafULL);
  gpiftc::Xoshiro256 rng(0);
  const std::uint64_t first[4] = {11091344671253066420ULL, 13793997310169335082ULL, 1900383378846508768ULL,
                                  7684712102626143532ULL};
  for (std::uint64_t v : first) CHECK(rng.next() == v);
}

TEST_CASE("Golden normal deviates, bit for bit (seed 42)") {
  // Golden normal deviates, bit for bit (seed 42).
  const double golden[6] = {-0x1.73d2feb0fb377p-1, -0x1.b088028693f9cp-3, 0x1.c5e21f7812a4ep-3,
                            0x1.0ba8bb0c5fa51p-1,  0x1.db514bfac5b4ep-2,  0x1.7b6195d5a3e23p-1};
  gpiftc::NormalSource normal(42);
  for (double g : golden) CHECK(normal.next() == g);
}

TEST_CASE("portable_log agrees with the platform's log to a few ulp over the range the polar method uses") {
  // portable_log agrees with the platform's log to a few ulp over the range the polar method uses.
  double worst = 0.0;
  for (double v = 1e-300; v < 1.0; v *= 1.0123) {
    const double rel = std::fabs(gpiftc::portable_log(v) - std::log(v)) / std::fabs(std::log(v));
    worst = rel > worst ? rel : worst;
  }
  CHECK(worst < 1e-15);
  CHECK(gpiftc::portable_log(1.0) == 0.0);
}

TEST_CASE("Moments of 10⁶ deviates") {
  // Moments of 10⁶ deviates: mean within 5 standard errors of 0, variance within 5 of 1.
  gpiftc::NormalSource n(7);
  const int count = 1000000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < count; ++i) {
    const double v = n.next();
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / count, var = sum2 / count - mean * mean;
  CHECK_NEAR(mean, 0.0, 5.0 / std::sqrt(double(count)));
  CHECK_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / count));
}
