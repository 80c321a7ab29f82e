// gpiftc/nominal_model.hpp: the nominal closed loop run alongside the plant (Fig. 3): the nominal
// plant (α₀, no faults, no disturbance) driven by its own copy of the nominal controller. Its
// position q_n is the reference of the outer FTC loop, eq. (11).
#pragma once

#include "integrate.hpp"
#include "saturation.hpp"

namespace gpiftc {

/// The integrator of the nominal model that gives q_n (NominalModel, run inside FtcController):
/// the plant's (same_as_plant, the default: Scenario::integrator) or its own. The paper states no
/// discretization of the nominal closed loop; semi_implicit_euler makes one forward-dynamics call
/// per tick instead of RK4's four (docs/reproduction.md, "The nominal model's integrator").
enum class NominalIntegrator { same_as_plant, rk4, semi_implicit_euler };

/// The integrator a NominalIntegrator stands for, given the plant's.
inline Integrator nominal_model_integrator(NominalIntegrator nominal, Integrator plant) {
  switch (nominal) {
    case NominalIntegrator::rk4:
      return Integrator::rk4;
    case NominalIntegrator::semi_implicit_euler:
      return Integrator::semi_implicit_euler;
    case NominalIntegrator::same_as_plant:
      break;
  }
  return plant;
}

namespace detail {
/// Whether a controller takes g(q) computed elsewhere (output_given_gravity) and tells its model.
template <class Controller, class = void>
struct takes_gravity : std::false_type {};
template <class Controller>
struct takes_gravity<Controller,
                     std::void_t<decltype(std::declval<Controller&>().output_given_gravity(
                                     std::declval<const Vec<typename Controller::T, Controller::N>&>(),
                                     std::declval<const Vec<typename Controller::T, Controller::N>&>(),
                                     std::declval<const Reference<typename Controller::T, Controller::N>&>(),
                                     std::declval<const Vec<typename Controller::T, Controller::N>&>())),
                                 decltype(std::declval<const Controller&>().model())>> : std::true_type {};
}  // namespace detail

template <class T, int N>
struct NominalOutput {
  Vec<T, N> q = filled<Vec<T, N>>(T(0));    // q_n,k
  Vec<T, N> dq = filled<Vec<T, N>>(T(0));   // q̇_n,k
  Vec<T, N> tau = filled<Vec<T, N>>(T(0));  // τ_n,k (after saturation)
};

template <class Model, class Controller>
class NominalModel {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::dof;
  using VecN = Vec<T, N>;
  using Output = NominalOutput<T, N>;

  NominalModel(const Model& model, const Controller& controller, const Saturation<T, N>& saturation, T dt,
               Integrator integrator = Integrator::rk4)
      : model_(model), controller_(controller), saturation_(saturation), dt_(dt), integrator_(integrator) {
    if (!(dt > T(0)) || !is_finite(dt))
      status_.fail(GPIFTC_FIELD_MESSAGE("nominal_model.dt", " must be positive and finite, got %g"), double(dt));
    detail::raise_if_failed(status_);
    if constexpr (N == Eigen::Dynamic)  // a fixed size starts at zero already (the members' defaults)
      state_.q = state_.dq = out_.q = out_.dq = out_.tau = zeros<VecN>(model.size());
    if constexpr (shares_gravity) share_gravity_ = detail::same_model(model_, controller_.model());
  }

  const ConfigStatus& status() const { return status_; }

  void reset(const VecN& q0, const VecN& dq0) {
    state_.q = q0;
    state_.dq = dq0;
    controller_.reset();
    tick_ = 0;
  }

  /// Output at this tick (state before integrating), then one integration step with τ_n held.
  /// A controller on the same model that takes g(q) (PD+) shares it with the integrator's first
  /// stage, where the model's forward dynamics are built from g(q): the same result, bit for bit,
  /// with one gravity evaluation fewer.
  const Output& step(const Reference<T, N>& ref) {
    out_.q = state_.q;
    out_.dq = state_.dq;
    gpiftc::set_tick(controller_, tick_++);
    if constexpr (shares_gravity) {  // one code path (firmware size): only g's source differs
      const VecN gravity = model_.gravity(state_.q);
      const VecN controller_gravity = share_gravity_ ? gravity : controller_.model().gravity(state_.q);
      out_.tau = saturation_.apply(controller_.output_given_gravity(state_.q, state_.dq, ref, controller_gravity));
      controller_.update(out_.tau);
      integrate_step_from(integrator_, model_, state_, out_.tau, dt_,
                          acceleration_given_gravity(model_, state_.q, state_.dq, out_.tau, gravity));
    } else {
      out_.tau = saturation_.apply(controller_.output(state_.q, state_.dq, ref));
      controller_.update(out_.tau);
      integrate_step(integrator_, model_, state_, out_.tau, dt_);
    }
    return out_;
  }
  /// Whether step() shares g(q) between the controller and the integrator (see step()).
  bool shares_gravity_evaluation() const { return share_gravity_; }
  const MechanicalState<T, N>& state() const { return state_; }

 private:
  // Models with their own forward dynamics (a URDF robot's) do not form q̈ from g(q): nothing to share.
  static constexpr bool shares_gravity =
      detail::takes_gravity<Controller>::value && !detail::has_forward_dynamics<Model>::value;

  Model model_;
  Controller controller_;
  Saturation<T, N> saturation_;
  T dt_;
  Integrator integrator_;
  ConfigStatus status_;
  MechanicalState<T, N> state_;
  Output out_;
  long long tick_ = 0;
  bool share_gravity_ = false;
};

}  // namespace gpiftc
