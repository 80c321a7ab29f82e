// The blocks simulate() is made of around the controller: FaultyPlant (faulty_plant.hpp, the last
// row of Fig. 3) against the plant, fault and noise models used one by one, and simulate() against
// a loop written out from the blocks.
#include "check.hpp"
#include "scenarios.hpp"

#include <gpiftc/gpiftc.hpp>

#include <cstring>

namespace {

using gpiftc::Integrator;
using gpiftc::Pendulum;
using gpiftc::PlanarArm;
using gpiftc::Vec;

template <class T, int N>
bool same_bits(const Vec<T, N>& a, const Vec<T, N>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(T) * N) == 0;
}

template <class T, int N>
gpiftc::PlantFaults<T, N> all_faults(int parameter_index) {
  gpiftc::PlantFaults<T, N> f;
  f.actuator.shape = gpiftc::FaultShape::ramp;
  f.actuator.magnitude = Vec<T, N>::Constant(T(0.7));
  f.actuator.onset = T(0.02);
  f.sensor.bias = Vec<T, N>::Constant(T(0.01));
  f.sensor.drift = Vec<T, N>::Constant(T(-0.2));
  f.sensor.onset = T(0.03);
  f.parameter.index = parameter_index;
  f.parameter.delta = T(0.3);
  f.parameter.onset = T(0.025);
  f.disturbance.offset = Vec<T, N>::Constant(T(0.05));
  f.disturbance.amplitude = Vec<T, N>::Constant(T(0.1));
  f.disturbance.frequency = T(3);
  f.noise_std = Vec<T, N>::Constant(T(1e-3));
  f.seed = 42;
  return f;
}

/// FaultyPlant, tick by tick, against the models it composes: the sensor offsets plus the seeded
/// noise (one draw per joint, in joint order), τ_p = τ + f_a + Δd, and the integrator on α₀ before
/// the parameter fault's onset and on α₀ + Δα from it on. Bit for bit.
template <class Model>
void test_faulty_plant_composes(int parameter_index, Integrator integrator, const char* name) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  using V = Vec<T, N>;
  const double dt = 1e-3;
  const Model plant;
  const auto faults = all_faults<T, N>(parameter_index);
  gpiftc::FaultyPlant<Model> block(plant, faults, dt, integrator);
  const Model faulty = plant.with_parameter(parameter_index, plant.parameter(parameter_index) + T(0.3));
  CHECK(block.faulty_plant().parameter(parameter_index) == faulty.parameter(parameter_index));
  CHECK(block.faults().onset() == double(T(0.02)));  // the earliest: the actuator fault

  const V q0 = V::Constant(T(0.2)), qd0 = V::Constant(T(-0.1));
  gpiftc::MechanicalState<T, N> x;
  int mismatches = 0;
  for (int pass = 0; pass < 2; ++pass) {  // the second pass after reset(): the same sequence
    block.reset(q0, qd0);
    x.q = q0;
    x.qd = qd0;
    gpiftc::NormalSource normal(42);
    for (long long k = 0; k < 60; ++k) {
      const double t = double(k) * dt;
      const T tt = T(t);
      V q_meas = x.q + faults.sensor.position_offset(tt);
      const V qd_meas = x.qd + faults.sensor.velocity_offset(tt);
      for (int i = 0; i < N; ++i) q_meas(i) += T(faults.noise_std(i) * normal.next());
      const auto& m = block.measure(t);
      if (!same_bits(m.q, q_meas) || !same_bits(m.qd, qd_meas)) ++mismatches;

      const V tau = V::Constant(T(0.3) * std::sin(T(k)));
      const V tau_plant = tau + faults.actuator.value(tt) + faults.disturbance.value(tt);
      gpiftc::integrate_step(integrator, t >= double(faults.parameter.onset) ? faulty : plant, x, tau_plant, T(dt));
      if (!same_bits(block.advance(t, tau), tau_plant)) ++mismatches;
      if (!same_bits(block.state().q, x.q) || !same_bits(block.state().qd, x.qd)) ++mismatches;
    }
  }
  CHECK(mismatches == 0);
  std::printf("  faulty plant: %-34s 2 x 60 ticks, %d mismatches\n", name, mismatches);
}

/// No faults and no noise: the block is the plant and its integrator, and draws nothing.
void test_faulty_plant_without_faults() {
  const Pendulum<double> plant;
  gpiftc::FaultyPlant<Pendulum<double>> block(plant, gpiftc::PlantFaults<double, 1>(), 1e-3);
  CHECK(block.faults().onset() == std::numeric_limits<double>::infinity());
  block.reset(Vec<double, 1>::Constant(0.5), Vec<double, 1>::Zero());
  gpiftc::MechanicalState<double, 1> x;
  x.q(0) = 0.5;
  for (int k = 0; k < 10; ++k) {
    CHECK(block.measure(k * 1e-3).q(0) == x.q(0) && block.measure(k * 1e-3).qd(0) == x.qd(0));
    gpiftc::rk4_step(plant, x, Vec<double, 1>::Constant(0.1), 1e-3);
    CHECK(block.advance(k * 1e-3, Vec<double, 1>::Constant(0.1))(0) == 0.1);
    CHECK(block.state().q(0) == x.q(0));
  }
}

/// An α₀ + Δα that is no valid model is refused when the block is built.
void test_faulty_plant_refuses_invalid_fault() {
  gpiftc::PlantFaults<double, 1> f;
  f.parameter.index = 4;  // J
  f.parameter.delta = -1.0;
  CHECK_THROWS(gpiftc::FaultyPlant<Pendulum<double>>(Pendulum<double>(), f, 1e-3), gpiftc::ConfigError, "pendulum.J");
}

}  // namespace

int main() {
  test_faulty_plant_composes<Pendulum<double>>(2, Integrator::rk4, "pendulum double, rk4");
  test_faulty_plant_composes<Pendulum<float>>(2, Integrator::semi_implicit_euler, "pendulum float, semi-implicit");
  test_faulty_plant_composes<PlanarArm<double>>(1, Integrator::rk4, "planar arm double, rk4");
  test_faulty_plant_without_faults();
  test_faulty_plant_refuses_invalid_fault();
  return check::finish();
}
