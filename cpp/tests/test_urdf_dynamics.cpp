// A URDF robot's Coriolis product and PD+ model terms (UrdfModel::coriolis, ::feedforward: one
// bilinear RNEA pass, gpiftc/robots/bilinear_rnea.hpp) and forward dynamics (crba_forward_dynamics.hpp)
// against Pinocchio's own algorithms at random states: computeCoriolisMatrix times the vector, crba,
// computeGeneralizedGravity and aba, on a 7-joint robot with a continuous joint (nq ≠ nv). Built
// where Pinocchio is found (GPIFTC_WITH_PINOCCHIO).
#include "check.hpp"

#include <gpiftc/gpiftc.hpp>
#include <gpiftc/robots/urdf_model.hpp>
#include <pinocchio/algorithm/aba.hpp>

#include <fstream>
#include <random>

#include "seven_link_urdf.hpp"

namespace {

using namespace gpiftc;
using V = Vec<double, Eigen::Dynamic>;

UrdfModel robot() {
  const std::string path = "gpiftc_test_seven_link_dynamics.urdf";
  std::ofstream(path) << seven_link_urdf();
  return UrdfModel(std::make_shared<const UrdfRobot>(load_urdf(path)));
}

/// Pinocchio's H(q), C(q, q̇) and g(q) at a state of the model's actuated joints.
struct PinocchioTerms {
  Eigen::MatrixXd H, C;
  Eigen::VectorXd g;
  PinocchioTerms(const UrdfModel& model, const V& q, const V& dq) {
    const pinocchio::Model& m = model.pinocchio_model();
    pinocchio::Data data(m);
    Eigen::VectorXd qf = pinocchio::neutral(m);
    to_pinocchio_configuration(model.robot(), q, qf);
    const Eigen::VectorXd v = dq;
    H = pinocchio::crba(m, data, qf);
    H.triangularView<Eigen::StrictlyLower>() = H.transpose().triangularView<Eigen::StrictlyLower>();
    C = pinocchio::computeCoriolisMatrix(m, data, qf, v);
    g = pinocchio::computeGeneralizedGravity(m, data, qf);
  }
};

/// Random states: angles in [-π, π], velocities and accelerations in [-3, 3].
struct States {
  std::mt19937 rng{2024};
  std::uniform_real_distribution<double> angle{-3.14159, 3.14159}, rate{-3.0, 3.0};
  V next(int n, bool position) {
    V x(n);
    for (int i = 0; i < n; ++i) x(i) = position ? angle(rng) : rate(rng);
    return x;
  }
};

TEST_CASE("coriolis() is Pinocchio's computeCoriolisMatrix times the vector") {
  const UrdfModel model = robot();
  const int n = model.size();
  CHECK(model.pinocchio_model().nq == n + 1);
  States s;
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const V q = s.next(n, true), dq = s.next(n, false), v = s.next(n, false);
    const PinocchioTerms p(model, q, dq);
    const Eigen::VectorXd expected = p.C * v;
    const double scale = expected.norm() + p.g.norm();
    worst = std::max(worst, (model.coriolis(q, dq, v) - expected).cwiseAbs().maxCoeff() / scale);
    // C(q, q̇) q̇ + g is the RNEA's bias
    worst = std::max(worst, (model.coriolis(q, dq, dq) + model.gravity(q) - model.bias(q, dq)).cwiseAbs().maxCoeff() /
                                ((p.C * dq).norm() + p.g.norm()));
  }
  std::printf("  coriolis(): max deviation from computeCoriolisMatrix * v %.2e of |C v| + |g|\n", worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("feedforward() is H a + C v + g of Pinocchio's crba, computeCoriolisMatrix and gravity") {
  const UrdfModel model = robot();
  const int n = model.size();
  States s;
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const V q = s.next(n, true), dq = s.next(n, false), v = s.next(n, false), a = s.next(n, false);
    const PinocchioTerms p(model, q, dq);
    const Eigen::VectorXd expected = p.H * a + p.C * v + p.g;
    const double scale = (p.H * a).norm() + (p.C * v).norm() + p.g.norm();
    worst = std::max(worst, (model.feedforward(q, dq, v, a) - expected).cwiseAbs().maxCoeff() / scale);
  }
  std::printf("  feedforward(): max deviation from H a + C v + g %.2e of |H a| + |C v| + |g|\n", worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("forward_dynamics() is Pinocchio's aba, its friction subtracted from the torque") {
  const UrdfModel model = robot();
  const pinocchio::Model& m = model.pinocchio_model();
  const int n = model.size();
  pinocchio::Data data(m);
  Eigen::VectorXd qf = pinocchio::neutral(m);
  States s;
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const V q = s.next(n, true), dq = s.next(n, false), tau = 10.0 * s.next(n, false);
    to_pinocchio_configuration(model.robot(), q, qf);
    const Eigen::VectorXd v = dq, t = tau - model.friction(dq);
    const Eigen::VectorXd expected = pinocchio::aba(m, data, qf, v, t);
    worst = std::max(
        worst, (model.forward_dynamics(q, dq, tau) - expected).cwiseAbs().maxCoeff() / expected.cwiseAbs().maxCoeff());
  }
  std::printf("  forward_dynamics(): max deviation from aba %.2e of max |q̈|\n", worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("PD+ on a URDF robot is eq. (21) with Pinocchio's H, C and g, with or without the shared H") {
  const UrdfModel model = robot();
  const int n = model.size();
  PdPlusGains<double, Eigen::Dynamic> gains;
  gains.kp = V::LinSpaced(n, 100.0, 40.0), gains.kv = V::LinSpaced(n, 30.0, 10.0);
  PdPlus<UrdfModel> pd(model, gains);
  States s;
  for (int k = 0; k < 20; ++k) {
    const V q = s.next(n, true), dq = s.next(n, false);
    const Reference<double, Eigen::Dynamic> ref{s.next(n, true), s.next(n, false), s.next(n, false)};
    const PinocchioTerms p(model, q, dq);
    const Eigen::VectorXd expected =
        gains.kp.cwiseProduct(ref.q - q) + gains.kv.cwiseProduct(ref.dq - dq) + p.H * ref.ddq + p.C * ref.dq + p.g;
    const V tau = pd.output(q, dq, ref);
    CHECK((tau - expected).cwiseAbs().maxCoeff() < 1e-12 * expected.norm());
    CHECK(pd.output(q, dq, ref, model.inertia(q)) == tau);
  }
}

}  // namespace
