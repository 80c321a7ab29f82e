// gpiftc/robots/urdf_model.hpp: a URDF robot (UrdfRobot, urdf_loader.hpp) as a kernel
// Euler–Lagrange model, eq. (1), with its dynamics evaluated by Pinocchio:
//   H(q)        crba (symmetrized)            C(q, q̇) v   bilinear RNEA (bilinear_rnea.hpp, O(n))
//   g(q)        computeGeneralizedGravity     C q̇ + g     nonLinearEffects (bias())
//   H(q) a + C(q, q̇) v + g(q)   feedforward(): one bilinear RNEA pass (PD+'s model terms)
//   q̈           forward_dynamics(): crba, an RNEA pass for C q̇ + g on the CRBA's kinematics and
//               cholesky::decompose/solve (crba_forward_dynamics.hpp: aba's q̈ up to rounding,
//               in less time on arms of a few joints)
//   friction    B_i q̇_i + Fc_i sign(q̇_i) from each joint's <dynamics damping friction>.
// The joint count is a run-time size (dof = Eigen::Dynamic, at most kMaxDof joints): vectors keep
// their storage inline, and Pinocchio works in a Data workspace allocated with the model, so no
// evaluation allocates. Each copy of a model owns its workspace (copies may run on other threads).
//
// Parameters, by name, for parameter faults (eq. 10) and the tolerance search:
//   <link>.mass       the mass of a link that moves with an actuated joint [kg] (its rotational
//                     inertia about its centre of mass scales with it: the same shape, denser)
//   <link>.com.x, .com.y, .com.z
//                     that link's centre of mass in the link frame [m] (the URDF's <inertial>
//                     <origin xyz>); its rotational inertia about the centre of mass moves with it
//   payload.mass      a point mass at the origin of the last actuated joint's child link [kg] (0)
//   <joint>.damping   viscous friction of an actuated joint [N m s/rad]
//   <joint>.friction  Coulomb friction of an actuated joint [N m]
// A mass must stay positive (a payload non-negative), friction non-negative, every value finite;
// the inertia matrix must stay positive definite at the neutral configuration. Each refusal names
// the parameter. A link whose mass or centre of mass changed is rebuilt once from its URDF inertia.
#pragma once

#include "../model/euler_lagrange.hpp"
#include "bilinear_rnea.hpp"
#include "crba_forward_dynamics.hpp"
#include "urdf_loader.hpp"

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>

#include <memory>
#include <string>
#include <vector>

namespace gpiftc {

/// What a parameter of a UrdfModel acts on.
struct UrdfParameter {
  enum class Kind { link_mass, link_com, payload_mass, damping, friction } kind;
  int index;     // the link (UrdfRobot::links) or the actuated joint
  int axis = 0;  // link_com: x, y or z of the centre of mass in the link frame
};

/// The parameters of a UrdfModel: the robot they belong to, and one value per named parameter.
struct UrdfParameters {
  std::shared_ptr<const UrdfRobot> robot;
  std::vector<double> values;
};

class UrdfModel : public ModelBase<UrdfModel, double> {
  using Base = ModelBase<UrdfModel, double>;
  using Base::status_;

 public:
  using Base::parameter;
  using Scalar = double;
  static constexpr int dof = Eigen::Dynamic;
  using Parameters = UrdfParameters;
  using VecN = Vec<double, Eigen::Dynamic>;
  using MatN = Mat<double, Eigen::Dynamic>;

  /// The robot with its URDF values (no refusal possible beyond the loader's: a robot of more
  /// than kMaxDof joints is refused here).
  explicit UrdfModel(std::shared_ptr<const UrdfRobot> robot) : UrdfModel(Parameters{robot, Catalogue(*robot).values}) {}
  explicit UrdfModel(const Parameters& p) : p_(p) {
    build();
    detail::raise_if_failed(status_);
  }

  int size() const { return n_; }
  const UrdfRobot& robot() const { return *p_.robot; }
  /// The Pinocchio model with the parameters applied.
  const pinocchio::Model& pinocchio_model() const { return *model_; }
  const Parameters& parameters() const { return p_; }
  int parameter_count() const { return int(p_.values.size()); }
  const char* parameter_name(int i) const {
    return i >= 0 && i < parameter_count() ? (*names_)[size_t(i)].c_str() : "";
  }
  static double* parameter_field(Parameters& p, int i) {
    return p.values.empty() ? nullptr : &p.values[size_t(i >= 0 && i < int(p.values.size()) ? i : 0)];
  }

  MatN inertia(const VecN& q) const {
    configure(q);
    pinocchio::crba(*model_, *w_.data, PinocchioVector(w_.q));
    MatN H = w_.data->M;
    H.triangularView<Eigen::StrictlyLower>() = H.transpose().triangularView<Eigen::StrictlyLower>();
    return H;
  }
  /// C(q, q̇) v, Pinocchio's Christoffel-consistent Coriolis matrix times v, without forming it.
  VecN coriolis(const VecN& q, const VecN& dq, const VecN& v) const {
    configure(q);
    w_.v = dq;
    w_.w = v;
    w_.a.setZero();
    return bilinear_rnea(*model_, *w_.data, w_.bilinear, w_.q, w_.v, w_.w, w_.a, false);
  }
  /// H(q) a + C(q, q̇) v + g(q) in one pass (the model terms of PD+, eq. 21, with v = q̇_d, a = q̈_d).
  VecN feedforward(const VecN& q, const VecN& dq, const VecN& v, const VecN& a) const {
    configure(q);
    w_.v = dq;
    w_.w = v;
    w_.a = a;
    return bilinear_rnea(*model_, *w_.data, w_.bilinear, w_.q, w_.v, w_.w, w_.a, true);
  }
  VecN gravity(const VecN& q) const {
    configure(q);
    return pinocchio::computeGeneralizedGravity(*model_, *w_.data, PinocchioVector(w_.q));
  }
  /// C(q, q̇) q̇ + g(q) in one pass (RNEA).
  VecN bias(const VecN& q, const VecN& dq) const {
    configure(q);
    w_.v = dq;
    return pinocchio::nonLinearEffects(*model_, *w_.data, PinocchioVector(w_.q), PinocchioVector(w_.v));
  }
  VecN friction(const VecN& dq) const {
    VecN out = dq;
    for (int i = 0; i < n_; ++i) out(i) = damping_(i) * dq(i) + coulomb_(i) * sign(dq(i));
    return out;
  }
  /// q̈ = H⁻¹(τ − C q̇ − g − friction): CRBA, the bias on its kinematics, sparse Cholesky
  /// (crba_forward_dynamics.hpp; aba's q̈ up to rounding).
  VecN forward_dynamics(const VecN& q, const VecN& dq, const VecN& tau) const {
    configure(q);
    w_.v = dq;
    w_.tau = tau - friction(dq);
    return crba_forward_dynamics(*model_, *w_.data, PinocchioVector(w_.q), w_.v, w_.tau);
  }

 private:
  /// The Pinocchio workspace of one model copy: its Data, the bilinear RNEA's second velocities
  /// and the argument vectors in Pinocchio's sizes (q: nq, with cos/sin for a continuous joint).
  struct Workspace {
    std::unique_ptr<pinocchio::Data> data;
    BilinearRneaWorkspace bilinear;
    Eigen::VectorXd q, v, w, a, tau;
    Workspace() = default;
    Workspace(const Workspace& o)  // a copy works in its own Data (copies may run on other threads)
        : data(o.data ? std::make_unique<pinocchio::Data>(*o.data) : nullptr),
          bilinear(o.bilinear),
          q(o.q),
          v(o.v),
          w(o.w),
          a(o.a),
          tau(o.tau) {}
    Workspace& operator=(const Workspace& o) {
      if (this != &o) *this = Workspace(o);
      return *this;
    }
    Workspace(Workspace&&) = default;
    Workspace& operator=(Workspace&&) = default;
  };

  /// Every parameter of a robot, in order: its name, what it acts on and its URDF value.
  struct Catalogue {
    std::vector<std::string> names;
    std::vector<UrdfParameter> meaning;
    std::vector<double> values;
    explicit Catalogue(const UrdfRobot& r) {
      const auto moves = [](const UrdfLink& l) { return l.mass > 0 && l.joint != "universe" && l.frame >= 0; };
      for (size_t i = 0; i < r.links.size(); ++i)
        if (moves(r.links[i]))
          add(r.links[i].name + ".mass", {UrdfParameter::Kind::link_mass, int(i)}, r.links[i].mass);
      for (size_t i = 0; i < r.links.size(); ++i)
        if (moves(r.links[i]))
          for (int a = 0; a < 3; ++a)
            add(
                r.links[i].name + ".com." + "xyz" [a], { UrdfParameter::Kind::link_com, int(i), a },
                r.links[i].inertia.lever()(a));
      add("payload.mass", {UrdfParameter::Kind::payload_mass, -1}, 0.0);
      for (size_t i = 0; i < r.joints.size(); ++i)
        add(r.joints[i].name + ".damping", {UrdfParameter::Kind::damping, int(i)}, r.joints[i].damping);
      for (size_t i = 0; i < r.joints.size(); ++i)
        add(r.joints[i].name + ".friction", {UrdfParameter::Kind::friction, int(i)}, r.joints[i].friction);
    }
    void add(std::string name, UrdfParameter what, double value) {
      names.push_back(std::move(name));
      meaning.push_back(what);
      values.push_back(value);
    }
  };

  void describe() {
    Catalogue c(*p_.robot);
    names_ = std::make_shared<std::vector<std::string>>(std::move(c.names));
    meaning_ = std::make_shared<std::vector<UrdfParameter>>(std::move(c.meaning));
  }

  void fail(const std::string& what) { status_.fail("%s", what.c_str()); }

  /// Checks the robot and the values, applies them to a copy of the robot's Pinocchio model.
  void build() {
    if (!p_.robot) {
      status_.fail("urdf: no robot");
      return;
    }
    const UrdfRobot& r = *p_.robot;
    n_ = r.dof();
    if (n_ < 1 || n_ > kMaxDof) {
      status_.fail("urdf.joints: %d actuated joints, the kernel takes 1..%d (GPIFTC_MAX_DOF)", n_, kMaxDof);
      n_ = 0;
      return;
    }
    describe();
    if (p_.values.size() != names_->size()) {
      status_.fail("urdf: %d parameter values for %d parameters", int(p_.values.size()), int(names_->size()));
      return;
    }
    auto model = std::make_shared<pinocchio::Model>(r.model);
    damping_ = VecN::Zero(n_);
    coulomb_ = VecN::Zero(n_);
    std::vector<LinkValues> links(r.links.size());
    for (size_t i = 0; i < r.links.size(); ++i) links[i] = {r.links[i].mass, r.links[i].inertia.lever(), false};
    for (size_t k = 0; k < p_.values.size() && status_.ok; ++k) apply(k, *model, links);
    for (size_t i = 0; i < links.size() && status_.ok; ++i)
      if (links[i].changed) rebuild_link(r.links[i], links[i], *model);
    model_ = model;
    allocate_workspace();
    if (status_.ok) check_inertia();
  }

  /// A link's mass and centre of mass (link frame) as the parameters set them.
  struct LinkValues {
    double mass;
    Eigen::Vector3d com;
    bool changed;
  };

  /// Checks parameter k; friction and the payload go to the model at once, a link's mass and
  /// centre of mass to `links` (rebuilt once each, rebuild_link).
  void apply(size_t k, pinocchio::Model& model, std::vector<LinkValues>& links) {
    const double value = p_.values[k];
    const std::string& name = (*names_)[k];
    const UrdfParameter& what = (*meaning_)[k];
    if (!is_finite(value)) return fail(name + " must be finite, got " + std::to_string(value));
    switch (what.kind) {
      case UrdfParameter::Kind::damping:
      case UrdfParameter::Kind::friction:
        if (!(value >= 0)) return fail(name + " must be >= 0, got " + std::to_string(value));
        (what.kind == UrdfParameter::Kind::damping ? damping_ : coulomb_)(what.index) = value;
        return;
      case UrdfParameter::Kind::link_mass: {
        if (!(value > 0)) return fail(name + " must be positive (a physical mass), got " + std::to_string(value));
        LinkValues& link = links[size_t(what.index)];
        link.changed = link.changed || value != link.mass;
        link.mass = value;
        return;
      }
      case UrdfParameter::Kind::link_com: {
        LinkValues& link = links[size_t(what.index)];
        link.changed = link.changed || value != link.com(what.axis);
        link.com(what.axis) = value;
        return;
      }
      case UrdfParameter::Kind::payload_mass: {
        if (!(value >= 0)) return fail(name + " must be >= 0, got " + std::to_string(value));
        if (value == 0) return;
        const int frame = p_.robot->payload_frame;
        if (frame < 0) return fail(name + ": the last actuated joint's child link has no frame");
        const pinocchio::Frame& f = model.frames[size_t(frame)];
        model.inertias[f.parentJoint] +=
            f.placement.act(pinocchio::Inertia(value, Eigen::Vector3d::Zero(), pinocchio::Symmetric3::Zero()));
        return;
      }
    }
  }

  /// Replaces a link's URDF inertia in its joint's body by the one with the new mass (rotational
  /// inertia about the centre of mass scaled with it) at the new centre of mass. The exchange is
  /// made on the dynamic parameters (m, m c, I), which are linear in the body's inertia: Pinocchio's
  /// Inertia difference divides by the mass difference, 0 when only the centre of mass moved.
  static void rebuild_link(const UrdfLink& link, const LinkValues& v, pinocchio::Model& model) {
    const pinocchio::Frame& f = model.frames[size_t(link.frame)];
    const pinocchio::Inertia& old = link.inertia;
    const Eigen::Matrix3d rotational = old.inertia().matrix() * (v.mass / old.mass());
    const pinocchio::Inertia rebuilt(v.mass, v.com, pinocchio::Symmetric3(rotational));
    pinocchio::Inertia& body = model.inertias[f.parentJoint];
    const Eigen::Matrix<double, 10, 1> exchanged = body.toDynamicParameters() -
                                                   f.placement.act(old).toDynamicParameters() +
                                                   f.placement.act(rebuilt).toDynamicParameters();
    body = pinocchio::Inertia::FromDynamicParameters(exchanged);
  }

  /// H(q) at the neutral configuration must be positive definite (a valid set of inertias).
  void check_inertia() {
    const MatN H = inertia(VecN::Zero(n_));
    Eigen::LLT<MatN> llt(H);
    if (llt.info() != Eigen::Success || !all_finite(H))
      status_.fail("urdf: the inertia matrix H(q) is not positive definite with these parameters");
  }

  void allocate_workspace() {
    if (!model_) return;
    w_.data = std::make_unique<pinocchio::Data>(*model_);
    w_.q = pinocchio::neutral(*model_);
    w_.bilinear = BilinearRneaWorkspace(*model_);
    w_.v = w_.w = w_.a = w_.tau = Eigen::VectorXd::Zero(model_->nv);
    n_ = model_->nv;
  }

  void configure(const VecN& q) const { to_pinocchio_configuration(*p_.robot, q, w_.q); }

  Parameters p_;
  std::shared_ptr<const pinocchio::Model> model_;
  std::shared_ptr<const std::vector<std::string>> names_;
  std::shared_ptr<const std::vector<UrdfParameter>> meaning_;
  VecN damping_, coulomb_;
  int n_ = 0;
  mutable Workspace w_;
};

/// The generic dynamics of euler_lagrange.hpp, routed to forward_dynamics() (found by
/// argument-dependent lookup from the integrators and the FTC law).
inline Vec<double, Eigen::Dynamic> acceleration(const UrdfModel& model, const Vec<double, Eigen::Dynamic>& q,
                                                const Vec<double, Eigen::Dynamic>& dq,
                                                const Vec<double, Eigen::Dynamic>& tau) {
  return model.forward_dynamics(q, dq, tau);
}

}  // namespace gpiftc
