// gpiftc/prefilter.hpp: an optional low-pass prefilter on the signal the FTC observer measures
// (the usual remedy for measurement noise amplified by high observer gains). Order 0 (none),
// 1 (ω_c / (s + ω_c)) or 2 (ω_c² / (s² + 2ζω_c s + ω_c²)), discretized exactly (zero-order
// hold) once at construction. Output at tick k uses the input of tick k: y_k = C (Φ x_k + Γ u_k).
#pragma once

#include "core.hpp"
#include "expm.hpp"

namespace gpiftc {

struct PrefilterDesign {
  int order = 0;                        // 0: pass-through
  double cutoff = 100.0;                // ω_c [rad/s]
  double damping = 0.7071067811865476;  // ζ (order 2)
};

/// The prefilter's discrete matrices for one design and dt (x⁺ = Φ x + Γ u, per channel): what its
/// constructor computes with expm; computed on a host, they build the same filter without it.
template <class T>
struct DiscretePrefilter {
  PrefilterDesign design;  // the design the matrices were computed from
  double dt = 0.0;
  Eigen::Matrix<T, 2, 2> phi = Eigen::Matrix<T, 2, 2>::Zero();
  Eigen::Matrix<T, 2, 1> gamma = Eigen::Matrix<T, 2, 1>::Zero();
};

template <class T, int N>
class Prefilter {
 public:
  using VecN = Vec<T, N>;
  using Discrete = DiscretePrefilter<T>;
  Prefilter() = default;
  Prefilter(const PrefilterDesign& d, double dt, bool raise_on_error = true) : design_(d), dt_(dt) {
    if (d.order < 0 || d.order > 2)
      status_.fail(GPIFTC_FIELD_MESSAGE("prefilter.order", " must be 0, 1 or 2, got %d"), d.order);
    if (d.order > 0 && (!(d.cutoff > 0.0) || !is_finite(d.cutoff)))
      status_.fail(GPIFTC_FIELD_MESSAGE("prefilter.cutoff", " must be positive and finite, got %g"), d.cutoff);
    if (d.order == 2 && (!(d.damping > 0.0) || !is_finite(d.damping)))
      status_.fail(GPIFTC_FIELD_MESSAGE("prefilter.damping", " must be positive and finite, got %g"), d.damping);
    if (!(dt > 0.0) || !is_finite(dt))
      status_.fail(GPIFTC_FIELD_MESSAGE("prefilter.dt", " must be positive and finite, got %g"), dt);
    if (raise_on_error) detail::raise_if_failed(status_);
    if (status_.ok && d.order > 0) discretize(dt);
  }
  /// The same filter from matrices computed elsewhere (discrete() of one built from the same
  /// design and dt, on a host): no expm. Matrices made for another design or dt, or non-finite
  /// ones, are refused (an order-1 filter has only its first state: phi(0,1) = phi(1,0) = 0).
  Prefilter(const PrefilterDesign& d, double dt, const Discrete& m, bool raise_on_error = true) : design_(d), dt_(dt) {
    if (d.order < 0 || d.order > 2)
      status_.fail(GPIFTC_FIELD_MESSAGE("prefilter.order", " must be 0, 1 or 2, got %d"), d.order);
    else if (!(detail::same_bits(m.dt, dt) && m.design.order == d.order &&
               (d.order == 0 ||
                (detail::same_bits(m.design.cutoff, d.cutoff) && detail::same_bits(m.design.damping, d.damping)))))
      status_.fail(GPIFTC_FIELD_MESSAGE("prefilter: the precomputed matrices", " are not those of this design and dt"));
    else if (d.order > 0 && !(all_finite(m.phi) && all_finite(m.gamma) &&
                              (d.order == 2 || (m.phi(0, 1) == T(0) && m.phi(1, 0) == T(0)))))
      status_.fail(GPIFTC_FIELD_MESSAGE("prefilter matrices", " must be finite (order 1: phi(0,1) = phi(1,0) = 0)"));
    else if (d.order > 0 && !unit_dc_gain(m))
      status_.fail(GPIFTC_FIELD_MESSAGE("prefilter matrices",
                                        " must be a low-pass of unit DC gain (gamma(0) > 0, "
                                        "gamma(0) + phi(0,0) = 1, gamma(1) = -phi(1,0))"));
    if (raise_on_error) detail::raise_if_failed(status_);
    if (status_.ok) {
      phi_ = m.phi;
      gamma_ = m.gamma;
    }
  }
  /// The discrete matrices (zero for order 0), for building the same filter without expm. An
  /// invalid filter's have a NaN dt, so that no filter accepts them.
  Discrete discrete() const {
    Discrete d;
    d.design = design_;
    d.dt = status_.ok ? dt_ : std::numeric_limits<double>::quiet_NaN();
    d.phi = phi_;
    d.gamma = gamma_;
    return d;
  }

  const ConfigStatus& status() const { return status_; }
  bool is_valid() const { return status_.ok; }
  int order() const { return design_.order; }
  bool state_finite() const { return design_.order == 0 || all_finite(x_); }  // order 0: no state

  /// Filter this tick's input; returns the filtered value.
  VecN apply(const VecN& u) {
    if (design_.order == 0) return u;
    VecN y = u;
    for (int i = 0; i < int(u.size()); ++i) {
      const T x0 = phi_(0, 0) * x_(0, i) + phi_(0, 1) * x_(1, i) + gamma_(0) * u(i);
      const T x1 = phi_(1, 0) * x_(0, i) + phi_(1, 1) * x_(1, i) + gamma_(1) * u(i);
      x_(0, i) = x0;
      x_(1, i) = x1;
      y(i) = x0;
    }
    return y;
  }
  /// Start at rest on the value u (no start-up transient).
  /// Start at rest on the value u (no start-up transient); u also sets the channel count.
  void reset(const VecN& u = filled<VecN>(T(0))) {
    x_ = PerChannel<T, 2, N>::Zero(2, u.size());
    x_.row(0) = u.transpose();
  }

 private:
  void discretize(double dt) {
    Eigen::Matrix<double, 3, 3> z = Eigen::Matrix<double, 3, 3>::Zero();
    const double w = design_.cutoff;
    if (design_.order == 1) {
      z(0, 0) = -w;
      z(0, 2) = w;
    } else {
      z(0, 1) = 1.0;
      z(1, 0) = -w * w;
      z(1, 1) = -2.0 * design_.damping * w;
      z(1, 2) = w * w;
    }
    const Eigen::Matrix<double, 3, 3> e = expm<3>(Eigen::Matrix<double, 3, 3>(z * dt));
    phi_ = e.topLeftCorner<2, 2>().cast<T>();
    gamma_ = e.topRightCorner<2, 1>().cast<T>();
  }

  /// Whether precomputed matrices have the unit DC gain of the zero-order hold of every such
  /// filter, ω_c / (s + ω_c) and ω_c² / (s² + 2ζω_c s + ω_c²): its steady state is x = (1, 0), so
  /// (I − Φ)(1, 0)ᵀ = Γ, and its first step from rest is positive, Γ(0) > 0. All-zero, scaled or
  /// garbled matrices (which would filter e to zero and switch the FTC loop off) fail it; another
  /// cutoff's pass. The tolerance, 1e-6, is above the host's expm error (about 1e-12 for a stiff
  /// 2nd order) and the rounding of the matrices to float (about 1e-7).
  static bool unit_dc_gain(const Discrete& m) {
    using std::abs;
    const T tol = T(1e-6);
    return m.gamma(0) > T(0) && abs(m.gamma(0) + m.phi(0, 0) - T(1)) <= tol &&
           abs(m.gamma(1) + m.phi(1, 0)) <= tol * (T(1) + abs(m.phi(1, 0)));  // order 1: both zero
  }

  PrefilterDesign design_;
  double dt_ = 0.0;
  ConfigStatus status_;
  Eigen::Matrix<T, 2, 2> phi_ = Eigen::Matrix<T, 2, 2>::Zero();
  Eigen::Matrix<T, 2, 1> gamma_ = Eigen::Matrix<T, 2, 1>::Zero();
  PerChannel<T, 2, N> x_ = PerChannel<T, 2, N>::Zero(2, initial_size<N>);
};

}  // namespace gpiftc
