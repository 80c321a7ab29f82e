// gpiftc/model/euler_lagrange.hpp: the Euler–Lagrange model interface, eq. (1),
//   H(q) q̈ + C(q, q̇) q̇ + g(q) + friction(q̇) = τ.
//
// A model type M provides
//   using Scalar; static constexpr int dof;
//   Mat inertia(q)                    H(q)
//   Vec coriolis(q, dq, v)            C(q, q̇) v
//   Vec gravity(q)                    g(q)
//   Vec friction(dq)                  viscous + Coulomb friction
//   static constexpr int num_parameters; static const char* parameter_name(int);
//   using Parameters; const Parameters& parameters() const; explicit M(const Parameters&);
//   static Scalar* parameter_field(Parameters&, int);        pointer to parameter i of a struct
// and may provide (optional members, used where present)
//   Vec bias(q, dq)                   C(q, q̇) q̇ + g(q) in one pass
//   Vec feedforward(q, dq, v, a)      H(q) a + C(q, q̇) v + g(q) in one pass (PD+'s model terms)
//   bool frictionless()               friction(q̇) is zero for every q̇: the dynamics skip it
// and derives from ModelBase<M, Scalar>, which adds, written once for every model,
//   Scalar parameter(int) const;  M with_parameter(int, Scalar) const;   (for parameter faults, eq. 10)
//   const ConfigStatus& status() const;  bool is_valid() const;
// Models are immutable values: a parameter fault makes a second model, it never edits one.
#pragma once

#include "../core.hpp"
#include "../trig.hpp"

#include <cstring>

namespace gpiftc {

/// H⁻¹ rhs for a given inertia matrix H, without forming a heap object (closed-form inverse up
/// to 4×4, LDLT beyond).
template <class T, int N>
inline Vec<T, N> solve_with_inertia(const Mat<T, N>& inertia, const Vec<T, N>& rhs) {
  if constexpr (N == 1) {
    return rhs / inertia(0, 0);
  } else if constexpr (N != Eigen::Dynamic && N <= 4) {
    return inertia.inverse() * rhs;
  } else {
    return inertia.ldlt().solve(rhs);
  }
}

/// H(q)⁻¹ rhs.
template <class Model>
inline Vec<typename Model::Scalar, Model::dof> solve_inertia(const Model& model,
                                                             const Vec<typename Model::Scalar, Model::dof>& q,
                                                             const Vec<typename Model::Scalar, Model::dof>& rhs) {
  return solve_with_inertia<typename Model::Scalar, Model::dof>(model.inertia(q), rhs);
}

namespace detail {
template <class Model, class = void>
struct has_frictionless : std::false_type {};
template <class Model>
struct has_frictionless<Model, std::void_t<decltype(std::declval<const Model&>().frictionless())>> : std::true_type {};
/// Whether a model tells that its friction is zero (model.frictionless(), where it has one).
template <class Model>
bool frictionless(const Model& model) {
  if constexpr (has_frictionless<Model>::value)
    return model.frictionless();
  else
    return false;
}
}  // namespace detail

/// Forward dynamics with g(q) at this q already computed: q̈ = H(q)⁻¹ (τ − C(q,q̇) q̇ − g − friction(q̇)).
/// A frictionless model (the paper's nominal model) skips the friction term.
template <class Model>
inline Vec<typename Model::Scalar, Model::dof> acceleration_given_gravity(
    const Model& model, const Vec<typename Model::Scalar, Model::dof>& q,
    const Vec<typename Model::Scalar, Model::dof>& dq, const Vec<typename Model::Scalar, Model::dof>& tau,
    const Vec<typename Model::Scalar, Model::dof>& gravity) {
  Vec<typename Model::Scalar, Model::dof> rhs = tau - model.coriolis(q, dq, dq) - gravity;
  if (!detail::frictionless(model)) rhs -= model.friction(dq);
  return solve_inertia(model, q, rhs);
}

/// Forward dynamics: q̈ = H(q)⁻¹ (τ − C(q,q̇) q̇ − g(q) − friction(q̇)). A model with its own
/// forward_dynamics() (a URDF robot: CRBA and sparse Cholesky) overloads this.
template <class Model>
inline Vec<typename Model::Scalar, Model::dof> acceleration(const Model& model,
                                                            const Vec<typename Model::Scalar, Model::dof>& q,
                                                            const Vec<typename Model::Scalar, Model::dof>& dq,
                                                            const Vec<typename Model::Scalar, Model::dof>& tau) {
  return acceleration_given_gravity(model, q, dq, tau, model.gravity(q));
}

namespace detail {
template <class Model, class = void>
struct has_robot : std::false_type {};
template <class Model>
struct has_robot<Model, std::void_t<decltype(&std::declval<const Model&>().robot())>> : std::true_type {};

/// Whether two models compute the same dynamics bit for bit: the same joints and parameters (and,
/// for a URDF model, the same loaded robot).
template <class Model>
bool same_model(const Model& a, const Model& b) {
  if (a.size() != b.size() || a.parameter_count() != b.parameter_count()) return false;
  if constexpr (has_robot<Model>::value)
    if (&a.robot() != &b.robot()) return false;
  for (int i = 0; i < a.parameter_count(); ++i)
    if (!(a.parameter(i) == b.parameter(i))) return false;
  return true;
}
template <class Model, class = void>
struct has_forward_dynamics : std::false_type {};
template <class Model>
struct has_forward_dynamics<Model, std::void_t<decltype(&Model::forward_dynamics)>> : std::true_type {};
template <class Model, class = void>
struct has_bias : std::false_type {};
template <class Model>
struct has_bias<Model, std::void_t<decltype(std::declval<const Model&>().bias(
                           std::declval<const Vec<typename Model::Scalar, Model::dof>&>(),
                           std::declval<const Vec<typename Model::Scalar, Model::dof>&>()))>> : std::true_type {};
template <class Model, class = void>
struct has_feedforward : std::false_type {};
template <class Model>
struct has_feedforward<Model, std::void_t<decltype(std::declval<const Model&>().feedforward(
                                  std::declval<const Vec<typename Model::Scalar, Model::dof>&>(),
                                  std::declval<const Vec<typename Model::Scalar, Model::dof>&>(),
                                  std::declval<const Vec<typename Model::Scalar, Model::dof>&>(),
                                  std::declval<const Vec<typename Model::Scalar, Model::dof>&>()))>> : std::true_type {
};
}  // namespace detail

/// C(q, q̇) q̇ + g(q): the model's own bias() where it has one (one RNEA pass for a URDF robot).
template <class Model>
Vec<typename Model::Scalar, Model::dof> bias(const Model& model, const Vec<typename Model::Scalar, Model::dof>& q,
                                             const Vec<typename Model::Scalar, Model::dof>& dq) {
  if constexpr (detail::has_bias<Model>::value)
    return model.bias(q, dq);
  else
    return model.coriolis(q, dq, dq) + model.gravity(q);
}

/// What every model shares: its ConfigStatus and its parameters by index (the index order of
/// Derived::parameter_name()), through Derived::parameters(), Derived::parameter_field() and the
/// validating constructor Derived(Parameters).
template <class Derived, class T>
class ModelBase {
 public:
  const ConfigStatus& status() const { return status_; }
  bool is_valid() const { return status_.ok; }
  /// The number of joints (Derived::dof; a runtime-sized model, dof = Eigen::Dynamic, hides this
  /// with its own).
  int size() const { return Derived::dof; }
  /// The number of parameters (Derived::num_parameters; a model whose parameters are known only at
  /// run time hides this with its own, as it does parameter_name()).
  int parameter_count() const { return Derived::num_parameters; }

  /// Parameter i (parameter 0 when i is out of range; with_parameter() refuses such an i).
  T parameter(int i) const {
    typename Derived::Parameters p = self().parameters();
    return *Derived::parameter_field(p, i);
  }
  /// A copy with parameter i set to value (eq. 10: α = α₀ + Δα), validated like any model. An
  /// index out of range is refused (ConfigError, or an invalid copy with -fno-exceptions): it never
  /// silently edits parameter 0.
  Derived with_parameter(int i, T value) const {
    if (i < 0 || i >= self().parameter_count()) {
      Derived copy = self();
      ConfigStatus& status = static_cast<ModelBase&>(copy).status_;
      status.fail("parameter index %d out of range 0..%d", i, self().parameter_count() - 1);
      detail::raise_if_failed(status);
      return copy;
    }
    typename Derived::Parameters p = self().parameters();
    *Derived::parameter_field(p, i) = value;
    return Derived(p);
  }

 protected:
  ConfigStatus status_;

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

/// Index of a parameter by name, or -1.
template <class Model>
int parameter_index(const char* name) {
  for (int i = 0; i < Model::num_parameters; ++i)
    if (std::strcmp(Model::parameter_name(i), name) == 0) return i;
  return -1;
}
/// The same for a model whose parameter names are known only at run time (any model).
template <class Model>
int parameter_index(const Model& model, const char* name) {
  for (int i = 0; i < model.parameter_count(); ++i)
    if (std::strcmp(model.parameter_name(i), name) == 0) return i;
  return -1;
}

namespace detail {
template <class T>
void require_finite(ConfigStatus& s, const char* model, const char* field, T value) {
  if (!is_finite(value)) s.fail_field(field, "%s.%s must be finite, got %g", model, field, double(value));
}
template <class T>
void require_positive(ConfigStatus& s, const char* model, const char* field, T value) {
  if (!(value > T(0)) || !is_finite(value))
    s.fail_field(field, "%s.%s must be positive and finite, got %g", model, field, double(value));
}
template <class T>
void require_nonnegative(ConfigStatus& s, const char* model, const char* field, T value) {
  if (!(value >= T(0)) || !is_finite(value))
    s.fail_field(field, "%s.%s must be >= 0 and finite, got %g", model, field, double(value));
}
}  // namespace detail

}  // namespace gpiftc
