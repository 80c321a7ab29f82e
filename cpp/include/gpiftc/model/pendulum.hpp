// gpiftc/model/pendulum.hpp: the paper's geared pendulum, eq. (19):
//   [J + L²/N² (M/3 + m)] θ̈ + (1/N)(M/2 + m) g L sin θ + B θ̇ + F_c sign(θ̇) = τ.
#pragma once

#include "euler_lagrange.hpp"

namespace gpiftc {

/// Pendulum parameters; defaults are §4.1 of the paper. B and F_c are not given there: the defaults
/// are this project's documented choice (docs/reproduction.md).
template <class T>
struct PendulumParameters {
  T L = T(0.24);    // bar length [m]
  T M = T(0.0883);  // bar mass [kg]
  T m = T(0.05);    // extra (tip) mass [kg]
  T N = T(26);      // gear ratio [-]
  T J = T(0.0079);  // motor-side moment of inertia [kg m²]
  T g = T(9.8);     // gravity [m/s²]
  T B = T(0.01);    // viscous friction [N m s/rad]   (not in the paper)
  T Fc = T(0.01);   // Coulomb friction [N m]          (not in the paper)
};

template <class T>
class Pendulum : public ModelBase<Pendulum<T>, T> {
  using Base = ModelBase<Pendulum<T>, T>;
  using Base::status_;

 public:
  using Base::parameter;
  using Scalar = T;
  static constexpr int dof = 1;
  static constexpr int num_parameters = 8;
  using Parameters = PendulumParameters<T>;
  using VecN = Vec<T, 1>;
  using MatN = Mat<T, 1>;

  explicit Pendulum(const Parameters& p = Parameters()) : p_(p) {
    validate();
    if (status_.ok) derive();
    detail::raise_if_failed(status_);
  }

  const Parameters& parameters() const { return p_; }

  MatN inertia(const VecN&) const { return MatN::Constant(inertia_); }
  /// H⁻¹ rhs: H is constant, so its inverse is computed once (a multiply instead of a division
  /// in each RK4 stage).
  VecN solve_inertia(const VecN&, const VecN& rhs) const { return rhs * inverse_inertia_; }
  VecN coriolis(const VecN&, const VecN&, const VecN&) const { return VecN::Zero(); }
  VecN gravity(const VecN& q) const { return VecN::Constant(gravity_gain_ * gpiftc::sin(q(0))); }
  VecN friction(const VecN& dq) const { return VecN::Constant(p_.B * dq(0) + p_.Fc * sign(dq(0))); }
  bool frictionless() const { return frictionless_; }

  static const char* parameter_name(int i) {
    static const char* const names[num_parameters] = {"L", "M", "m", "N", "J", "g", "B", "Fc"};
    return (i >= 0 && i < num_parameters) ? names[i] : "";
  }
  /// Pointer to parameter i of a parameter struct (index order of parameter_name()).
  static T* parameter_field(Parameters& p, int i) {
    T* const f[num_parameters] = {&p.L, &p.M, &p.m, &p.N, &p.J, &p.g, &p.B, &p.Fc};
    return f[(i >= 0 && i < num_parameters) ? i : 0];
  }

 private:
  void validate() {
    detail::require_positive(status_, "pendulum", "L", p_.L);
    detail::require_nonnegative(status_, "pendulum", "M", p_.M);
    detail::require_nonnegative(status_, "pendulum", "m", p_.m);
    detail::require_positive(status_, "pendulum", "N", p_.N);
    detail::require_positive(status_, "pendulum", "J", p_.J);
    detail::require_finite(status_, "pendulum", "g", p_.g);
    detail::require_nonnegative(status_, "pendulum", "B", p_.B);
    detail::require_nonnegative(status_, "pendulum", "Fc", p_.Fc);
  }
  /// H_n and G_n of eq. (19), refused when finite parameters overflow them (the model would
  /// compute NaN/inf at every tick).
  void derive() {
    inertia_ = p_.J + p_.L * p_.L / (p_.N * p_.N) * (p_.M / T(3) + p_.m);
    inverse_inertia_ = T(1) / inertia_;
    gravity_gain_ = (p_.M / T(2) + p_.m) * p_.g * p_.L / p_.N;
    frictionless_ = p_.B == T(0) && p_.Fc == T(0);
    if (!(inertia_ > T(0)) || !is_finite(inertia_) || !is_finite(inverse_inertia_))
      status_.fail(GPIFTC_FIELD_MESSAGE("pendulum: the parameters overflow the inertia",
                                        " H = J + L^2/N^2 (M/3 + m) = %g (L=%g, N=%g, M=%g, m=%g, J=%g)"),
                   double(inertia_), double(p_.L), double(p_.N), double(p_.M), double(p_.m), double(p_.J));
    if (!is_finite(gravity_gain_))
      status_.fail(GPIFTC_FIELD_MESSAGE("pendulum: the parameters overflow the gravity gain",
                                        " (M/2 + m) g L / N = %g (M=%g, m=%g, g=%g, L=%g, N=%g)"),
                   double(gravity_gain_), double(p_.M), double(p_.m), double(p_.g), double(p_.L), double(p_.N));
  }

  Parameters p_;
  T inertia_ = T(1);
  T inverse_inertia_ = T(1);
  T gravity_gain_ = T(0);
  bool frictionless_ = false;  // B = F_c = 0 (the paper's nominal model)
};

/// Found by argument-dependent lookup from acceleration() and the observer inputs, ahead of the
/// generic solve_inertia<Model> of euler_lagrange.hpp.
template <class T>
Vec<T, 1> solve_inertia(const Pendulum<T>& model, const Vec<T, 1>& q, const Vec<T, 1>& rhs) {
  return model.solve_inertia(q, rhs);
}

}  // namespace gpiftc
