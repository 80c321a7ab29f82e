// gpiftc/gains.hpp: characteristic polynomials of the GPI observer and controller.
//   Observer, eq. (4)/(18): s^(p+2) + λ_{p+1} s^(p+1) + … + λ₁ s + λ₀ (Hurwitz).
//   Controller, eq. (5):    s² + 2ζωₙ s + ωₙ².
// Coefficient arrays are stored highest power first without the leading 1:
//   coeffs[0] = λ_{p+1}, coeffs[1] = λ_p, …, coeffs[p+1] = λ₀.
#pragma once

#include "core.hpp"

#include <complex>

namespace gpiftc {

/// Strict Hurwitz test by the Routh array for the monic polynomial s^m + c[0] s^(m-1) + … + c[m-1].
/// Returns true when all roots have negative real part. m ≤ 16.
inline bool is_hurwitz(const double* c, int m) {
  if (m < 1 || m > 16) return false;
  for (int i = 0; i < m; ++i)
    if (!(c[i] > 0.0) || !is_finite(c[i])) return false;  // necessary condition
  // Routh rows as two arrays of the full polynomial a[0..m] (a[0] = 1).
  double a[17] = {};
  a[0] = 1.0;
  for (int i = 0; i < m; ++i) a[i + 1] = c[i];
  double r0[9] = {0}, r1[9] = {0};
  const int width = m / 2 + 1;
  for (int j = 0; j < width; ++j) {
    r0[j] = (2 * j <= m) ? a[2 * j] : 0.0;
    r1[j] = (2 * j + 1 <= m) ? a[2 * j + 1] : 0.0;
  }
  for (int row = 2; row <= m; ++row) {
    if (!(r1[0] > 0.0)) return false;
    double next[9] = {0};
    for (int j = 0; j + 1 < width; ++j) next[j] = (r1[0] * r0[j + 1] - r0[0] * r1[j + 1]) / r1[0];
    for (int j = 0; j < width; ++j) {
      r0[j] = r1[j];
      r1[j] = next[j];
    }
  }
  return r1[0] > 0.0 || m == 1;
}

/// Monic polynomial coefficients (without the leading 1) from m roots; complex roots must come in
/// conjugate pairs (the imaginary parts of the result are dropped). Returns false if the result is
/// not real to 1e-9 relative.
inline bool polynomial_from_roots(const std::complex<double>* roots, int m, double* coeffs) {
  std::complex<double> poly[17];
  if (m < 1 || m > 16) return false;
  poly[0] = 1.0;
  for (int i = 1; i <= m; ++i) poly[i] = 0.0;
  for (int r = 0; r < m; ++r)
    for (int i = r + 1; i >= 1; --i) poly[i] -= roots[r] * poly[i - 1];
  bool real = true;
  for (int i = 1; i <= m; ++i) {
    if (std::abs(poly[i].imag()) > 1e-9 * (1.0 + std::abs(poly[i].real()))) real = false;
    coeffs[i - 1] = poly[i].real();
  }
  return real;
}

/// The paper's p = 3 pattern, §4.3: p_o(s) = (s² + 2ζₒωₙₒ s + ωₙₒ²)² (s + pₒ), in closed form.
constexpr void paper_observer_coefficients(double zeta_o, double omega_o, double p_o, double coeffs[5]) {
  const double w = omega_o, z = zeta_o;
  coeffs[0] = p_o + 4 * z * w;                                                // λ4
  coeffs[1] = 2 * w * w + 4 * z * z * w * w + 4 * z * w * p_o;                // λ3
  coeffs[2] = 4 * z * w * w * w + 2 * w * w * p_o + 4 * z * z * w * w * p_o;  // λ2
  coeffs[3] = 4 * z * w * w * w * p_o + w * w * w * w;                        // λ1
  coeffs[4] = w * w * w * w * p_o;                                            // λ0
}

namespace detail {
struct PaperObserverCoefficients {
  double c[5];
};
constexpr PaperObserverCoefficients paper_observer_default() {
  PaperObserverCoefficients p{};
  paper_observer_coefficients(2.0, 10.0, 10.0, p.c);  // ζₒ = 2, ωₙₒ = pₒ = 10 (§4.3)
  return p;
}
/// The §4.3 coefficients at compile time: default gains cost no double arithmetic on the target.
inline constexpr PaperObserverCoefficients kPaperObserver = paper_observer_default();
}  // namespace detail

}  // namespace gpiftc
