// The compact float sine and cosine (trig.hpp) against double-precision std::sin and std::cos:
// the error in ulp over a dense grid of float bit patterns, the floats next to multiples of pi/2
// (where the argument reduction loses the most bits), the largest floats, and the special values.
// GPIFTC_TRIG_EXHAUSTIVE=1 in the environment checks every float instead of the grid (minutes).
#include "check.hpp"

#include <gpiftc/model/pendulum.hpp>
#include <gpiftc/trig.hpp>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace {

/// The documented bound (trig.hpp).
constexpr double kMaxUlp = 1.5;

float from_bits(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}
std::uint32_t bits_of(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

/// |got - exact| in units of the last place of a float next to exact (exact in double).
double ulp_error(float got, double exact) {
  int e;
  std::frexp(std::fabs(exact), &e);
  const double ulp = std::ldexp(1.0, e - 24 < -149 ? -149 : e - 24);
  return std::fabs(double(got) - exact) / ulp;
}

struct Worst {
  double sin = 0, cos = 0;
  float sin_at = 0, cos_at = 0;
  long long count = 0;
  void at(float x) {
    const double es = ulp_error(gpiftc::compact_sin(x), std::sin(double(x)));
    const double ec = ulp_error(gpiftc::compact_cos(x), std::cos(double(x)));
    if (!(es <= sin)) sin = es, sin_at = x;  // NaN (a wrong special case) is recorded too
    if (!(ec <= cos)) cos = ec, cos_at = x;
    ++count;
  }
  void report(const char* what) const {
    char s[200];
    std::snprintf(s, sizeof s, "%s: %lld floats, sin %.4f ulp at %a, cos %.4f ulp at %a", what, count, sin,
                  double(sin_at), cos, double(cos_at));
    DOCTEST_MESSAGE(s);
    CHECK(sin <= kMaxUlp);
    CHECK(cos <= kMaxUlp);
  }
};

}  // namespace

TEST_CASE("compact sin and cos are within the documented ulp over a dense grid of floats (or all of them)") {
  const char* env = std::getenv("GPIFTC_TRIG_EXHAUSTIVE");
  const std::uint32_t stride = env && env[0] == '1' ? 1u : 331u;  // 331: prime, so every exponent and mantissa pattern
  Worst w;
  for (std::uint64_t b = 0; b < 0x7f800000u; b += stride) w.at(from_bits(std::uint32_t(b)));
  w.report(stride == 1 ? "every positive float" : "grid");
  // Every float of [0, 2 pi] at a finer stride: the arguments a joint angle takes.
  Worst turn;
  for (std::uint32_t b = 0; b <= bits_of(6.2831855f); b += 61) turn.at(from_bits(b));
  turn.report("[0, 2 pi]");
}

TEST_CASE("compact sin and cos next to multiples of pi/2 and at the largest floats") {
  Worst w;
  for (int k = 1; k <= 200000; ++k) {
    float x = float(k * 1.5707963267948966);
    for (int j = 0; j < 8; ++j) x = std::nextafter(x, 0.0f);
    for (int j = 0; j < 17; ++j, x = std::nextafter(x, FLT_MAX)) w.at(x);
  }
  // Large arguments: every power of two, its neighbours, and the float nearest to a multiple of
  // pi/2 among all binary32 values (16367173 2^72, J.-M. Muller, Elementary Functions, table 11.1).
  for (int e = -2; e <= 127; ++e) {
    const float p = std::ldexp(1.0f, e);
    w.at(p);
    w.at(std::nextafter(p, 0.0f));
    w.at(std::nextafter(p, FLT_MAX));
  }
  w.at(std::ldexp(16367173.0f, 72));
  w.at(FLT_MAX);
  w.report("near k pi/2, powers of two, FLT_MAX");
}

TEST_CASE("compact sin and cos: symmetry, signed zero, subnormals, NaN and infinity") {
  for (std::uint32_t b = 0; b < 0x7f800000u; b += 100003u) {
    const float x = from_bits(b);
    CHECK(bits_of(gpiftc::compact_sin(-x)) == (bits_of(gpiftc::compact_sin(x)) ^ 0x80000000u));
    CHECK(gpiftc::compact_cos(-x) == gpiftc::compact_cos(x));
  }
  CHECK(bits_of(gpiftc::compact_sin(0.0f)) == 0u);
  CHECK(bits_of(gpiftc::compact_sin(-0.0f)) == 0x80000000u);
  CHECK(gpiftc::compact_cos(0.0f) == 1.0f);
  CHECK(gpiftc::compact_sin(FLT_TRUE_MIN) == FLT_TRUE_MIN);
  CHECK(gpiftc::compact_sin(FLT_MIN) == FLT_MIN);
  CHECK(gpiftc::compact_cos(FLT_TRUE_MIN) == 1.0f);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (float x : {inf, -inf, nan, -nan}) {
    CHECK(std::isnan(gpiftc::compact_sin(x)));
    CHECK(std::isnan(gpiftc::compact_cos(x)));
  }
}

TEST_CASE("gpiftc::sin and cos: double is std::sin/std::cos bit for bit; float follows GPIFTC_COMPACT_TRIG") {
  for (double x : {0.0, -0.5, 1.0, 3.0, 1e5, -1e22, 0x1.921fb54442d18p+0}) {
    CHECK(gpiftc::sin(x) == std::sin(x));
    CHECK(gpiftc::cos(x) == std::cos(x));
  }
  for (float x : {0.0f, -0.5f, 1.0f, 3.0f, 1e5f, -1e22f, 1.5707964f}) {
#if defined(GPIFTC_COMPACT_TRIG)
    CHECK(bits_of(gpiftc::sin(x)) == bits_of(gpiftc::compact_sin(x)));
    CHECK(bits_of(gpiftc::cos(x)) == bits_of(gpiftc::compact_cos(x)));
#else  // the hosted default: libm's sinf and cosf, unchanged
    CHECK(bits_of(gpiftc::sin(x)) == bits_of(std::sin(x)));
    CHECK(bits_of(gpiftc::cos(x)) == bits_of(std::cos(x)));
#endif
  }
  // The pendulum's gravity term, eq. (19), takes its sine from gpiftc::sin.
  const gpiftc::Pendulum<float> model;
  const float g = model.gravity(gpiftc::Vec<float, 1>::Constant(1.0f))(0);
  CHECK(g == model.gravity(gpiftc::Vec<float, 1>::Constant(0.0f))(0) +
                 ((model.parameters().M / 2 + model.parameters().m) * model.parameters().g * model.parameters().L /
                  model.parameters().N) *
                     gpiftc::sin(1.0f));
}
