// gpiftc/integrate.hpp: fixed-step integration of an Euler–Lagrange model with the torque held
// constant over the step (zero-order hold, as a digital controller applies it).
#pragma once

#include "model/euler_lagrange.hpp"

namespace gpiftc {

enum class Integrator { rk4, semi_implicit_euler };

template <class T, int N>
struct MechanicalState {
  Vec<T, N> q = filled<Vec<T, N>>(T(0));
  Vec<T, N> dq = filled<Vec<T, N>>(T(0));
};

/// Classic four-stage Runge–Kutta on (q, q̇), τ held, from the first stage's q̈ at x (k1v).
template <class Model>
inline void rk4_step_from(const Model& model, MechanicalState<typename Model::Scalar, Model::dof>& x,
                          const Vec<typename Model::Scalar, Model::dof>& tau, typename Model::Scalar dt,
                          const Vec<typename Model::Scalar, Model::dof>& k1v) {
  using T = typename Model::Scalar;
  using V = Vec<T, Model::dof>;
  const T h2 = dt / T(2);
  const V k1q = x.dq;
  const V k2q = x.dq + h2 * k1v;
  const V k2v = acceleration(model, V(x.q + h2 * k1q), k2q, tau);
  const V k3q = x.dq + h2 * k2v;
  const V k3v = acceleration(model, V(x.q + h2 * k2q), k3q, tau);
  const V k4q = x.dq + dt * k3v;
  const V k4v = acceleration(model, V(x.q + dt * k3q), k4q, tau);
  x.q += dt / T(6) * (k1q + T(2) * k2q + T(2) * k3q + k4q);
  x.dq += dt / T(6) * (k1v + T(2) * k2v + T(2) * k3v + k4v);
}

/// Classic four-stage Runge–Kutta on (q, q̇), τ held.
template <class Model>
inline void rk4_step(const Model& model, MechanicalState<typename Model::Scalar, Model::dof>& x,
                     const Vec<typename Model::Scalar, Model::dof>& tau, typename Model::Scalar dt) {
  rk4_step_from(model, x, tau, dt, acceleration(model, x.q, x.dq, tau));
}

/// Semi-implicit (symplectic) Euler: q̇⁺ = q̇ + dt q̈(q, q̇), q⁺ = q + dt q̇⁺.
template <class T, int N>
inline void semi_implicit_euler_step_from(MechanicalState<T, N>& x, T dt, const Vec<T, N>& ddq) {
  x.dq += dt * ddq;
  x.q += dt * x.dq;
}
template <class Model>
inline void semi_implicit_euler_step(const Model& model, MechanicalState<typename Model::Scalar, Model::dof>& x,
                                     const Vec<typename Model::Scalar, Model::dof>& tau, typename Model::Scalar dt) {
  semi_implicit_euler_step_from(x, dt, acceleration(model, x.q, x.dq, tau));
}

/// One step of `method` from the q̈ at x (acceleration at (x.q, x.dq, τ), computed by the caller).
template <class Model>
inline void integrate_step_from(Integrator method, const Model& model,
                                MechanicalState<typename Model::Scalar, Model::dof>& x,
                                const Vec<typename Model::Scalar, Model::dof>& tau, typename Model::Scalar dt,
                                const Vec<typename Model::Scalar, Model::dof>& ddq) {
  if (method == Integrator::rk4)
    rk4_step_from(model, x, tau, dt, ddq);
  else
    semi_implicit_euler_step_from(x, dt, ddq);
}

template <class Model>
inline void integrate_step(Integrator method, const Model& model,
                           MechanicalState<typename Model::Scalar, Model::dof>& x,
                           const Vec<typename Model::Scalar, Model::dof>& tau, typename Model::Scalar dt) {
  integrate_step_from(method, model, x, tau, dt, acceleration(model, x.q, x.dq, tau));
}

}  // namespace gpiftc
