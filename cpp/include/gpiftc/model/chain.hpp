// gpiftc/model/chain.hpp: a generic n-DOF chain of weakly coupled links (benchmarks, firmware
// sizing, any n). Each joint i is a pendulum-like link with its own inertia, gravity and friction;
// neighbouring links i, i+1 are coupled through their kinetic energy, as the links of a double
// pendulum written in absolute angles are:
//
//   T = ½ Σ_i I_i q̇_i² + Σ_{i<n-1} c_i cos(q_i − q_{i+1}) q̇_i q̇_{i+1}
//
// so that, with s_i = sin(q_i − q_{i+1}),
//   H_ii = I_i,   H_{i,i+1} = H_{i+1,i} = c_i cos(q_i − q_{i+1})       (constant plus cos)
//   (C(q, q̇) v)_i = c_i s_i q̇_{i+1} v_{i+1} − c_{i−1} s_{i−1} q̇_{i−1} v_{i−1}   (Christoffel form,
//                                                                       Ḣ − 2C skew-symmetric)
//   g_i = G_i sin q_i,   friction_i = B_i q̇_i + Fc_i sign(q̇_i).
// H is symmetric positive definite when it is strictly diagonally dominant,
// I_i > c_{i−1} + c_i, which the constructor checks. With every c_i = 0 the links decouple into n
// independent pendulums (n = 1 is a pendulum with H = I_0 and gravity gain G_0).
//
// Parameters are indexed I_0 … I_{n−1}, c_0 … c_{n−2}, G_0 …, B_0 …, Fc_0 … (5n − 1 in all);
// parameter_name(i) gives "I3", "c0", "Fc6", … as for the other models.
#pragma once

#include "euler_lagrange.hpp"

#include <cstddef>
#include <cstdio>

namespace gpiftc {

template <class T, int N>
struct ChainParameters {
  static_assert(N >= 1 || N == Eigen::Dynamic, "a chain has at least one link");
  // Defaults: every link like the paper's pendulum reflected through its gearbox (H ≈ 0.0081 kg m²,
  // gravity gain ≈ 0.086 N m), with a 10 % inertial coupling between neighbours. A runtime-sized
  // chain has them on each of its n links (ChainParameters(n)).
  Vec<T, N> I = filled<Vec<T, N>>(T(0.0081));  // link inertia [kg m²]
  Vec<T, N> c = filled<Vec<T, N>>(T(0.0008));  // coupling to the next link [kg m²]; c(n−1) unused
  Vec<T, N> G = filled<Vec<T, N>>(T(0.086));   // gravity gain [N m]
  Vec<T, N> B = filled<Vec<T, N>>(T(0.01));    // viscous friction [N m s/rad]
  Vec<T, N> Fc = filled<Vec<T, N>>(T(0.01));   // Coulomb friction [N m]
  ChainParameters() = default;
  /// The defaults on n links (a runtime-sized chain).
  explicit ChainParameters(int n)
      : I(Vec<T, N>::Constant(n, T(0.0081))),
        c(Vec<T, N>::Constant(n, T(0.0008))),
        G(Vec<T, N>::Constant(n, T(0.086))),
        B(Vec<T, N>::Constant(n, T(0.01))),
        Fc(Vec<T, N>::Constant(n, T(0.01))) {}
};

namespace detail {
/// Parameter k of an n-link chain → (group: 0 I, 1 c, 2 G, 3 B, 4 Fc; index within the group).
inline void chain_locate(int n, int k, int& group, int& index) {
  if (k < n) {
    group = 0;
    index = k;
  } else if (k < 2 * n - 1) {
    group = 1;
    index = k - n;
  } else {
    const int r = k - (2 * n - 1);
    group = 2 + r / n;
    index = r % n;
  }
}
inline void chain_parameter_name(int n, int k, char* out, size_t size) {
  static const char* const prefix[5] = {"I", "c", "G", "B", "Fc"};
  int group, index;
  chain_locate(n, k, group, index);
  std::snprintf(out, size, "%s%d", prefix[group], index);
}
template <class T, int N>
T* chain_parameter_field(ChainParameters<T, N>& p, int k) {
  const int n = int(p.I.size());
  if (k < 0 || k >= 5 * n - 1) k = 0;
  int group, index;
  chain_locate(n, k, group, index);
  Vec<T, N>* const g[5] = {&p.I, &p.c, &p.G, &p.B, &p.Fc};
  return &(*g[group])(index);
}

/// The chain's dynamics on n links: shared by Chain<T, N> and DynamicChain<T>, so that the
/// fixed-size and the runtime-sized model compute the same numbers.
template <class T, int N>
class ChainDynamics {
 public:
  using VecN = Vec<T, N>;
  using MatN = Mat<T, N>;
  using Parameters = ChainParameters<T, N>;

  void validate(ConfigStatus& status) const {
    const int n = size();
    if (int(p_.c.size()) != n || int(p_.G.size()) != n || int(p_.B.size()) != n || int(p_.Fc.size()) != n)
      status.fail("chain: I, c, G, B and Fc must have one entry per link (%d)", n);
    if (n < 1 || n > capacity<N>) status.fail("chain: the number of links must be in 1..%d, got %d", capacity<N>, n);
    if (!status.ok) return;
    Parameters p = p_;
    for (int i = 0; i < 5 * n - 1; ++i) {
      char name[8];
      chain_parameter_name(n, i, name, sizeof name);
      const T v = *chain_parameter_field(p, i);
      if (name[0] == 'I')
        require_positive(status, "chain", name, v);
      else
        require_nonnegative(status, "chain", name, v);
    }
    for (int i = 0; i < n && status.ok; ++i) {
      const T left = i > 0 ? p_.c(i - 1) : T(0), right = i + 1 < n ? p_.c(i) : T(0);
      if (!(p_.I(i) > left + right))
        status.fail("chain.I%d must exceed the couplings of its neighbours (%g + %g) for H > 0, got %g", i,
                    double(left), double(right), double(p_.I(i)));
    }
  }

  int size() const { return int(p_.I.size()); }
  const Parameters& parameters() const { return p_; }

  MatN inertia(const VecN& q) const {
    const int n = size();
    MatN H = MatN::Zero(n, n);
    H.diagonal() = p_.I;
    for (int i = 0; i + 1 < n; ++i) H(i, i + 1) = H(i + 1, i) = p_.c(i) * gpiftc::cos(q(i) - q(i + 1));
    return H;
  }
  /// H(q)⁻¹ rhs in O(n): H is tridiagonal and diagonally dominant, so the Thomas algorithm (no
  /// pivoting) is stable. solve_inertia() below routes the generic dynamics here instead of LDLT.
  VecN solve_inertia(const VecN& q, const VecN& rhs) const {
    const int n = size();
    VecN x = rhs;
    if (n == 1) {
      x(0) = rhs(0) / p_.I(0);
    } else {
      T e[capacity<N>], cp[capacity<N>];
      for (int i = 0; i + 1 < n; ++i) e[i] = p_.c(i) * gpiftc::cos(q(i) - q(i + 1));
      T denom = p_.I(0);
      cp[0] = e[0] / denom;
      x(0) = rhs(0) / denom;
      for (int i = 1; i < n; ++i) {
        denom = p_.I(i) - e[i - 1] * cp[i - 1];
        if (i + 1 < n) cp[i] = e[i] / denom;
        x(i) = (rhs(i) - e[i - 1] * x(i - 1)) / denom;
      }
      for (int i = n - 2; i >= 0; --i) x(i) -= cp[i] * x(i + 1);
    }
    return x;
  }
  VecN coriolis(const VecN& q, const VecN& dq, const VecN& v) const {
    const int n = size();
    VecN out = VecN::Zero(n);
    for (int i = 0; i + 1 < n; ++i) {
      const T h = p_.c(i) * gpiftc::sin(q(i) - q(i + 1));
      out(i) += h * dq(i + 1) * v(i + 1);
      out(i + 1) -= h * dq(i) * v(i);
    }
    return out;
  }
  VecN gravity(const VecN& q) const {
    VecN out = q;
    for (int i = 0; i < size(); ++i) out(i) = p_.G(i) * gpiftc::sin(q(i));
    return out;
  }
  VecN friction(const VecN& dq) const {
    VecN out = dq;
    for (int i = 0; i < size(); ++i) out(i) = p_.B(i) * dq(i) + p_.Fc(i) * sign(dq(i));
    return out;
  }

 protected:
  explicit ChainDynamics(const Parameters& p) : p_(p) {}
  Parameters p_;
};
}  // namespace detail

template <class T, int N>
class Chain : public ModelBase<Chain<T, N>, T>, public detail::ChainDynamics<T, N> {
  static_assert(N >= 1, "Chain<T, N> has a fixed N >= 1 links; DynamicChain<T> has a runtime count");
  using Base = ModelBase<Chain<T, N>, T>;
  using Dynamics = detail::ChainDynamics<T, N>;
  using Base::status_;

 public:
  using Base::parameter;
  using Base::size;
  using Dynamics::parameters;
  using Scalar = T;
  static constexpr int dof = N;
  static constexpr int num_parameters = 5 * N - 1;
  using Parameters = ChainParameters<T, N>;
  using VecN = Vec<T, N>;
  using MatN = Mat<T, N>;

  explicit Chain(const Parameters& p = Parameters()) : Dynamics(p) {
    Dynamics::validate(status_);
    detail::raise_if_failed(status_);
  }

  /// "I0" … "I{n-1}", "c0" … "c{n-2}", "G0" …, "B0" …, "Fc0" … ("" out of range).
  static const char* parameter_name(int i) {
    struct Names {
      char s[num_parameters][8];
      Names() {
        for (int k = 0; k < num_parameters; ++k) detail::chain_parameter_name(N, k, s[k], sizeof s[k]);
      }
    };
    static const Names names;
    return (i >= 0 && i < num_parameters) ? names.s[i] : "";
  }
  /// Pointer to parameter i of a parameter struct (index order of parameter_name()).
  static T* parameter_field(Parameters& p, int i) { return detail::chain_parameter_field(p, i); }
};

/// The same chain with its number of links chosen at run time (1 … kMaxDof): the kernel's
/// runtime-sized path (dof = Eigen::Dynamic) without any external library. Its numbers are those
/// of Chain<T, n> bit for bit.
template <class T>
class DynamicChain : public ModelBase<DynamicChain<T>, T>, public detail::ChainDynamics<T, Eigen::Dynamic> {
  using Base = ModelBase<DynamicChain<T>, T>;
  using Dynamics = detail::ChainDynamics<T, Eigen::Dynamic>;
  using Base::status_;

 public:
  using Base::parameter;
  using Dynamics::parameters;
  using Dynamics::size;
  using Scalar = T;
  static constexpr int dof = Eigen::Dynamic;
  using Parameters = ChainParameters<T, Eigen::Dynamic>;
  using VecN = Vec<T, Eigen::Dynamic>;
  using MatN = Mat<T, Eigen::Dynamic>;

  /// A chain of the default links; `links` in 1 … kMaxDof.
  explicit DynamicChain(int links = 1) : DynamicChain(Parameters(links < 1 ? 1 : links > kMaxDof ? kMaxDof : links)) {
    if (links < 1 || links > kMaxDof) {
      status_.fail("chain: the number of links must be in 1..%d, got %d", kMaxDof, links);
      detail::raise_if_failed(status_);
    }
  }
  explicit DynamicChain(const Parameters& p) : Dynamics(p) {
    Dynamics::validate(status_);
    detail::raise_if_failed(status_);
  }

  int parameter_count() const { return 5 * size() - 1; }
  /// As Chain's ("" out of range); the name is valid until the next call from this thread.
  const char* parameter_name(int i) const {
    thread_local char name[8];
    if (i < 0 || i >= parameter_count()) return "";
    detail::chain_parameter_name(size(), i, name, sizeof name);
    return name;
  }
  static T* parameter_field(Parameters& p, int i) { return detail::chain_parameter_field(p, i); }
};

/// More specialized than the generic solve_inertia<Model> of euler_lagrange.hpp (found by
/// argument-dependent lookup from acceleration() and the FTC law): the O(n) tridiagonal solve.
template <class T, int N>
Vec<T, N> solve_inertia(const Chain<T, N>& model, const Vec<T, N>& q, const Vec<T, N>& rhs) {
  return model.solve_inertia(q, rhs);
}
template <class T>
Vec<T, Eigen::Dynamic> solve_inertia(const DynamicChain<T>& model, const Vec<T, Eigen::Dynamic>& q,
                                     const Vec<T, Eigen::Dynamic>& rhs) {
  return model.solve_inertia(q, rhs);
}

}  // namespace gpiftc
