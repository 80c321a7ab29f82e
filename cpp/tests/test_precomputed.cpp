// The host-to-firmware hand-off (observer.hpp, prefilter.hpp, ftc.hpp): a controller built from
// another's discretization() computes the same torques bit for bit, for float and double, the
// pendulum and the arm, Euler and ZOH, with and without a prefilter; matrices of another design or
// dt, non-finite ones and a non-zero padding are refused.
#include "check.hpp"

#include <gpiftc/gpiftc.hpp>

#include <cstring>

namespace {

using gpiftc::Vec;

template <class Model>
void same_trajectory(const Model& model, gpiftc::FtcGains<typename Model::Scalar, Model::dof, 3> g, const char* name) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  using C = gpiftc::FtcController<Model, gpiftc::PdPlus<Model>, 3>;
  const gpiftc::PdPlus<Model> pd(model, gpiftc::PdPlusGains<T, N>());
  const gpiftc::Saturation<T, N> sat(Vec<T, N>::Constant(T(4.48)));
  C a(model, pd, g, sat, 1e-4);
  C b(model, pd, g, a.discretization(), sat, 1e-4);
  CHECK(a.is_valid() && b.is_valid());
  gpiftc::Reference<T, N> r;
  Vec<T, N> q = Vec<T, N>::Constant(T(0.2)), qd = Vec<T, N>::Zero();
  int identical = 0;
  const int ticks = 20000;
  for (int k = 0; k < ticks; ++k) {
    r.q.setConstant(T(0.5) * T(std::sin(1e-4 * k)));
    const auto ta = a.step(q, qd, r).tau_applied;
    const auto tb = b.step(q, qd, r).tau_applied;
    identical += std::memcmp(ta.data(), tb.data(), sizeof(T) * N) == 0;
    qd += T(1e-4) * (ta - T(0.3) * q);
    q += T(1e-4) * qd;
  }
  std::printf("  %s: %d/%d ticks bit-identical\n", name, identical, ticks);
  CHECK(identical == ticks);
  CHECK(b.law().observer().spectral_radius() == a.law().observer().spectral_radius());
}

void test_round_trips() {
  using P = gpiftc::Pendulum<float>;
  gpiftc::FtcGains<float, 1, 3> g;
  same_trajectory(P(), g, "pendulum float, ZOH");
  g.prefilter.order = 2;
  g.prefilter.cutoff = 300.0;
  same_trajectory(P(), g, "pendulum float, ZOH, 2nd-order prefilter");
  gpiftc::FtcGains<double, 1, 3> gd;
  gd.discretization = gpiftc::Discretization::euler;
  gd.prefilter.order = 1;
  same_trajectory(gpiftc::Pendulum<double>(), gd, "pendulum double, Euler, 1st-order prefilter");
  gpiftc::FtcGains<double, 2, 3> ga;
  ga.observer = gpiftc::ObserverGains<2, 3>::paper(1.5, 12.0, 8.0);
  same_trajectory(gpiftc::PlanarArm<double>(), ga, "arm double, ZOH, another design");
}

void test_refusals() {
  using M = gpiftc::Pendulum<double>;
  using C = gpiftc::FtcController<M, gpiftc::PdPlus<M>, 3>;
  const M model;
  const gpiftc::PdPlus<M> pd(model, {});
  const gpiftc::Saturation<double, 1> sat(Vec<double, 1>::Constant(4.48));
  const gpiftc::FtcGains<double, 1, 3> g;
  const C a(model, pd, g, sat, 1e-4);
  const auto d = a.discretization();
  CHECK_THROWS(C(model, pd, g, d, sat, 2e-4), gpiftc::ConfigError, "not those of this design and dt");
  gpiftc::FtcGains<double, 1, 3> other = g;
  other.observer = gpiftc::ObserverGains<1, 3>::paper(2.0, 11.0);
  CHECK_THROWS(C(model, pd, other, d, sat, 1e-4), gpiftc::ConfigError, "not those of this design and dt");
  other = g;
  other.discretization = gpiftc::Discretization::euler;
  CHECK_THROWS(C(model, pd, other, d, sat, 1e-4), gpiftc::ConfigError, "not those of this design and dt");
  other = g;
  other.prefilter.order = 1;
  CHECK_THROWS(C(model, pd, other, d, sat, 1e-4), gpiftc::ConfigError, "prefilter: the precomputed matrices");
  auto bad = d;
  bad.observer.phi[0](2, 3) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS(C(model, pd, g, bad, sat, 1e-4), gpiftc::ConfigError, "row 2: entries must be finite");
  bad = d;
  bad.observer.gains.order = 2;
  other = g;
  other.observer.order = 2;  // p = 3 matrices read as p = 2: their 5th row and column are not zero
  CHECK_THROWS(C(model, pd, other, bad, sat, 1e-4), gpiftc::ConfigError, "zero outside the (p+2)x(p+2) block");
  // Standalone blocks, without raising: the status says why.
  const gpiftc::GpiObserver<double, 1, 3> obs(other.observer, 1e-4, gpiftc::Discretization::zoh, bad.observer, false);
  CHECK(!obs.is_valid());
  CHECK_CONTAINS(obs.status().message, "observer matrices of channel 0");
  gpiftc::PrefilterDesign pf;
  pf.order = 1;
  const gpiftc::Prefilter<double, 1> f(pf, 1e-4, d.prefilter, false);
  CHECK(!f.is_valid());
}

}  // namespace

int main() {
  test_round_trips();
  test_refusals();
  return check::finish();
}
