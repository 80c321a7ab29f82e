// cpp/tests/scenarios.hpp: sampled references and the paper's closed-loop scenario, shared by the
// FTC, no-allocation and float/double tests.
#pragma once

#include <gpiftc/gpiftc.hpp>

#include <cmath>
#include <vector>

namespace scenarios {

constexpr double kPi = 3.14159265358979323846;

/// A sampled reference q_d, q̇_d, q̈_d (row-major K×n, double as simulate() wants it).
struct ReferenceArrays {
  int n = 0;
  long long rows = 0;
  std::vector<double> q, dq, ddq;
  gpiftc::ReferenceTable table() const { return gpiftc::ReferenceTable{q.data(), dq.data(), ddq.data(), rows}; }
};

/// Joint i: amplitude[i] · sin(2π f t + phase[i]).
inline ReferenceArrays sinusoid(int n, long long rows, double dt, const double* amplitude, double frequency,
                                const double* phase) {
  ReferenceArrays r;
  r.n = n;
  r.rows = rows;
  r.q.resize(size_t(rows * n));
  r.dq.resize(r.q.size());
  r.ddq.resize(r.q.size());
  const double w = 2 * kPi * frequency;
  for (long long k = 0; k < rows; ++k) {
    const double t = double(k) * dt;
    for (int i = 0; i < n; ++i) {
      const double a = amplitude[i], s = std::sin(w * t + phase[i]), c = std::cos(w * t + phase[i]);
      r.q[size_t(k * n + i)] = a * s;
      r.dq[size_t(k * n + i)] = a * w * c;
      r.ddq[size_t(k * n + i)] = -a * w * w * s;
    }
  }
  return r;
}

/// The paper's pendulum reference: π/2 sin(2π·0.2 t).
inline ReferenceArrays paper_reference(long long rows, double dt) {
  const double a[1] = {kPi / 2}, ph[1] = {0.0};
  return sinusoid(1, rows, dt, a, 0.2, ph);
}

/// A two-joint reference for the arm.
inline ReferenceArrays arm_reference(long long rows, double dt) {
  const double a[2] = {0.6, 0.4}, ph[2] = {0.0, 0.5};
  return sinusoid(2, rows, dt, a, 0.2, ph);
}

/// Reference row k as a Reference<T, N> (N may be Eigen::Dynamic: r.n entries).
template <class T, int N>
gpiftc::Reference<T, N> reference_row(const ReferenceArrays& r, long long k) {
  using V = gpiftc::Vec<T, N>;
  const int n = r.n;
  gpiftc::Reference<T, N> out{gpiftc::zeros<V>(n), gpiftc::zeros<V>(n), gpiftc::zeros<V>(n)};
  for (int i = 0; i < n; ++i) {
    out.q(i) = T(r.q[size_t(k * n + i)]);
    out.dq(i) = T(r.dq[size_t(k * n + i)]);
    out.ddq(i) = T(r.ddq[size_t(k * n + i)]);
  }
  return out;
}

/// An n-joint reference (joint i: amplitude 0.6 − 0.05 i, phase 0.5 i, 0.2 Hz).
inline ReferenceArrays chain_reference(int n, long long rows, double dt) {
  std::vector<double> a(static_cast<size_t>(n)), ph(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    a[size_t(i)] = 0.6 - 0.05 * i;
    ph[size_t(i)] = 0.5 * i;
  }
  return sinusoid(n, rows, dt, a.data(), 0.2, ph.data());
}

/// §4.4: 10 kHz, 20 s, τ_max = 4.48 N m, initial state on the reference, optional actuator step
/// fault of `fault` N m at t_f = 10 s.
template <class T, int N>
gpiftc::Scenario<T, N> paper_scenario(const ReferenceArrays& r, double fault, int fault_joint = 0,
                                      double tau_max = 4.48) {
  using V = gpiftc::Vec<T, N>;
  const int n = r.n;
  gpiftc::Scenario<T, N> sc;
  sc.dt = 1e-4;
  sc.steps = r.rows;
  sc.q0 = sc.dq0 = gpiftc::zeros<V>(n);
  sc.actuator_fault.magnitude = sc.sensor_fault.bias = sc.sensor_fault.drift = gpiftc::zeros<V>(n);
  sc.disturbance.offset = sc.disturbance.amplitude = sc.noise_std = gpiftc::zeros<V>(n);
  for (int i = 0; i < n; ++i) {
    sc.q0(i) = T(r.q[size_t(i)]);
    sc.dq0(i) = T(r.dq[size_t(i)]);
  }
  if (fault != 0.0) {
    sc.actuator_fault.shape = gpiftc::FaultShape::step;
    sc.actuator_fault.magnitude(fault_joint) = T(fault);
    sc.actuator_fault.onset = T(10);
  }
  sc.torque_limit = V::Constant(n, T(tau_max));
  sc.decimation = 1;
  return sc;
}

}  // namespace scenarios
