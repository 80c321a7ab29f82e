// gpiftc/pd_plus.hpp: the PD+ tracking controller, eqs. (20)–(21),
//   τ = K_p q̃ + K_v q̃̇ + H(q) q̈_d + C(q, q̇) q̇_d + g(q),   q̃ = q_d − q.
// It uses the nominal model it was built with; friction is not compensated (as in eq. 21).
#pragma once

#include "model/euler_lagrange.hpp"

namespace gpiftc {

template <class T, int N>
struct PdPlusGains {
  Vec<T, N> kp = filled<Vec<T, N>>(T(100));  // K_p of §4.4
  Vec<T, N> kv = filled<Vec<T, N>>(T(50));   // K_v of §4.4
};

template <class Model>
class PdPlus {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::dof;
  using VecN = Vec<T, N>;
  using Gains = PdPlusGains<T, N>;

  PdPlus(const Model& model, const Gains& gains) : model_(model), gains_(gains) {
    const int n = model.size();
    detail::require_size(status_, "pd_plus.kp", gains_.kp, n);
    detail::require_size(status_, "pd_plus.kv", gains_.kv, n);
    for (int i = 0; i < n && status_.ok; ++i) {
      if (!(gains_.kp(i) > T(0)) || !is_finite(gains_.kp(i)))
        status_.fail(GPIFTC_FIELD_MESSAGE("pd_plus.kp", "[%d] must be positive and finite, got %g"), i,
                     double(gains_.kp(i)));
      if (!(gains_.kv(i) > T(0)) || !is_finite(gains_.kv(i)))
        status_.fail(GPIFTC_FIELD_MESSAGE("pd_plus.kv", "[%d] must be positive and finite, got %g"), i,
                     double(gains_.kv(i)));
    }
    detail::raise_if_failed(status_);
  }

  const ConfigStatus& status() const { return status_; }
  bool is_valid() const { return status_.ok; }
  const Gains& gains() const { return gains_; }
  const Model& model() const { return model_; }

  /// Torque at this tick. A model with feedforward() (one pass for H q̈_d + C q̇_d + g, a URDF
  /// robot) evaluates the model terms with it, without forming H.
  VecN output(const VecN& q, const VecN& dq, const Reference<T, N>& ref) {
    if constexpr (detail::has_feedforward<Model>::value)
      return gains_.kp.cwiseProduct(ref.q - q) + gains_.kv.cwiseProduct(ref.dq - dq) +
             model_.feedforward(q, dq, ref.dq, ref.ddq);
    else
      return output(q, dq, ref, model_.inertia(q));
  }
  /// The same with H(q) of this model at this q already computed (the FTC law's, ftc.hpp): the
  /// same torque, one inertia evaluation fewer (unused with feedforward()).
  VecN output(const VecN& q, const VecN& dq, const Reference<T, N>& ref, const Mat<T, N>& inertia) {
    if constexpr (detail::has_feedforward<Model>::value)
      return output(q, dq, ref);
    else
      return torque(q, dq, ref, inertia, model_.gravity(q));
  }
  /// The same with g(q) of this model at this q already computed (the nominal model's, for its
  /// first integration stage, nominal_model.hpp): one gravity evaluation fewer.
  VecN output_given_gravity(const VecN& q, const VecN& dq, const Reference<T, N>& ref, const VecN& gravity) {
    return torque(q, dq, ref, model_.inertia(q), gravity);
  }
  /// ∂τ/∂q_d · x: the torque a shift x of the reference position adds, K_p x (the fault estimate
  /// of an FTC loop that injects into the reference; H, the inertia at this tick, is not needed).
  VecN reference_stiffness(const Mat<T, N>& /*inertia*/, const VecN& x) const { return gains_.kp.cwiseProduct(x); }
  /// PD+ is static: nothing to advance.
  void update(const VecN& /*tau_applied*/) {}
  void reset() {}

 private:
  VecN torque(const VecN& q, const VecN& dq, const Reference<T, N>& ref, const Mat<T, N>& inertia,
              const VecN& gravity) const {
    return gains_.kp.cwiseProduct(ref.q - q) + gains_.kv.cwiseProduct(ref.dq - dq) + inertia * ref.ddq +
           model_.coriolis(q, dq, ref.dq) + gravity;
  }

  Model model_;
  Gains gains_;
  ConfigStatus status_;
};

}  // namespace gpiftc
