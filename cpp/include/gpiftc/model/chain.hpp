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

#include <cstdio>

namespace gpiftc {

template <class T, int N>
struct ChainParameters {
  static_assert(N >= 1, "a chain has at least one link");
  // Defaults: every link like the paper's pendulum reflected through its gearbox (H ≈ 0.0081 kg m²,
  // gravity gain ≈ 0.086 N m), with a 10 % inertial coupling between neighbours.
  Vec<T, N> I = Vec<T, N>::Constant(T(0.0081));  // link inertia [kg m²]
  Vec<T, N> c = Vec<T, N>::Constant(T(0.0008));  // coupling to the next link [kg m²]; c(n−1) unused
  Vec<T, N> G = Vec<T, N>::Constant(T(0.086));   // gravity gain [N m]
  Vec<T, N> B = Vec<T, N>::Constant(T(0.01));    // viscous friction [N m s/rad]
  Vec<T, N> Fc = Vec<T, N>::Constant(T(0.01));   // Coulomb friction [N m]
};

template <class T, int N>
class Chain : public ModelBase<Chain<T, N>, T> {
  using Base = ModelBase<Chain<T, N>, T>;
  using Base::status_;

 public:
  using Base::parameter;
  using Scalar = T;
  static constexpr int dof = N;
  static constexpr int num_parameters = 5 * N - 1;
  using Parameters = ChainParameters<T, N>;
  using VecN = Vec<T, N>;
  using MatN = Mat<T, N>;

  explicit Chain(const Parameters& p = Parameters()) : p_(p) {
    for (int i = 0; i < num_parameters; ++i) {
      const char* name = parameter_name(i);
      const T v = parameter(i);
      if (name[0] == 'I')
        detail::require_positive(status_, "chain", name, v);
      else
        detail::require_nonnegative(status_, "chain", name, v);
    }
    for (int i = 0; i < N && status_.ok; ++i) {
      const T left = i > 0 ? p_.c(i - 1) : T(0), right = i + 1 < N ? p_.c(i) : T(0);
      if (!(p_.I(i) > left + right))
        status_.fail("chain.I%d must exceed the couplings of its neighbours (%g + %g) for H > 0, got %g", i,
                     double(left), double(right), double(p_.I(i)));
    }
    detail::raise_if_failed(status_);
  }

  const Parameters& parameters() const { return p_; }

  MatN inertia(const VecN& q) const {
    MatN H = MatN::Zero();
    H.diagonal() = p_.I;
    for (int i = 0; i + 1 < N; ++i) H(i, i + 1) = H(i + 1, i) = p_.c(i) * std::cos(q(i) - q(i + 1));
    return H;
  }
  /// H(q)⁻¹ rhs in O(n): H is tridiagonal and diagonally dominant, so the Thomas algorithm (no
  /// pivoting) is stable. solve_inertia() below routes the generic dynamics here instead of LDLT.
  VecN solve_inertia(const VecN& q, const VecN& rhs) const {
    VecN x;
    if constexpr (N == 1) {
      x(0) = rhs(0) / p_.I(0);
    } else {
      T e[N - 1], cp[N - 1];
      for (int i = 0; i + 1 < N; ++i) e[i] = p_.c(i) * std::cos(q(i) - q(i + 1));
      T denom = p_.I(0);
      cp[0] = e[0] / denom;
      x(0) = rhs(0) / denom;
      for (int i = 1; i < N; ++i) {
        denom = p_.I(i) - e[i - 1] * cp[i - 1];
        if (i + 1 < N) cp[i] = e[i] / denom;
        x(i) = (rhs(i) - e[i - 1] * x(i - 1)) / denom;
      }
      for (int i = N - 2; i >= 0; --i) x(i) -= cp[i] * x(i + 1);
    }
    return x;
  }
  VecN coriolis(const VecN& q, const VecN& dq, const VecN& v) const {
    VecN out = VecN::Zero();
    for (int i = 0; i + 1 < N; ++i) {
      const T h = p_.c(i) * std::sin(q(i) - q(i + 1));
      out(i) += h * dq(i + 1) * v(i + 1);
      out(i + 1) -= h * dq(i) * v(i);
    }
    return out;
  }
  VecN gravity(const VecN& q) const {
    VecN out;
    for (int i = 0; i < N; ++i) out(i) = p_.G(i) * std::sin(q(i));
    return out;
  }
  VecN friction(const VecN& dq) const {
    VecN out;
    for (int i = 0; i < N; ++i) out(i) = p_.B(i) * dq(i) + p_.Fc(i) * sign(dq(i));
    return out;
  }

  /// "I0" … "I{n-1}", "c0" … "c{n-2}", "G0" …, "B0" …, "Fc0" … ("" out of range).
  static const char* parameter_name(int i) {
    struct Names {
      char s[num_parameters][8];
      Names() {
        static const char* const prefix[5] = {"I", "c", "G", "B", "Fc"};
        for (int k = 0; k < num_parameters; ++k) {
          int group, index;
          locate(k, group, index);
          std::snprintf(s[k], sizeof s[k], "%s%d", prefix[group], index);
        }
      }
    };
    static const Names names;
    return (i >= 0 && i < num_parameters) ? names.s[i] : "";
  }
  /// Pointer to parameter i of a parameter struct (index order of parameter_name()).
  static T* parameter_field(Parameters& p, int i) {
    if (i < 0 || i >= num_parameters) i = 0;
    int group, index;
    locate(i, group, index);
    Vec<T, N>* const g[5] = {&p.I, &p.c, &p.G, &p.B, &p.Fc};
    return &(*g[group])(index);
  }

 private:
  /// Parameter k → (group: 0 I, 1 c, 2 G, 3 B, 4 Fc; index within the group).
  static void locate(int k, int& group, int& index) {
    if (k < N) {
      group = 0;
      index = k;
    } else if (k < 2 * N - 1) {
      group = 1;
      index = k - N;
    } else {
      const int r = k - (2 * N - 1);
      group = 2 + r / N;
      index = r % N;
    }
  }

  Parameters p_;
};

/// More specialized than the generic solve_inertia<Model> of euler_lagrange.hpp (found by
/// argument-dependent lookup from acceleration() and the FTC law): the O(n) tridiagonal solve.
template <class T, int N>
Vec<T, N> solve_inertia(const Chain<T, N>& model, const Vec<T, N>& q, const Vec<T, N>& rhs) {
  return model.solve_inertia(q, rhs);
}

}  // namespace gpiftc
