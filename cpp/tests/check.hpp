// cpp/tests/check.hpp: a minimal test harness shared by the gpiftc C++ tests.
//
//   CHECK(cond)                      counts a failure (and prints file:line and the condition) if !cond
//   CHECK_NEAR(a, b, tol)            |a − b| <= tol, both converted to double (NaN fails); prints values
//   CHECK_THROWS(expr, Type, substr) expr throws Type whose what() contains substr
//   CHECK_CONTAINS(str, substr)      the C string str contains substr
//   return check::finish();          prints "N passed, M failed", returns nonzero on any failure
//
// Nothing here allocates on the success path, so the macros can be used next to the
// allocation-counting test (it still only checks outside its counted regions).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>

/// Tolerances in the tests depend on the scalar type under test.
template <class T>
constexpr bool is_float() {
  return sizeof(T) == sizeof(float);
}

namespace check {

inline int passed = 0;
inline int failed = 0;

inline void report_failure(const char* file, int line, const char* what) {
  ++failed;
  std::printf("%s:%d: FAILED: %s\n", file, line, what);
  std::fflush(stdout);
}

inline void check_true(bool ok, const char* file, int line, const char* expr) {
  if (ok) ++passed;
  else report_failure(file, line, expr);
}

inline void check_near(double a, double b, double tol, const char* file, int line, const char* ea, const char* eb) {
  const double d = std::fabs(a - b);
  if (d <= tol) {  // NaN compares false: fails
    ++passed;
    return;
  }
  ++failed;
  std::printf("%s:%d: FAILED: CHECK_NEAR(%s, %s): %.17g vs %.17g, |diff| = %.3g > tol %.3g\n", file, line, ea, eb, a, b,
              d, tol);
  std::fflush(stdout);
}

inline void check_contains(const char* str, const char* sub, const char* file, int line) {
  if (str && sub && std::strstr(str, sub)) {
    ++passed;
    return;
  }
  ++failed;
  std::printf("%s:%d: FAILED: message \"%s\" does not contain \"%s\"\n", file, line, str ? str : "(null)",
              sub ? sub : "(null)");
  std::fflush(stdout);
}

/// Prints the closing line; the process exit code.
inline int finish() {
  std::printf("%d passed, %d failed\n", passed, failed);
  std::fflush(stdout);
  return failed == 0 ? 0 : 1;
}

}  // namespace check

// Variadic so that a condition with template commas needs no extra parentheses.
#define CHECK(...) ::check::check_true(static_cast<bool>(__VA_ARGS__), __FILE__, __LINE__, #__VA_ARGS__)

#define CHECK_NEAR(a, b, tol) \
  ::check::check_near(static_cast<double>(a), static_cast<double>(b), static_cast<double>(tol), __FILE__, __LINE__, #a, #b)

#define CHECK_CONTAINS(str, sub) ::check::check_contains((str), (sub), __FILE__, __LINE__)

#define CHECK_THROWS(expr, Type, substr)                                                                  \
  do {                                                                                                    \
    bool check_thrown_ = false;                                                                           \
    try {                                                                                                 \
      (void)(expr);                                                                                       \
    } catch (const Type& check_e_) {                                                                      \
      check_thrown_ = true;                                                                               \
      ::check::check_contains(check_e_.what(), (substr), __FILE__, __LINE__);                             \
    } catch (const std::exception& check_e_) {                                                            \
      check_thrown_ = true;                                                                               \
      ::check::report_failure(__FILE__, __LINE__, "CHECK_THROWS(" #expr "): threw another exception type"); \
      std::printf("    what(): %s\n", check_e_.what());                                                   \
    } catch (...) {                                                                                       \
      check_thrown_ = true;                                                                               \
      ::check::report_failure(__FILE__, __LINE__, "CHECK_THROWS(" #expr "): threw a non-std exception");  \
    }                                                                                                     \
    if (!check_thrown_) ::check::report_failure(__FILE__, __LINE__, "CHECK_THROWS(" #expr "): nothing thrown"); \
  } while (0)
