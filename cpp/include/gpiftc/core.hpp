// gpiftc/core.hpp: vector types, configuration errors, finiteness guards.
#pragma once

#include "target.h"

#include <Eigen/Dense>

#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>
#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#include <stdexcept>
#define GPIFTC_HAS_EXCEPTIONS 1
#else
#define GPIFTC_HAS_EXCEPTIONS 0
#endif

namespace gpiftc {

/// The most joints a runtime-sized model may have (N = Eigen::Dynamic): vectors and matrices then
/// keep their storage inline, up to this size, so that a robot loaded at run time allocates nothing
/// per tick either (docs/design.md, "Joint count").
#ifndef GPIFTC_MAX_DOF
#define GPIFTC_MAX_DOF 12
#endif
constexpr int kMaxDof = GPIFTC_MAX_DOF;
/// A fixed N is its own capacity; a runtime size (Eigen::Dynamic) has capacity kMaxDof.
template <int N>
constexpr int capacity = N == Eigen::Dynamic ? kMaxDof : N;
/// The size a default-constructed block starts with: N, or 0 for a runtime size.
template <int N>
constexpr int initial_size = N == Eigen::Dynamic ? 0 : N;

template <class T, int N>
using Vec = Eigen::Matrix<T, N, 1, 0, capacity<N>, 1>;
template <class T, int N>
using Mat = Eigen::Matrix<T, N, N, 0, capacity<N>, capacity<N>>;
/// R rows per channel, one column per joint (observer and prefilter states).
template <class T, int R, int N>
using PerChannel = Eigen::Matrix<T, R, N, 0, R, capacity<N>>;

/// A per-joint default: `value` on every joint of a fixed-size vector; empty for a runtime-sized
/// one, which the block that uses it sizes (sized() below) or refuses.
template <class V>
V filled(typename V::Scalar value) {
  if constexpr (V::SizeAtCompileTime == Eigen::Dynamic)
    return V();
  else
    return V::Constant(value);
}
/// Zero with n entries (n is ignored by a fixed-size vector, whose size is N).
template <class V>
V zeros(int n) {
  if constexpr (V::SizeAtCompileTime == Eigen::Dynamic)
    return V::Zero(n);
  else
    return V::Zero();
}

/// The message of a refusal: on hosted builds the literal `field rest`, the field and what is wrong
/// with it; with GPIFTC_NO_VSNPRINTF the field alone (so that the prose is not even in flash).
#if defined(GPIFTC_NO_VSNPRINTF)
#define GPIFTC_FIELD_MESSAGE(field, rest) field
#else
#define GPIFTC_FIELD_MESSAGE(field, rest) field rest
#endif

/// A configuration problem found while building a block. The message names the field and value.
/// Blocks are built (and may fail) before the real-time loop; step() never produces one.
/// Hosted builds format the message with the offending values into GPIFTC_STATUS_MESSAGE_SIZE
/// bytes per block; with GPIFTC_NO_VSNPRINTF (the default on bare-metal targets, target.h) the
/// message is the name of the field (GPIFTC_FIELD_MESSAGE, fail_field), a pointer into flash.
struct ConfigStatus {
  bool ok = true;
#if defined(GPIFTC_NO_VSNPRINTF)
  const char* message = "";

  /// Records the first failure only: its template. The values are not kept, so they are not even
  /// passed: a call site costs one pointer (no double conversions, no variadic argument frame).
  template <class... Values>
  void fail(const char* fmt, const Values&...) {
    fail_template(fmt);
  }
  /// The same for a field named at run time: the message is the field.
  template <class... Values>
  void fail_field(const char* field, const char*, const Values&...) {
    fail_template(field);
  }
  /// Out of line: one copy of the test-and-store for all the call sites.
  [[gnu::noinline, gnu::cold]] void fail_template(const char* fmt) {
    if (!ok) return;
    ok = false;
    message = fmt;
  }
#else
  char message[GPIFTC_STATUS_MESSAGE_SIZE] = {0};

  /// Records the first failure only (printf-style message).
  void fail(const char* fmt, ...) {
    if (!ok) return;
    ok = false;
    va_list args;
    va_start(args, fmt);
    std::vsnprintf(message, sizeof(message), fmt, args);
    va_end(args);
  }
  /// The same for a field named at run time (firmware keeps the field alone).
  template <class... Values>
  void fail_field(const char*, const char* fmt, const Values&... values) {
    fail(fmt, values...);
  }
#endif
};

#if GPIFTC_HAS_EXCEPTIONS
/// Thrown by constructors on invalid parameters (only when exceptions are enabled).
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};
#endif

namespace detail {
/// Throws ConfigError when exceptions are on; with -fno-exceptions the caller keeps the status
/// (every block has is_valid() and status()).
inline void raise_if_failed(const ConfigStatus& status) {
#if GPIFTC_HAS_EXCEPTIONS
  if (!status.ok) throw ConfigError(status.message);
#else
  (void)status;
#endif
}
}  // namespace detail

/// Finiteness test on the bit pattern: it survives -ffast-math (which lets compilers assume that
/// std::isfinite is always true).
inline bool is_finite(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits & 0x7ff0000000000000ULL) != 0x7ff0000000000000ULL;
}
inline bool is_finite(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits & 0x7f800000U) != 0x7f800000U;
}
namespace detail {
/// x > 0 and finite, and a and b equal, tested on the bit pattern: no double arithmetic (which is
/// software on single-precision FPUs such as the Cortex-M4F's).
inline bool positive_finite_bits(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return is_finite(x) && !(bits >> 63) && bits != 0;
}
inline bool same_bits(double a, double b) {
  std::uint64_t x, y;  // a 64-bit compare, not memcmp (which a firmware image would link for this)
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}
/// A per-joint vector of a block must have one entry per joint of its model (always true of a
/// fixed size; checked for a runtime size).
template <class V>
void require_size(ConfigStatus& s, const char* field, const V& v, int n) {
  if (int(v.size()) != n) s.fail_field(field, "%s has %d entries, the model has %d joints", field, int(v.size()), n);
}
}  // namespace detail

/// Inlines a function where the compiler takes the hint (one tick's body into step()).
#if defined(__GNUC__) || defined(__clang__)
#define GPIFTC_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define GPIFTC_ALWAYS_INLINE inline
#endif

namespace detail {
/// Whether x − x (+0 for a finite x, NaN for an infinite or NaN one) tests finiteness in this
/// build: not where the compiler may assume every value finite (-ffast-math, -ffinite-math-only,
/// MSVC's /fp:fast), nor for a type the FPU does not have (double on a single-precision FPU such
/// as the Cortex-M4F's, any type without an FPU), where the bit pattern is tested instead.
template <class T>
constexpr bool finite_by_difference() {
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__) || defined(_M_FP_FAST)
  return false;
#elif defined(__arm__) && !defined(__ARM_FP)
  return false;
#elif defined(__ARM_FP)
  return std::is_same<T, float>::value ? (__ARM_FP & 4) != 0 : std::is_same<T, double>::value && (__ARM_FP & 8) != 0;
#else
  return std::is_floating_point<T>::value;
#endif
}
/// Σ (x − x) over a matrix: +0 when every entry is finite (or there is none), NaN otherwise.
template <class Derived>
typename Derived::Scalar difference_sum(const Eigen::MatrixBase<Derived>& m) {
  return (m - m).sum();
}
}  // namespace detail

/// Whether every one of the scalars is finite, with one test (unrolled).
template <class T, class... More>
bool all_finite_values(T first, More... more) {
  if constexpr (detail::finite_by_difference<T>())
    return ((first - first) + ... + (more - more)) == T(0);
  else
    return (is_finite(first) && ... && is_finite(more));
}

/// Whether every entry of m is finite: two FPU operations an entry and one test, or the bit
/// pattern of each entry where the FPU cannot be relied on (detail::finite_by_difference).
template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  using T = typename Derived::Scalar;
  if constexpr (detail::finite_by_difference<T>()) {
    return detail::difference_sum(m) == T(0);
  } else {
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      for (Eigen::Index i = 0; i < m.rows(); ++i)
        if (!is_finite(m(i, j))) return false;
    return true;
  }
}
/// Whether every entry of every matrix is finite, with one test for all of them.
template <class First, class Second, class... Rest>
bool all_finite(const Eigen::MatrixBase<First>& a, const Eigen::MatrixBase<Second>& b,
                const Eigen::MatrixBase<Rest>&... rest) {
  using T = typename First::Scalar;
  if constexpr (detail::finite_by_difference<T>() && (std::is_same<T, typename Second::Scalar>::value && ... &&
                                                      std::is_same<T, typename Rest::Scalar>::value))
    return ((detail::difference_sum(a) + detail::difference_sum(b)) + ... + detail::difference_sum(rest)) == T(0);
  else
    return all_finite(a) && all_finite(b) && (all_finite(rest) && ...);
}

namespace detail {
template <class Block, class = void>
struct has_state_finite : std::false_type {};
template <class Block>
struct has_state_finite<Block, std::void_t<decltype(std::declval<const Block&>().state_finite())>> : std::true_type {};
}  // namespace detail

/// Whether a block's internal state is finite: block.state_finite() where the block has one (every
/// stateful block of the kernel does), true for a block without it (a stateless user controller).
template <class Block>
bool state_finite(const Block& block) {
  if constexpr (detail::has_state_finite<Block>::value)
    return block.state_finite();
  else
    return true;
}

namespace detail {
template <class Block, class = void>
struct has_set_tick : std::false_type {};
template <class Block>
struct has_set_tick<Block, std::void_t<decltype(std::declval<Block&>().set_tick(0LL))>> : std::true_type {};
}  // namespace detail

/// Tells a block which tick k its next output() is for, where the block asks (CallbackController,
/// which passes k on to its functions); nothing for the others.
template <class Block>
void set_tick(Block& block, long long k) {
  if constexpr (detail::has_set_tick<Block>::value) block.set_tick(k);
}

/// sign(0) = 0, as the Coulomb friction term of eq. (19) is usually read.
template <class T>
T sign(T x) {
  return T(x > T(0)) - T(x < T(0));  // in T, without an integer round trip
}

template <class T>
T infinity() {
  return std::numeric_limits<T>::infinity();
}

/// Reference of a tracking controller at one tick: position, velocity, acceleration.
template <class T, int N>
struct Reference {
  Vec<T, N> q = filled<Vec<T, N>>(T(0));
  Vec<T, N> dq = filled<Vec<T, N>>(T(0));
  Vec<T, N> ddq = filled<Vec<T, N>>(T(0));
};

/// Status of one real-time tick. Bit flags; 0 means all well.
enum StepStatus : unsigned {
  step_ok = 0,
  step_non_finite_input = 1u << 0,        // NaN/inf measurement or reference: last torque held
  step_diverged = 1u << 1,                // the computed torque was not finite: last torque held
  step_saturated = 1u << 2,               // |tau_cmd| exceeded tau_max on some joint (informative)
  step_invalid_controller = 1u << 3,      // invalid parameters (no-exceptions build) or a refused reset
  step_non_finite_state = 1u << 4,        // an internal state (q_n, tau_n, an observer, the prefilter) is
                                          // NaN/inf: last torque held until reset()
  step_implausible_measurement = 1u << 5  // finite but beyond the plausibility bounds
                                          // (|q - q_n|, |dq|): held like a NaN sample
};

}  // namespace gpiftc
