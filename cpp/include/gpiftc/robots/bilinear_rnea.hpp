// gpiftc/robots/bilinear_rnea.hpp: H(q) a + C(q, v) w + g(q) in one recursive Newton–Euler pass,
// without forming the n × n Coriolis matrix (Pinocchio's computeCoriolisMatrix).
//
// The Christoffel form of C is symmetric in its two velocities, C(q, v) w = C(q, w) v = Γ(v, w),
// the bilinear form of the velocity product b(x) = C(q, x) x of the RNEA (nonLinearEffects − g).
// The pass is the RNEA with each product of a link's velocity with itself, v_i × S_i q̇_i and
// v_i ×* I_i v_i, replaced by its symmetric bilinear form in two velocity propagations v_i (of v)
// and u_i (of w):
//   a_i = X_i a_λ + S_i a + ½ (v_i × S_i w_i + u_i × S_i v_i),
//   f_i = I_i a_i + ½ (v_i ×* I_i u_i + u_i ×* I_i v_i),   τ_i = S_iᵀ f_i,   f_λ += X_iᵀ f_i,
// with a_0 = −gravity (or 0). At w = v it is Pinocchio's rnea(q, v, a), term by term. It is exact
// for joints whose bias acceleration Ṡ q̇ vanishes: every joint of one degree of freedom (revolute,
// continuous, prismatic: the joints the URDF loader keeps).
#pragma once

#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/multibody/visitor.hpp>

#include <vector>

namespace gpiftc {

/// The second velocity propagation u_i of a bilinear RNEA, one motion per joint (allocated with
/// the model, so that the pass allocates nothing).
struct BilinearRneaWorkspace {
  std::vector<pinocchio::Motion> u;
  BilinearRneaWorkspace() = default;
  explicit BilinearRneaWorkspace(const pinocchio::Model& model) : u(size_t(model.njoints), pinocchio::Motion::Zero()) {}
};

namespace detail {

struct BilinearRneaForwardStep : pinocchio::fusion::JointUnaryVisitorBase<BilinearRneaForwardStep> {
  using Motions = std::vector<pinocchio::Motion>;
  using ArgsType = boost::fusion::vector<const pinocchio::Model&, pinocchio::Data&, Motions&, const Eigen::VectorXd&,
                                         const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&>;

  template <class JointModel>
  static void algo(const pinocchio::JointModelBase<JointModel>& jmodel,
                   pinocchio::JointDataBase<typename JointModel::JointDataDerived>& jdata,
                   const pinocchio::Model& model, pinocchio::Data& data, Motions& u, const Eigen::VectorXd& q,
                   const Eigen::VectorXd& v, const Eigen::VectorXd& w, const Eigen::VectorXd& a) {
    const pinocchio::JointIndex i = jmodel.id(), parent = model.parents[i];
    jmodel.calc(jdata.derived(), q, v);  // X_i(q), S_i and S_i v_i (jdata.v())
    data.liMi[i] = model.jointPlacements[i] * jdata.M();
    // S_i w_i in the joint's own motion type (a revolute joint's: one axis), as jdata.v() is: the
    // products with it below are sparse
    const auto sw = jdata.S() * jmodel.JointMappedVelocitySelector(w);
    data.v[i] = jdata.v();
    u[i] = sw;
    if (parent > 0) {
      data.v[i] += data.liMi[i].actInv(data.v[parent]);
      u[i] += data.liMi[i].actInv(u[parent]);
    }
    data.a_gf[i] = (data.v[i] ^ sw) + (u[i] ^ jdata.v());
    data.a_gf[i].toVector() *= 0.5;
    data.a_gf[i] += jdata.S() * jmodel.JointMappedVelocitySelector(a);
    data.a_gf[i] += data.liMi[i].actInv(data.a_gf[parent]);
    const pinocchio::Inertia& inertia = model.inertias[i];
    inertia.__mult__(u[i], data.h[i]);  // I_i u_i
    inertia.__mult__(data.a_gf[i], data.f[i]);
    pinocchio::Force iv;
    inertia.__mult__(data.v[i], iv);  // I_i v_i
    pinocchio::Force gyro = data.v[i].cross(data.h[i]);
    gyro += u[i].cross(iv);
    data.f[i].toVector() += 0.5 * gyro.toVector();
  }
};

/// τ_i = S_iᵀ f_i, f_λ += X_iᵀ f_i: the RNEA's backward step (Pinocchio's RneaBackwardStep).
struct RneaBackwardStep : pinocchio::fusion::JointUnaryVisitorBase<RneaBackwardStep> {
  using ArgsType = boost::fusion::vector<const pinocchio::Model&, pinocchio::Data&>;

  template <class JointModel>
  static void algo(const pinocchio::JointModelBase<JointModel>& jmodel,
                   pinocchio::JointDataBase<typename JointModel::JointDataDerived>& jdata,
                   const pinocchio::Model& model, pinocchio::Data& data) {
    const pinocchio::JointIndex i = jmodel.id(), parent = model.parents[i];
    jmodel.JointMappedVelocitySelector(data.tau) += jdata.S().transpose() * data.f[i];
    if (parent > 0) data.f[parent] += data.liMi[i].act(data.f[i]);
  }
};

/// The RNEA's backward pass over the link forces data.f into data.tau.
inline void rnea_backward(const pinocchio::Model& model, pinocchio::Data& data) {
  data.tau.setZero();
  typename RneaBackwardStep::ArgsType backward(model, data);
  for (pinocchio::JointIndex i = pinocchio::JointIndex(model.njoints) - 1; i > 0; --i)
    RneaBackwardStep::run(model.joints[i], data.joints[i], backward);
}

}  // namespace detail

/// H(q) a + C(q, v) w (+ g(q) with `with_gravity`) into data.tau, and a reference to it. q of size
/// model.nq, v, w, a of size model.nv; the rotor inertias (model.armature) count in H, as in crba.
inline const Eigen::VectorXd& bilinear_rnea(const pinocchio::Model& model, pinocchio::Data& data,
                                            BilinearRneaWorkspace& workspace, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& v, const Eigen::VectorXd& w,
                                            const Eigen::VectorXd& a, bool with_gravity) {
  data.v[0].setZero();
  workspace.u[0].setZero();
  if (with_gravity)
    data.a_gf[0] = -model.gravity;
  else
    data.a_gf[0].setZero();
  using Forward = detail::BilinearRneaForwardStep;
  typename Forward::ArgsType forward(model, data, workspace.u, q, v, w, a);
  for (pinocchio::JointIndex i = 1; i < pinocchio::JointIndex(model.njoints); ++i)
    Forward::run(model.joints[i], data.joints[i], forward);
  detail::rnea_backward(model, data);
  data.tau.array() += model.armature.array() * a.array();
  return data.tau;
}

}  // namespace gpiftc
