// examples/consumer/main.cpp: links gpiftc::gpiftc from an installed tree (find_package(gpiftc)) and
// runs the paper's FTC(PD+) scenario with the actuator fault f1 = 3.4 N m at t_f = 10 s.
#include <gpiftc/gpiftc.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  using Model = gpiftc::Pendulum<double>;
  constexpr double pi = 3.14159265358979323846;
  const double dt = 1e-4;
  const long long steps = 200000;  // 20 s at 10 kHz

  // Reference π/2 sin(2π 0.2 t), sampled.
  std::vector<double> q(steps), dq(steps), ddq(steps);
  const double w = 2 * pi * 0.2;
  for (long long k = 0; k < steps; ++k) {
    const double t = double(k) * dt;
    q[k] = pi / 2 * std::sin(w * t);
    dq[k] = pi / 2 * w * std::cos(w * t);
    ddq[k] = -pi / 2 * w * w * std::sin(w * t);
  }
  const gpiftc::ReferenceTable ref{q.data(), dq.data(), ddq.data(), steps};

  const Model plant;
  const Model nominal = plant.with_parameter(gpiftc::parameter_index<Model>("B"), 0.0)
                            .with_parameter(gpiftc::parameter_index<Model>("Fc"), 0.0);
  const gpiftc::PdPlus<Model> pd(nominal, gpiftc::PdPlusGains<double, 1>());
  const gpiftc::Saturation<double, 1> sat(gpiftc::Vec<double, 1>::Constant(4.48));
  gpiftc::FtcController<Model, gpiftc::PdPlus<Model>> ftc(nominal, pd, gpiftc::FtcGains<double, 1>(), sat, dt);

  gpiftc::Scenario<double, 1> sc;
  sc.dt = dt;
  sc.steps = steps;
  sc.q0(0) = q[0];
  sc.dq0(0) = dq[0];
  sc.actuator_fault.shape = gpiftc::FaultShape::step;
  sc.actuator_fault.magnitude(0) = 3.4;
  sc.actuator_fault.onset = 10.0;
  sc.disturbance.amplitude(0) = 0.02;
  const gpiftc::Summary s = gpiftc::simulate(ftc, plant, sc, ref);
  std::printf("FTC(PD+), f1 = 3.4 N m at 10 s: max|e| = %.4f deg, max|tau| = %.3f N m, alarm at %.4f s, %s\n",
              s.max_error_deg, s.max_tau_commanded, s.first_alarm_time, s.tolerant ? "tolerant" : "NOT tolerant");
  return s.tolerant && s.bounded ? 0 : 1;
}
