// gpiftc/callback_controller.hpp: a nominal controller given as plain C functions with a context
// pointer: a user-written C or C++ function, or (through the bindings' trampoline) a Python
// callable. It is an inner controller like PdPlus: the cascade only sees its output(q, q̇, ref).
// Double precision only (the functions take double arrays).
#pragma once

#include "core.hpp"

#include <limits>
#include <type_traits>

namespace gpiftc {

/// The functions of a CallbackController; each takes `context` first and returns 0 on success.
/// They must not throw (the real-time path is noexcept in spirit): report a failure by returning
/// nonzero. `tick` is the cascade's tick k (t = k dt) the call is for; n the joint count.
///   output: τ (n values into tau) at q, q̇ and the reference q_d, q̇_d, q̈_d. Required.
///   update: the torque applied after saturation, once per tick after output (null: none).
///   reset:  back to time 0 (null: none).
/// A nonzero output, or a non-finite τ, is held by the cascade as step_diverged; a nonzero update
/// or reset makes the controller output NaN (its state is unknown) until a successful reset.
struct ControllerCallbacks {
  int (*output)(void* context, long long tick, int n, const double* q, const double* dq, const double* q_d,
                const double* dq_d, const double* ddq_d, double* tau) = nullptr;
  int (*update)(void* context, long long tick, int n, const double* tau_applied) = nullptr;
  int (*reset)(void* context) = nullptr;
  void* context = nullptr;
  template <class V>
  static void fields(V&& v) {
    v("output", &ControllerCallbacks::output);
    v("update", &ControllerCallbacks::update);
    v("reset", &ControllerCallbacks::reset);
    v("context", &ControllerCallbacks::context);
  }
};

template <class Model>
class CallbackController {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::dof;
  using VecN = Vec<T, N>;
  static_assert(std::is_same<T, double>::value, "CallbackController: the callbacks take double arrays");

  CallbackController(const Model& model, const ControllerCallbacks& callbacks)
      : n_(model.size()), callbacks_(callbacks) {
    if (!callbacks_.output) status_.fail("callback.output must be a function, got a null pointer");
    detail::raise_if_failed(status_);
  }

  const ConfigStatus& status() const { return status_; }
  bool is_valid() const { return status_.ok; }
  const ControllerCallbacks& callbacks() const { return callbacks_; }
  /// The cascade says which tick the next output() and update() are for (core.hpp, set_tick).
  void set_tick(long long k) { tick_ = k; }
  /// False after a failed update or reset, until a successful reset.
  bool state_finite() const { return state_ok_; }

  /// Torque at this tick: NaN on every joint when the callback fails.
  VecN output(const VecN& q, const VecN& dq, const Reference<T, N>& ref) {
    VecN tau = VecN::Constant(n_, std::numeric_limits<T>::quiet_NaN());
    if (!state_ok_ || !callbacks_.output) return tau;
    if (callbacks_.output(callbacks_.context, tick_, n_, q.data(), dq.data(), ref.q.data(), ref.dq.data(),
                          ref.ddq.data(), tau.data()) != 0)
      tau.setConstant(std::numeric_limits<T>::quiet_NaN());
    return tau;
  }
  void update(const VecN& tau_applied) {
    if (state_ok_ && callbacks_.update && callbacks_.update(callbacks_.context, tick_, n_, tau_applied.data()) != 0)
      state_ok_ = false;
  }
  void reset() {
    tick_ = 0;
    state_ok_ = !callbacks_.reset || callbacks_.reset(callbacks_.context) == 0;
  }

 private:
  int n_;
  ControllerCallbacks callbacks_;
  ConfigStatus status_;
  long long tick_ = 0;
  bool state_ok_ = true;
};

}  // namespace gpiftc
