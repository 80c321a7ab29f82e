// Plant models (model/*.hpp) and integrators (integrate.hpp): the formulas of
// docs/discrete-equations.md, Euler–Lagrange structure (SPD inertia, Christoffel C, skew-symmetric
// Ḣ − 2C, gravity from a potential, energy balance), integrator convergence orders, validation.
#include "check.hpp"

#include <gpiftc/integrate.hpp>
#include <gpiftc/model/chain.hpp>
#include <gpiftc/model/pendulum.hpp>
#include <gpiftc/model/planar_arm.hpp>

#include <limits>
#include <random>
#include <string>
#include <utility>

namespace {

using gpiftc::Integrator;
using gpiftc::MechanicalState;
using gpiftc::Pendulum;
using gpiftc::PlanarArm;
using gpiftc::Vec;

template <class Model>
MechanicalState<typename Model::Scalar, Model::dof> state(double q0, double dq0) {
  using T = typename Model::Scalar;
  MechanicalState<T, Model::dof> x;
  for (int i = 0; i < Model::dof; ++i) {
    x.q(i) = T(q0 * (1.0 - 0.6 * i));
    x.dq(i) = T(dq0 * (1.0 + 0.5 * i));
  }
  return x;
}

template <class Model>
MechanicalState<typename Model::Scalar, Model::dof> run(const Model& model, Integrator method,
                                                        MechanicalState<typename Model::Scalar, Model::dof> x,
                                                        const Vec<typename Model::Scalar, Model::dof>& tau, double dt,
                                                        long long steps) {
  using T = typename Model::Scalar;
  for (long long k = 0; k < steps; ++k) gpiftc::integrate_step(method, model, x, tau, T(dt));
  return x;
}

template <class T, int N>
double dist(const MechanicalState<T, N>& a, const MechanicalState<T, N>& b) {
  return std::max(double((a.q - b.q).cwiseAbs().maxCoeff()), double((a.dq - b.dq).cwiseAbs().maxCoeff()));
}

// ------------------------------------------------------------------ formulas of the docs

template <class T>
void test_pendulum_formulas() {
  gpiftc::PendulumParameters<T> p;
  p.L = T(0.5), p.M = T(0.3), p.m = T(0.2), p.N = T(2), p.J = T(0.01), p.g = T(9.81), p.B = T(0.05), p.Fc = T(0.02);
  const Pendulum<T> model(p);
  CHECK(model.is_valid());
  const double tol = is_float<T>() ? 1e-6 : 1e-14;
  const double h = 0.01 + 0.25 / 4.0 * (0.1 + 0.2);   // J + L²/N² (M/3 + m)
  const double gg = (0.15 + 0.2) * 9.81 * 0.5 / 2.0;  // (1/N)(M/2 + m) g L
  for (double q : {-2.0, -0.3, 0.0, 0.7, 3.0}) {
    const Vec<T, 1> vq = Vec<T, 1>::Constant(T(q)), vqd = Vec<T, 1>::Constant(T(1.3));
    CHECK_NEAR(model.inertia(vq)(0, 0), h, tol * h);
    CHECK_NEAR(model.gravity(vq)(0), gg * std::sin(double(T(q))), tol * gg);
    CHECK(model.coriolis(vq, vqd, vqd)(0) == T(0));
  }
  CHECK_NEAR(model.friction(Vec<T, 1>(T(2)))(0), 0.05 * 2 + 0.02, tol);
  CHECK_NEAR(model.friction(Vec<T, 1>(T(-2)))(0), -0.05 * 2 - 0.02, tol);
  CHECK(model.friction(Vec<T, 1>(T(0)))(0) == T(0));  // sign(0) = 0
  CHECK(gpiftc::sign(T(0)) == T(0) && gpiftc::sign(T(-3)) == T(-1) && gpiftc::sign(T(0.1)) == T(1));
  // q̈ = H⁻¹ (τ − g − friction)
  const Vec<T, 1> q(T(0.4)), dq(T(-0.8)), tau(T(0.7));
  const double ddq = (0.7 - gg * std::sin(double(T(0.4))) - (0.05 * -0.8 - 0.02)) / h;
  CHECK_NEAR(gpiftc::acceleration(model, q, dq, tau)(0), ddq, 10 * tol * std::fabs(ddq));
  CHECK(!model.frictionless());
  CHECK(gpiftc::sign(std::numeric_limits<T>::quiet_NaN()) == T(0));
  // A frictionless model (the paper's nominal one) skips the term: q̈ = H⁻¹ (τ − g), the same
  // value, bit for bit, as with the zero friction subtracted. Either coefficient makes it count.
  for (const auto& [B, Fc] : {std::pair<T, T>{T(0), T(0)}, {T(0), T(0.02)}, {T(0.05), T(0)}}) {
    gpiftc::PendulumParameters<T> f = p;
    f.B = B, f.Fc = Fc;
    const Pendulum<T> m(f);
    CHECK(m.frictionless() == (B == T(0) && Fc == T(0)));
    for (T v : {T(-0.8), T(0), T(2)}) {
      const Vec<T, 1> w(v);
      const Vec<T, 1> by_formula = (tau - m.gravity(q) - m.friction(w)) * (T(1) / m.inertia(q)(0, 0));
      CHECK(gpiftc::acceleration(m, q, w, tau)(0) == by_formula(0));
    }
  }
  // The paper's numbers (§4.1) are the defaults.
  const Pendulum<T> paper;
  CHECK(paper.parameters().L == T(0.24) && paper.parameters().N == T(26) && paper.parameters().J == T(0.0079));
  const double h_paper = 0.0079 + 0.24 * 0.24 / (26.0 * 26.0) * (0.0883 / 3 + 0.05);
  CHECK_NEAR(paper.inertia(q)(0, 0), h_paper, tol * h_paper);
}

template <class T>
void test_arm_formulas() {
  const PlanarArm<T> arm;
  CHECK(arm.is_valid());
  const auto& P = arm.parameters();
  const double m1 = P.m1, m2 = P.m2, l1 = P.l1, lc1 = P.lc1, lc2 = P.lc2, I1 = P.I1, I2 = P.I2, g = P.g;
  const double tol = is_float<T>() ? 2e-6 : 1e-13;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec<T, 2> q(T(u(rng)), T(u(rng))), dq(T(u(rng)), T(u(rng))), v(T(u(rng)), T(u(rng)));
    const double q1 = double(q(0)), q2 = double(q(1)), w1 = double(dq(0)), w2 = double(dq(1));
    const double c2 = std::cos(q2), hh = m2 * l1 * lc2 * std::sin(q2);
    const double H11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I1 + I2;
    const double H12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2, H22 = m2 * lc2 * lc2 + I2;
    const auto H = arm.inertia(q);
    CHECK_NEAR(H(0, 0), H11, tol * H11);
    CHECK_NEAR(H(0, 1), H12, tol * H11);
    CHECK_NEAR(H(1, 0), H12, tol * H11);
    CHECK_NEAR(H(1, 1), H22, tol * H11);
    // C(q, q̇) = [[-h q̇2, -h (q̇1 + q̇2)], [h q̇1, 0]] applied to v
    const auto cv = arm.coriolis(q, dq, v);
    const double cv1 = -hh * w2 * double(v(0)) - hh * (w1 + w2) * double(v(1)), cv2 = hh * w1 * double(v(0));
    CHECK_NEAR(cv(0), cv1, tol * 10);
    CHECK_NEAR(cv(1), cv2, tol * 10);
    const auto gv = arm.gravity(q);
    const double g1 = (m1 * lc1 + m2 * l1) * g * std::sin(q1) + m2 * lc2 * g * std::sin(q1 + q2);
    const double g2 = m2 * lc2 * g * std::sin(q1 + q2);
    CHECK_NEAR(gv(0), g1, tol * 20);
    CHECK_NEAR(gv(1), g2, tol * 20);
  }
  gpiftc::PlanarArmParameters<T> pf;
  pf.B1 = T(0.3), pf.B2 = T(0.2), pf.Fc1 = T(0.5), pf.Fc2 = T(0.25);
  const PlanarArm<T> fr(pf);
  const auto f = fr.friction(Vec<T, 2>(T(2), T(-1)));
  CHECK_NEAR(f(0), 0.3 * 2 + 0.5, tol * 10);
  CHECK_NEAR(f(1), -0.2 - 0.25, tol * 10);
  const auto f0 = fr.friction(Vec<T, 2>(T(0), T(0)));
  CHECK(f0(0) == T(0) && f0(1) == T(0));
  // acceleration = H⁻¹ (τ − C q̇ − g − f), solved by hand (Cramer)
  const Vec<T, 2> q(T(0.3), T(-0.9)), dq(T(1.1), T(-0.4)), tau(T(2.0), T(-0.5));
  const Vec<T, 2> rhs = tau - fr.coriolis(q, dq, dq) - fr.gravity(q) - fr.friction(dq);
  const auto H = fr.inertia(q);
  const double det = double(H(0, 0)) * double(H(1, 1)) - double(H(0, 1)) * double(H(1, 0));
  const double a1 = (double(H(1, 1)) * double(rhs(0)) - double(H(0, 1)) * double(rhs(1))) / det;
  const double a2 = (double(H(0, 0)) * double(rhs(1)) - double(H(1, 0)) * double(rhs(0))) / det;
  const auto acc = gpiftc::acceleration(fr, q, dq, tau);
  CHECK_NEAR(acc(0), a1, (is_float<T>() ? 1e-4 : 1e-11) * std::max(1.0, std::fabs(a1)));
  CHECK_NEAR(acc(1), a2, (is_float<T>() ? 1e-4 : 1e-11) * std::max(1.0, std::fabs(a2)));
}

// ------------------------------------------------------------------ Euler–Lagrange structure

template <class T>
void test_arm_inertia_spd() {
  const PlanarArm<T> arm;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  int bad = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Vec<T, 2> q(T(u(rng)), T(u(rng)));
    if (trial == 0) q << T(0), T(0);
    if (trial == 1) q << T(1), T(3.14159265358979);
    const auto H = arm.inertia(q);
    const bool symmetric = H(0, 1) == H(1, 0);
    const double det = double(H(0, 0)) * double(H(1, 1)) - double(H(0, 1)) * double(H(1, 0));
    const bool pd = H(0, 0) > T(0) && H(1, 1) > T(0) && det > 0.0 && H.llt().info() == Eigen::Success;
    if (!symmetric || !pd) ++bad;
  }
  CHECK(bad == 0);
  // Also for a strongly coupled arm (heavy, long second link). (With I1 = I2 = lc1 = 0 it would be
  // singular at q2 = 0: det H = m2² l1² lc2² sin² q2 + terms in I1, I2, lc1.)
  gpiftc::PlanarArmParameters<T> p;
  p.m2 = T(10), p.lc2 = T(0.5), p.I2 = T(0.01), p.I1 = T(0.01), p.lc1 = T(0);
  const PlanarArm<T> heavy(p);
  for (double q2 = -3.2; q2 < 3.2; q2 += 0.1) {
    const auto H = heavy.inertia(Vec<T, 2>(T(0.2), T(q2)));
    const double det = double(H(0, 0)) * double(H(1, 1)) - double(H(0, 1)) * double(H(1, 0));
    CHECK(H(0, 1) == H(1, 0) && det > 0.0 && H(0, 0) > T(0));
  }
}

/// C(q, q̇) as a matrix from the model's C(q, q̇) v.
template <class Model>
Eigen::Matrix2d coriolis_matrix(const Model& m, const Eigen::Vector2d& q, const Eigen::Vector2d& dq) {
  Eigen::Matrix2d c;
  c.col(0) = m.coriolis(q, dq, Eigen::Vector2d(1, 0));
  c.col(1) = m.coriolis(q, dq, Eigen::Vector2d(0, 1));
  return c;
}

void test_arm_christoffel_and_skew() {
  const PlanarArm<double> arm;
  // (a) C is the Christoffel-symbol matrix of H: c_kj = Σ_i ½ (∂H_kj/∂q_i + ∂H_ki/∂q_j − ∂H_ij/∂q_k) q̇_i.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  double worst_c = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector2d q(u(rng), u(rng)), dq(u(rng), u(rng));
    const double h = 1e-6;
    Eigen::Matrix2d dH[2];
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e(i) = h;
      dH[i] = (arm.inertia(q + e) - arm.inertia(q - e)) / (2 * h);
    }
    Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) c(k, j) += 0.5 * (dH[i](k, j) + dH[j](k, i) - dH[k](i, j)) * dq(i);
    worst_c = std::max(worst_c, (c - coriolis_matrix(arm, q, dq)).cwiseAbs().maxCoeff());
  }
  CHECK(worst_c < 1e-8);

  // (b) Ḣ − 2C is skew-symmetric along a trajectory; Ḣ by central differences of H(q(t)).
  MechanicalState<double, 2> x;
  x.q << 0.5, -1.0;
  x.dq << 2.0, -3.0;
  const double dt = 1e-4;
  const Eigen::Vector2d tau(1.0, -0.3);
  MechanicalState<double, 2> prev = x;
  gpiftc::rk4_step(arm, x, tau, dt);
  double worst_sym = 0.0, worst_quad = 0.0, smallest_n = 1e300;
  std::mt19937 r2(9);
  for (int k = 1; k < 20000; ++k) {
    MechanicalState<double, 2> next = x;
    gpiftc::rk4_step(arm, next, tau, dt);
    if (k % 500 == 0) {
      const Eigen::Matrix2d hdot = (arm.inertia(next.q) - arm.inertia(prev.q)) / (2 * dt);
      const Eigen::Matrix2d n = hdot - 2.0 * coriolis_matrix(arm, x.q, x.dq);
      const double scale = std::max(1.0, n.cwiseAbs().maxCoeff());
      worst_sym = std::max(worst_sym, (n + n.transpose()).cwiseAbs().maxCoeff() / scale);
      const Eigen::Vector2d v(u(r2), u(r2));
      worst_quad = std::max(worst_quad, std::fabs(v.dot(n * v)) / (scale * v.squaredNorm()));
      if (std::fabs(x.dq(0)) + std::fabs(x.dq(1)) > 0.1 && std::fabs(std::sin(x.q(1))) > 0.1)
        smallest_n = std::min(smallest_n, n.cwiseAbs().maxCoeff());
    }
    prev = x;
    x = next;
  }
  std::printf("  arm: max |N + N^T| / |N| = %.3g along the trajectory (N = Hdot - 2C)\n", worst_sym);
  CHECK(worst_sym < 1e-6);
  CHECK(worst_quad < 1e-6);
  CHECK(smallest_n > 1e-3 && smallest_n < 1e300);  // the property was tested on a non-trivial N
}

/// g(q) = ∂U/∂q with U the potential energy (angles from the downward vertical).
template <class Model>
double potential(const Model& m, const Vec<double, Model::dof>& q);
template <>
double potential(const Pendulum<double>& m, const Vec<double, 1>& q) {
  const auto& p = m.parameters();
  return -(p.M / 2 + p.m) * p.g * p.L / p.N * std::cos(q(0));
}
template <>
double potential(const PlanarArm<double>& m, const Vec<double, 2>& q) {
  const auto& p = m.parameters();
  return -(p.m1 * p.lc1 + p.m2 * p.l1) * p.g * std::cos(q(0)) - p.m2 * p.lc2 * p.g * std::cos(q(0) + q(1));
}
template <class Model>
double energy(const Model& m, const MechanicalState<double, Model::dof>& x) {
  return 0.5 * x.dq.dot(m.inertia(x.q) * x.dq) + potential(m, x.q);
}

template <class Model>
void test_gravity_and_energy(const Model& frictionless, const Model& with_friction) {
  constexpr int N = Model::dof;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Vec<double, N> q;
    for (int i = 0; i < N; ++i) q(i) = u(rng);
    for (int i = 0; i < N; ++i) {
      Vec<double, N> e = Vec<double, N>::Zero();
      e(i) = 1e-6;
      const double du =
          (potential(frictionless, Vec<double, N>(q + e)) - potential(frictionless, Vec<double, N>(q - e))) / 2e-6;
      worst = std::max(worst, std::fabs(du - frictionless.gravity(q)(i)));
    }
  }
  CHECK(worst < 1e-7);
  // Energy is conserved without friction and torque (RK4, small dt) and decreases with friction.
  MechanicalState<double, N> x = state<Model>(0.8, 1.5);
  const double e0 = energy(frictionless, x);
  double drift = 0.0;
  for (int k = 0; k < 20000; ++k) {
    gpiftc::rk4_step(frictionless, x, Vec<double, N>::Zero(), 1e-4);
    drift = std::max(drift, std::fabs(energy(frictionless, x) - e0));
  }
  std::printf("  dof %d: energy drift without friction over 2 s: %.3g (E0 = %.4g)\n", N, drift, e0);
  CHECK(drift < 1e-9 * std::max(1.0, std::fabs(e0)));
  MechanicalState<double, N> y = state<Model>(0.8, 1.5);
  double e_prev = energy(with_friction, y);
  int increases = 0;
  for (int k = 0; k < 20000; ++k) {
    gpiftc::rk4_step(with_friction, y, Vec<double, N>::Zero(), 1e-4);
    const double e = energy(with_friction, y);
    if (e > e_prev + 1e-12) ++increases;
    e_prev = e;
  }
  CHECK(increases == 0);
  CHECK(e_prev < e0 - 1e-6);
}

// ------------------------------------------------------------------ integrators

template <class Model>
void test_convergence(const Model& model, double dt0, long long steps0, const char* name) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  Vec<T, N> tau;
  for (int i = 0; i < N; ++i) tau(i) = T(0.003 * (i + 1));
  if (N == 2) tau << T(1.5), T(-0.4);
  const auto x0 = state<Model>(1.0, 0.5);
  const auto ref = run(model, Integrator::rk4, x0, tau, dt0 / 256, steps0 * 256);
  // RK4: halving dt divides the error by ~16.
  const double e1 = dist(run(model, Integrator::rk4, x0, tau, dt0, steps0), ref);
  const double e2 = dist(run(model, Integrator::rk4, x0, tau, dt0 / 2, steps0 * 2), ref);
  const double e3 = dist(run(model, Integrator::rk4, x0, tau, dt0 / 4, steps0 * 4), ref);
  std::printf("  %s rk4: errors %.3g %.3g %.3g, ratios %.3f %.3f\n", name, e1, e2, e3, e1 / e2, e2 / e3);
  CHECK(e1 / e2 > 14.0 && e1 / e2 < 18.5);
  CHECK(e2 / e3 > 14.0 && e2 / e3 < 18.5);
  CHECK(e1 < 1e-3);  // in the asymptotic regime
  // Semi-implicit Euler: first order (ratio ~2).
  const double s1 = dist(run(model, Integrator::semi_implicit_euler, x0, tau, dt0 / 8, steps0 * 8), ref);
  const double s2 = dist(run(model, Integrator::semi_implicit_euler, x0, tau, dt0 / 16, steps0 * 16), ref);
  const double s3 = dist(run(model, Integrator::semi_implicit_euler, x0, tau, dt0 / 32, steps0 * 32), ref);
  std::printf("  %s semi-implicit euler: errors %.3g %.3g %.3g, ratios %.3f %.3f\n", name, s1, s2, s3, s1 / s2,
              s2 / s3);
  CHECK(s1 / s2 > 1.8 && s1 / s2 < 2.2);
  CHECK(s2 / s3 > 1.8 && s2 / s3 < 2.2);
}

template <class Model>
void test_step_formulas(const Model& model) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  auto x = state<Model>(0.4, -0.7);
  Vec<T, N> tau = Vec<T, N>::Constant(T(0.2));
  const T dt = T(1e-3);
  // Semi-implicit Euler, literally: q̇⁺ = q̇ + dt q̈(q, q̇), q⁺ = q + dt q̇⁺.
  const Vec<T, N> qd_next = x.dq + dt * gpiftc::acceleration(model, x.q, x.dq, tau);
  const Vec<T, N> q_next = x.q + dt * qd_next;
  auto y = x;
  gpiftc::semi_implicit_euler_step(model, y, tau, dt);
  CHECK(y.q == q_next && y.dq == qd_next);
  auto z = x;
  gpiftc::integrate_step(Integrator::semi_implicit_euler, model, z, tau, dt);
  CHECK(z.q == y.q && z.dq == y.dq);
  // integrate_step(rk4) is rk4_step.
  auto a = x, b = x;
  gpiftc::rk4_step(model, a, tau, dt);
  gpiftc::integrate_step(Integrator::rk4, model, b, tau, dt);
  CHECK(a.q == b.q && a.dq == b.dq);
}

/// The float kernel integrates like the double one (same dt).
template <template <class> class M>
void test_float_matches_double(double dt, long long steps, const char* name) {
  const M<double> md;
  const M<float> mf;
  constexpr int N = M<double>::dof;
  const auto xd = run(md, Integrator::rk4, state<M<double>>(1.0, 0.5), Vec<double, N>::Constant(0.1), dt, steps);
  const auto xf = run(mf, Integrator::rk4, state<M<float>>(1.0, 0.5), Vec<float, N>::Constant(0.1f), dt, steps);
  const double d = std::max((xd.q - xf.q.template cast<double>()).cwiseAbs().maxCoeff(),
                            (xd.dq - xf.dq.template cast<double>()).cwiseAbs().maxCoeff());
  std::printf("  %s: float vs double rk4 after %lld steps: %.3g\n", name, steps, d);
  CHECK(d < 1e-4);
}

// ------------------------------------------------------------------ validation

template <class T>
void test_pendulum_validation() {
  using P = gpiftc::PendulumParameters<T>;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  struct Case {
    T P::* field;
    T value;
    const char* name;
  };
  const Case cases[] = {
      {&P::L, T(-0.1), "pendulum.L"}, {&P::L, T(0), "pendulum.L"},     {&P::L, nan, "pendulum.L"},
      {&P::M, T(-1), "pendulum.M"},   {&P::m, T(-0.01), "pendulum.m"}, {&P::N, T(0), "pendulum.N"},
      {&P::N, T(-26), "pendulum.N"},  {&P::J, T(0), "pendulum.J"},     {&P::J, nan, "pendulum.J"},
      {&P::g, nan, "pendulum.g"},     {&P::g, inf, "pendulum.g"},      {&P::B, T(-0.01), "pendulum.B"},
      {&P::Fc, inf, "pendulum.Fc"},   {&P::M, nan, "pendulum.M"}};
  for (const Case& c : cases) {
    P p;
    p.*(c.field) = c.value;
    CHECK_THROWS(Pendulum<T>(p), gpiftc::ConfigError, c.name);
    CHECK_THROWS(Pendulum<T>(p), gpiftc::ConfigError, "got");
  }
  {  // zero masses and friction are allowed; negative gravity too (it is only required finite)
    P p;
    p.M = T(0), p.m = T(0), p.B = T(0), p.Fc = T(0), p.g = T(-9.8);
    const Pendulum<T> ok(p);
    CHECK(ok.is_valid() && ok.status().ok);
  }
  // Parameters by index and name; with_parameter validates the new value (parameter fault, eq. 10).
  const Pendulum<T> base;
  CHECK(Pendulum<T>::parameter_name(2) == std::string("m"));
  CHECK(Pendulum<T>::parameter_name(8) == std::string("") && Pendulum<T>::parameter_name(-1) == std::string(""));
  CHECK(gpiftc::parameter_index<Pendulum<T>>("m") == 2 && gpiftc::parameter_index<Pendulum<T>>("Fc") == 7);
  CHECK(gpiftc::parameter_index<Pendulum<T>>("nope") == -1);
  const Pendulum<T> heavier = base.with_parameter(2, base.parameter(2) + T(0.1));
  CHECK(heavier.parameter(2) == base.parameter(2) + T(0.1));
  CHECK(base.parameter(2) == T(0.05));  // the original is untouched
  CHECK(heavier.inertia(Vec<T, 1>::Zero())(0, 0) > base.inertia(Vec<T, 1>::Zero())(0, 0));
  CHECK_THROWS(base.with_parameter(2, T(-1)), gpiftc::ConfigError, "pendulum.m");
  for (int i = 0; i < Pendulum<T>::num_parameters; ++i)
    CHECK(gpiftc::parameter_index<Pendulum<T>>(Pendulum<T>::parameter_name(i)) == i);
}

template <class T>
void test_arm_validation() {
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  using A = PlanarArm<T>;
  struct Case {
    int index;
    T value;
    const char* name;
  };
  const Case cases[] = {{0, T(-1), "planar_arm.m1"},   {0, T(0), "planar_arm.m1"},     {1, T(0), "planar_arm.m2"},
                        {2, nan, "planar_arm.l1"},     {3, T(-0.1), "planar_arm.lc1"}, {4, inf, "planar_arm.lc2"},
                        {5, T(-1), "planar_arm.I1"},   {6, nan, "planar_arm.I2"},      {7, nan, "planar_arm.g"},
                        {7, inf, "planar_arm.g"},      {8, T(-0.2), "planar_arm.B1"},  {9, nan, "planar_arm.B2"},
                        {10, T(-1), "planar_arm.Fc1"}, {11, inf, "planar_arm.Fc2"}};
  for (const Case& c : cases) {
    gpiftc::PlanarArmParameters<T> p;
    *A::parameter_field(p, c.index) = c.value;
    CHECK_THROWS(A(p), gpiftc::ConfigError, c.name);
    CHECK_THROWS(A().with_parameter(c.index, c.value), gpiftc::ConfigError, c.name);
  }
  for (int i = 0; i < A::num_parameters; ++i) CHECK(gpiftc::parameter_index<A>(A::parameter_name(i)) == i);
  CHECK(gpiftc::parameter_index<A>("g") == 7);
  const A base;
  const A other = base.with_parameter(1, T(3));
  CHECK(other.parameters().m2 == T(3) && base.parameters().m2 == T(2.0458));
}

/// parameter(i) and with_parameter(i, v) (ModelBase, one implementation for every model) read and
/// write exactly the field parameter_field() names, leave the original untouched, and refuse an
/// index out of range instead of editing parameter 0.
template <class Model>
void test_parameter_access(const char* name) {
  using T = typename Model::Scalar;
  const Model base;
  for (int i = 0; i < Model::num_parameters; ++i) {
    typename Model::Parameters p = base.parameters();
    const T field = *Model::parameter_field(p, i);
    CHECK(base.parameter(i) == field);
    const T value = field == T(0) ? T(0.125) : field * T(1.25);  // valid, and different
    const Model changed = base.with_parameter(i, value);
    CHECK(changed.parameter(i) == value && value != field && base.parameter(i) == field);
    for (int j = 0; j < Model::num_parameters; ++j)
      if (j != i) CHECK(changed.parameter(j) == base.parameter(j));
  }
  for (int bad : {-1, Model::num_parameters})
    CHECK_THROWS(base.with_parameter(bad, T(1)), gpiftc::ConfigError, "parameter index");
  std::printf("  parameter access: %s, %d parameters\n", name, Model::num_parameters);
}

}  // namespace

TEST_CASE("test_pendulum_formulas<double>()") { test_pendulum_formulas<double>(); }

TEST_CASE("test_pendulum_formulas<float>()") { test_pendulum_formulas<float>(); }

TEST_CASE("test_arm_formulas<double>()") { test_arm_formulas<double>(); }

TEST_CASE("test_arm_formulas<float>()") { test_arm_formulas<float>(); }

TEST_CASE("test_arm_inertia_spd<double>()") { test_arm_inertia_spd<double>(); }

TEST_CASE("test_arm_inertia_spd<float>()") { test_arm_inertia_spd<float>(); }

TEST_CASE("test_arm_christoffel_and_skew()") { test_arm_christoffel_and_skew(); }

TEST_CASE("test_gravity_and_energy: pendulum, planar arm") {
  gpiftc::PendulumParameters<double> p;
  p.B = 0, p.Fc = 0;
  gpiftc::PendulumParameters<double> pf;
  pf.Fc = 0;
  test_gravity_and_energy(Pendulum<double>(p), Pendulum<double>(pf));
  gpiftc::PlanarArmParameters<double> a;
  a.B1 = a.B2 = 0;
  test_gravity_and_energy(PlanarArm<double>(a), PlanarArm<double>());
}

TEST_CASE("test_convergence: pendulum (paper), pendulum (fast), planar arm") {
  // Convergence needs smooth dynamics: no Coulomb friction (sign(q̇) is discontinuous).
  gpiftc::PendulumParameters<double> p;
  p.Fc = 0;
  test_convergence(Pendulum<double>(p), 0.1, 50, "pendulum (paper)");
  gpiftc::PendulumParameters<double> fast;  // the oracle's smoother, faster pendulum
  fast.L = 0.5, fast.M = 0.3, fast.m = 0.2, fast.N = 1, fast.J = 0.01, fast.g = 9.81, fast.B = 0.05, fast.Fc = 0;
  test_convergence(Pendulum<double>(fast), 0.02, 50, "pendulum (fast)");
  test_convergence(PlanarArm<double>(), 0.01, 100, "planar arm");
}

TEST_CASE("test_step_formulas(Pendulum<double>())") { test_step_formulas(Pendulum<double>()); }

TEST_CASE("test_step_formulas(Pendulum<float>())") { test_step_formulas(Pendulum<float>()); }

TEST_CASE("test_step_formulas(PlanarArm<double>())") { test_step_formulas(PlanarArm<double>()); }

TEST_CASE("test_step_formulas(PlanarArm<float>())") { test_step_formulas(PlanarArm<float>()); }

TEST_CASE("test_float_matches_double<Pendulum>(1e-3, 2000, \"pendulum\")") {
  test_float_matches_double<Pendulum>(1e-3, 2000, "pendulum");
}

TEST_CASE("test_float_matches_double<PlanarArm>(1e-3, 2000, \"planar arm\")") {
  test_float_matches_double<PlanarArm>(1e-3, 2000, "planar arm");
}

TEST_CASE("test_pendulum_validation<double>()") { test_pendulum_validation<double>(); }

TEST_CASE("test_pendulum_validation<float>()") { test_pendulum_validation<float>(); }

TEST_CASE("test_arm_validation<double>()") { test_arm_validation<double>(); }

TEST_CASE("test_arm_validation<float>()") { test_arm_validation<float>(); }

TEST_CASE("test_parameter_access<Pendulum<double>>(\"pendulum double\")") {
  test_parameter_access<Pendulum<double>>("pendulum double");
}

TEST_CASE("test_parameter_access<PlanarArm<float>>(\"planar arm float\")") {
  test_parameter_access<PlanarArm<float>>("planar arm float");
}

TEST_CASE("test_parameter_access<gpiftc::Chain<double, 4>>(\"chain n = 4 double\")") {
  test_parameter_access<gpiftc::Chain<double, 4>>("chain n = 4 double");
}
