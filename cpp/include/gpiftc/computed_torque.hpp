// gpiftc/computed_torque.hpp: the computed-torque (inverse-dynamics) tracking controller,
//   τ = H(q) (q̈_d + K_v q̃̇ + K_p q̃) + C(q, q̇) q̇ + g(q) [+ friction(q̇)],   q̃ = q_d − q.
// On an exact model it turns the plant into q̃̈ + K_v q̃̇ + K_p q̃ = 0 on every joint, and a constant
// torque f on the plant into the steady error q − q_d = H(q)⁻¹ f / K_p (PD+: f / K_p).
// It uses the nominal model it was built with. Friction of that model is compensated only when
// compensate_friction is set (default off, as PD+ of eq. 21: friction stays part of the
// uncertainty the FTC loop absorbs; the default nominal model has none anyway).
#pragma once

#include "model/euler_lagrange.hpp"

namespace gpiftc {

/// K_p, K_v act on the error before the inertia: per joint, q̃̈ + K_v q̃̇ + K_p q̃ = 0. The defaults
/// make that critically damped at ω = 60 rad/s (K_p = ω² [1/s²], K_v = 2ω [1/s]): the ωₙ of the
/// paper's GPI controller (§4.3), whose law τ = H(q) v has the same K_p = ωₙ² on e, with both
/// poles at −ω instead of ζ = 10. ω dt = 0.006 at 10 kHz.
template <class T, int N>
struct ComputedTorqueGains {
  Vec<T, N> kp = filled<Vec<T, N>>(T(3600));  // K_p = ω² [1/s²]
  Vec<T, N> kv = filled<Vec<T, N>>(T(120));   // K_v = 2ω [1/s]
  bool compensate_friction = false;           // add the model's friction(q̇) to τ
};

template <class Model>
class ComputedTorque {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::dof;
  using VecN = Vec<T, N>;
  using Gains = ComputedTorqueGains<T, N>;

  ComputedTorque(const Model& model, const Gains& gains) : model_(model), gains_(gains) {
    const int n = model.size();
    detail::require_size(status_, "computed_torque.kp", gains_.kp, n);
    detail::require_size(status_, "computed_torque.kv", gains_.kv, n);
    for (int i = 0; i < n && status_.ok; ++i) {
      if (!(gains_.kp(i) > T(0)) || !is_finite(gains_.kp(i)))
        status_.fail("computed_torque.kp[%d] must be positive and finite, got %g", i, double(gains_.kp(i)));
      if (!(gains_.kv(i) > T(0)) || !is_finite(gains_.kv(i)))
        status_.fail("computed_torque.kv[%d] must be positive and finite, got %g", i, double(gains_.kv(i)));
    }
    detail::raise_if_failed(status_);
  }

  const ConfigStatus& status() const { return status_; }
  bool is_valid() const { return status_.ok; }
  const Gains& gains() const { return gains_; }
  const Model& model() const { return model_; }

  /// Torque at this tick.
  VecN output(const VecN& q, const VecN& dq, const Reference<T, N>& ref) {
    return output(q, dq, ref, model_.inertia(q));
  }
  /// The same with H(q) of this model at this q already computed (the FTC law's, ftc.hpp): the
  /// same torque, one inertia evaluation fewer.
  VecN output(const VecN& q, const VecN& dq, const Reference<T, N>& ref, const Mat<T, N>& inertia) {
    const VecN v = ref.ddq + gains_.kv.cwiseProduct(ref.dq - dq) + gains_.kp.cwiseProduct(ref.q - q);
    VecN tau = inertia * v + bias(model_, q, dq);
    if (gains_.compensate_friction) tau += model_.friction(dq);
    return tau;
  }
  /// ∂τ/∂q_d · x = H(q) K_p x, given the inertia H(q) at this tick.
  VecN reference_stiffness(const Mat<T, N>& inertia, const VecN& x) const {
    return inertia * VecN(gains_.kp.cwiseProduct(x));
  }
  /// Computed torque is static: nothing to advance.
  void update(const VecN& /*tau_applied*/) {}
  void reset() {}

 private:
  Model model_;
  Gains gains_;
  ConfigStatus status_;
};

}  // namespace gpiftc
