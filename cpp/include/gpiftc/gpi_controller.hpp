// gpiftc/gpi_controller.hpp: the GPI observer-based tracking controller, eq. (3),
//   τ = H(q) [−2ζωₙ ê₂ − ωₙ² e − ẑ₁],   e = q − q_d,
// with its GPI observer fed y = e and u = H⁻¹(q) τ. Only the inertia matrix of the model is used.
#pragma once

#include "observer.hpp"
#include "model/euler_lagrange.hpp"

namespace gpiftc {

/// What the observer is told the input was: the commanded torque (the paper's H⁻¹τ) or the
/// torque the actuator really applied after saturation (no windup).
enum class ObserverInput { commanded, applied };

template <class T, int N, int MaxOrder = 6>
struct GpiControllerGains {
  Vec<T, N> zeta = Vec<T, N>::Constant(T(10));     // ζ of §4.3
  Vec<T, N> omega_n = Vec<T, N>::Constant(T(60));  // ωₙ of §4.3 [rad/s]
  ObserverGains<N, MaxOrder> observer = ObserverGains<N, MaxOrder>::paper();
  Discretization discretization = Discretization::zoh;
  ObserverInput observer_input = ObserverInput::commanded;
};

namespace detail {
template <class T, int N>
void validate_pc(ConfigStatus& s, const char* block, const Vec<T, N>& zeta, const Vec<T, N>& omega_n) {
  for (int i = 0; i < N; ++i) {
    if (!(zeta(i) > T(0)) || !is_finite(zeta(i)))
      s.fail("%s.zeta[%d] must be positive and finite (eq. 5 Hurwitz), got %g", block, i, double(zeta(i)));
    if (!(omega_n(i) > T(0)) || !is_finite(omega_n(i)))
      s.fail("%s.omega_n[%d] must be positive and finite (eq. 5 Hurwitz), got %g", block, i, double(omega_n(i)));
  }
}
}  // namespace detail

/// The GPI observer-based law of eqs. (3) and (13) before the inertia:
/// v = −2ζωₙ ê₂ − ωₙ² e − ẑ₁ from the observer's prior estimates and the current error e.
/// The nominal GPI controller and the FTC law are this same law on different errors.
template <class T, int N, int MaxOrder>
Vec<T, N> gpi_law(const Vec<T, N>& zeta, const Vec<T, N>& omega_n, const GpiObserver<T, N, MaxOrder>& observer,
                  const Vec<T, N>& e) {
  return -T(2) * zeta.cwiseProduct(omega_n).cwiseProduct(observer.e2()) - omega_n.cwiseProduct(omega_n).cwiseProduct(e) -
         observer.z(1);
}

template <class Model, int MaxOrder = 6>
class GpiController {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::dof;
  using VecN = Vec<T, N>;
  using Gains = GpiControllerGains<T, N, MaxOrder>;
  using Observer = GpiObserver<T, N, MaxOrder>;

  GpiController(const Model& model, const Gains& gains, double dt)
      : model_(model), gains_(gains), observer_(gains.observer, dt, gains.discretization, false) {
    detail::validate_pc(status_, "gpi_controller", gains_.zeta, gains_.omega_n);
    if (!observer_.is_valid()) status_.fail("gpi_controller.%s", observer_.status().message);
    detail::raise_if_failed(status_);
  }

  const ConfigStatus& status() const { return status_; }
  bool is_valid() const { return status_.ok; }
  const Gains& gains() const { return gains_; }
  const Observer& observer() const { return observer_; }
  const Model& model() const { return model_; }
  bool state_finite() const { return observer_.state_finite(); }

  /// Torque at this tick (eq. 3), from the prior estimates and the current error.
  VecN output(const VecN& q, const VecN& /*qd*/, const Reference<T, N>& ref) {
    q_ = q;
    e_ = q - ref.q;
    v_ = gpi_law(gains_.zeta, gains_.omega_n, observer_, e_);
    return model_.inertia(q) * v_;
  }
  /// Advance the observer with (e_k, u_k); tau_applied is the saturated torque of this tick.
  void update(const VecN& tau_applied) {
    if (gains_.observer_input == ObserverInput::commanded) observer_.update(e_, v_);
    else observer_.update(e_, solve_inertia(model_, q_, tau_applied));
  }
  void reset() {
    observer_.reset();
    q_.setZero();
    e_.setZero();
    v_.setZero();
  }

 private:
  Model model_;
  Gains gains_;
  Observer observer_;
  ConfigStatus status_;
  VecN q_ = VecN::Zero(), e_ = VecN::Zero(), v_ = VecN::Zero();
};

}  // namespace gpiftc
