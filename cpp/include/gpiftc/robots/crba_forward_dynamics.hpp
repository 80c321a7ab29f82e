// gpiftc/robots/crba_forward_dynamics.hpp: the forward dynamics q̈ = H(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))
// by Pinocchio's CRBA (H, upper triangle), an RNEA pass with q̈ = 0 for the bias C(q, q̇) q̇ + g(q)
// on the kinematics the CRBA has just computed, and Pinocchio's sparse Cholesky factorization of H
// (cholesky::decompose/solve, which skips the zeros of H's kinematic tree).
//
// The same q̈ as the articulated-body algorithm (aba) up to rounding; on arms of a few joints it
// costs less: the bias pass does not recompute the joints' placements (the CRBA's jmodel.calc(q)
// and liMi, valid for this q), and the n × n factorization is cheap beside ABA's 6 × 6
// articulated inertias. The bias pass needs joints whose motion subspace S_i and bias acceleration
// Ṡ q̇ (zero) do not depend on q̇: every joint of one degree of freedom (revolute, continuous,
// prismatic: the joints the URDF loader keeps). The rotor inertias (model.armature) count in H.
#pragma once

#include "bilinear_rnea.hpp"  // detail::rnea_backward

#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/multibody/visitor.hpp>

namespace gpiftc {
namespace detail {

/// One joint of the RNEA with q̈ = 0 on the placements data.liMi of the last CRBA (local frames):
///   v_i = S_i q̇_i + X_i v_λ,   a_i = v_i × S_i q̇_i + X_i a_λ,   f_i = I_i a_i + v_i ×* I_i v_i.
struct BiasAtPlacementsForwardStep : pinocchio::fusion::JointUnaryVisitorBase<BiasAtPlacementsForwardStep> {
  using ArgsType = boost::fusion::vector<const pinocchio::Model&, pinocchio::Data&, const Eigen::VectorXd&>;

  template <class JointModel>
  static void algo(const pinocchio::JointModelBase<JointModel>& jmodel,
                   pinocchio::JointDataBase<typename JointModel::JointDataDerived>& jdata,
                   const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& v) {
    const pinocchio::JointIndex i = jmodel.id(), parent = model.parents[i];
    const auto sv = jdata.S() * jmodel.JointMappedVelocitySelector(v);  // S_i q̇_i, the joint's motion type
    data.v[i] = sv;
    if (parent > 0) data.v[i] += data.liMi[i].actInv(data.v[parent]);
    data.a_gf[i] = data.v[i] ^ sv;
    data.a_gf[i] += data.liMi[i].actInv(data.a_gf[parent]);
    model.inertias[i].__mult__(data.v[i], data.h[i]);
    model.inertias[i].__mult__(data.a_gf[i], data.f[i]);
    data.f[i] += data.v[i].cross(data.h[i]);
  }
};

}  // namespace detail

/// q̈ = H(q)⁻¹ (τ − C(q, v) v − g(q)), in place of `tau`, and a reference to it. q of size
/// model.nq (as Pinocchio's crba takes it), v and tau of size model.nv. Leaves H (upper
/// triangle) in data.M and its factorization in data.U, data.D.
inline Eigen::VectorXd& crba_forward_dynamics(const pinocchio::Model& model, pinocchio::Data& data,
                                              const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::VectorXd& v,
                                              Eigen::VectorXd& tau) {
  pinocchio::crba(model, data, q);  // LOCAL convention: also data.liMi and the joints' data at q
  data.v[0].setZero();
  data.a_gf[0] = -model.gravity;
  using Forward = detail::BiasAtPlacementsForwardStep;
  typename Forward::ArgsType forward(model, data, v);
  for (pinocchio::JointIndex i = 1; i < pinocchio::JointIndex(model.njoints); ++i)
    Forward::run(model.joints[i], data.joints[i], forward);
  detail::rnea_backward(model, data);
  tau -= data.tau;
  pinocchio::cholesky::decompose(model, data);
  pinocchio::cholesky::solve(model, data, tau);
  return tau;
}

}  // namespace gpiftc
