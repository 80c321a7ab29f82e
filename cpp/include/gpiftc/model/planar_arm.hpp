// gpiftc/model/planar_arm.hpp: the 2-link planar arm of Kelly & Santibáñez (the "Pelican"
// prototype of their textbook), angles from the downward vertical.
#pragma once

#include "euler_lagrange.hpp"

namespace gpiftc {

template <class T>
struct PlanarArmParameters {
  T m1 = T(6.5225), m2 = T(2.0458);    // link masses [kg]
  T l1 = T(0.26);                      // length of link 1 [m]
  T lc1 = T(0.0983), lc2 = T(0.0229);  // centres of mass [m]
  T I1 = T(0.1213), I2 = T(0.0116);    // link inertias about their centres of mass [kg m²]
  T g = T(9.81);
  T B1 = T(0.2), B2 = T(0.1);    // viscous friction [N m s/rad]
  T Fc1 = T(0.0), Fc2 = T(0.0);  // Coulomb friction [N m]
};

template <class T>
class PlanarArm : public ModelBase<PlanarArm<T>, T> {
  using Base = ModelBase<PlanarArm<T>, T>;
  using Base::status_;

 public:
  using Base::parameter;
  using Scalar = T;
  static constexpr int dof = 2;
  static constexpr int num_parameters = 12;
  using Parameters = PlanarArmParameters<T>;
  using VecN = Vec<T, 2>;
  using MatN = Mat<T, 2>;

  explicit PlanarArm(const Parameters& p = Parameters()) : p_(p) {
    static const char* const positive[] = {"m1", "m2", "l1"};
    for (int i = 0; i < 3; ++i) detail::require_positive(status_, "planar_arm", positive[i], parameter(i));
    for (int i = 3; i < num_parameters; ++i)
      if (i == 7)
        detail::require_finite(status_, "planar_arm", parameter_name(i), parameter(i));
      else
        detail::require_nonnegative(status_, "planar_arm", parameter_name(i), parameter(i));
    if (status_.ok) validate_derived();
    detail::raise_if_failed(status_);
  }

  const Parameters& parameters() const { return p_; }

  MatN inertia(const VecN& q) const {
    const T c2 = gpiftc::cos(q(1));
    MatN H;
    H(0, 0) = p_.m1 * p_.lc1 * p_.lc1 + p_.m2 * (p_.l1 * p_.l1 + p_.lc2 * p_.lc2 + T(2) * p_.l1 * p_.lc2 * c2) + p_.I1 +
              p_.I2;
    H(0, 1) = p_.m2 * (p_.lc2 * p_.lc2 + p_.l1 * p_.lc2 * c2) + p_.I2;
    H(1, 0) = H(0, 1);
    H(1, 1) = p_.m2 * p_.lc2 * p_.lc2 + p_.I2;
    return H;
  }
  /// C(q, q̇) v with the Christoffel-symbol C of the textbook.
  VecN coriolis(const VecN& q, const VecN& dq, const VecN& v) const {
    const T h = p_.m2 * p_.l1 * p_.lc2 * gpiftc::sin(q(1));
    return VecN(-h * dq(1) * v(0) - h * (dq(0) + dq(1)) * v(1), h * dq(0) * v(0));
  }
  VecN gravity(const VecN& q) const {
    const T s12 = gpiftc::sin(q(0) + q(1));
    return VecN((p_.m1 * p_.lc1 + p_.m2 * p_.l1) * p_.g * gpiftc::sin(q(0)) + p_.m2 * p_.lc2 * p_.g * s12,
                p_.m2 * p_.lc2 * p_.g * s12);
  }
  VecN friction(const VecN& dq) const {
    return VecN(p_.B1 * dq(0) + p_.Fc1 * sign(dq(0)), p_.B2 * dq(1) + p_.Fc2 * sign(dq(1)));
  }

  static const char* parameter_name(int i) {
    static const char* const names[num_parameters] = {"m1", "m2", "l1", "lc1", "lc2", "I1",
                                                      "I2", "g",  "B1", "B2",  "Fc1", "Fc2"};
    return (i >= 0 && i < num_parameters) ? names[i] : "";
  }
  /// Pointer to parameter i of a parameter struct (index order of parameter_name()).
  static T* parameter_field(Parameters& p, int i) {
    T* const f[num_parameters] = {&p.m1, &p.m2, &p.l1, &p.lc1, &p.lc2, &p.I1,
                                  &p.I2, &p.g,  &p.B1, &p.B2,  &p.Fc1, &p.Fc2};
    return f[(i >= 0 && i < num_parameters) ? i : 0];
  }

 private:
  /// H(q) must be finite and positive definite for every q, and the gravity and Coriolis
  /// coefficients finite. With c₂ = cos q₂, H₂₂ = m₂ l_c2² + I₂ and
  /// min over q of det H = (m₁ l_c1² + I₁) H₂₂ + m₂ l₁² I₂ (at c₂ = ±1), a sum of non-negative terms.
  void validate_derived() {
    const T h22 = p_.m2 * p_.lc2 * p_.lc2 + p_.I2;
    const T h11_max = p_.m1 * p_.lc1 * p_.lc1 + p_.m2 * (p_.l1 + p_.lc2) * (p_.l1 + p_.lc2) + p_.I1 + p_.I2;
    const T det_min = (p_.m1 * p_.lc1 * p_.lc1 + p_.I1) * h22 + p_.m2 * p_.l1 * p_.l1 * p_.I2;
    const T coriolis = p_.m2 * p_.l1 * p_.lc2;
    const T gravity1 = (p_.m1 * p_.lc1 + p_.m2 * p_.l1) * p_.g, gravity2 = p_.m2 * p_.lc2 * p_.g;
    if (!is_finite(h11_max) || !is_finite(h22) || !is_finite(det_min) || !is_finite(coriolis) || !is_finite(gravity1) ||
        !is_finite(gravity2))
      status_.fail(
          GPIFTC_FIELD_MESSAGE("planar_arm: the parameters overflow the model",
                               " (max H11 = %g, H22 = %g, min det H = %g, "
                               "gravity gains %g, %g; m1=%g, m2=%g, l1=%g, lc1=%g, lc2=%g, I1=%g, I2=%g, g=%g)"),
          double(h11_max), double(h22), double(det_min), double(gravity1), double(gravity2), double(p_.m1),
          double(p_.m2), double(p_.l1), double(p_.lc1), double(p_.lc2), double(p_.I1), double(p_.I2), double(p_.g));
    else if (!(h22 > T(0)) || !(det_min > T(0)))
      status_.fail(GPIFTC_FIELD_MESSAGE("planar_arm: H(q) is singular for some q",
                                        " (H22 = m2 lc2^2 + I2 = %g, min det H = "
                                        "(m1 lc1^2 + I1) H22 + m2 l1^2 I2 = %g; lc1=%g, lc2=%g, I1=%g, I2=%g)"),
                   double(h22), double(det_min), double(p_.lc1), double(p_.lc2), double(p_.I1), double(p_.I2));
  }

  Parameters p_;
};

}  // namespace gpiftc
