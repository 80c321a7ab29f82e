// bindings/spec.hpp: the plain-value run specification shared by the binding sources, and the
// helpers that turn it into the kernel's typed blocks (conversions only, no control logic).
#pragma once

#include <gpiftc/gpiftc.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdio>
#include <string>
#include <vector>

namespace gpiftc_py {

namespace py = pybind11;
using namespace gpiftc;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Everything one run needs, in plain values (filled by gpiftc.config).
struct RunSpec {
  std::string plant = "pendulum";
  std::vector<double> plant_parameters;       // nominal α₀ (order of parameter_names)
  std::vector<double> true_plant_parameters;  // the simulated plant; empty: same as nominal
  std::string integrator = "rk4";
  double dt = 1e-4;
  long long steps = 200000;
  std::vector<double> q0, qd0;
  // nominal (inner) controller
  std::string nominal = "pd_plus";
  std::vector<double> kp, kv;
  std::vector<double> gpi_zeta, gpi_omega_n;
  std::vector<std::vector<double>> gpi_lambdas;  // per channel, λ_{p+1} … λ₀
  std::string gpi_discretization = "zoh", gpi_observer_input = "commanded";
  // outer FTC loop
  bool ftc = true;
  std::vector<double> ftc_zeta, ftc_omega_n;
  std::vector<std::vector<double>> ftc_lambdas;
  std::string ftc_discretization = "zoh", injection = "reference", ftc_observer_input = "ftc_output";
  std::vector<double> threshold;
  int ftc_prefilter_order = 0;
  double ftc_prefilter_cutoff = 100.0, ftc_prefilter_damping = 0.7071067811865476;
  std::vector<double> tau_max;  // actuator saturation (inf: none)
  // measurement plausibility bounds (empty: the kernel's defaults, Plausibility in ftc.hpp)
  std::vector<double> plausibility_max_error, plausibility_max_velocity;
  // faults and disturbance
  std::string actuator_shape = "none";
  std::vector<double> actuator_magnitude;
  double actuator_onset = 10.0, actuator_frequency = 1.0;
  std::vector<double> sensor_bias, sensor_drift;
  double sensor_onset = 10.0;
  std::string parameter_name;  // empty: none
  double parameter_delta = 0.0, parameter_onset = 10.0;
  std::vector<double> disturbance_offset, disturbance_amplitude;
  double disturbance_frequency = 1.0, disturbance_phase = 0.0;
  std::vector<double> noise_std;
  unsigned long long seed = 0;
  // Definition 1
  double error_limit_deg = 2.0;
  std::vector<double> torque_limit;
  double divergence_bound = 1e4;
  bool stop_on_violation = false;
  long long decimation = 1;
  // memory budget of a recorded trace: a run whose trace would exceed it is refused up front
  double max_trace_bytes = 2.0 * 1024 * 1024 * 1024;  // 2 GiB
};

[[noreturn]] inline void fail(const std::string& msg) { throw py::value_error(msg); }

template <int N>
Vec<double, N> vec(const std::vector<double>& v, const char* field, double fill) {
  Vec<double, N> out = Vec<double, N>::Constant(fill);
  if (v.empty()) return out;
  if (v.size() == 1) return Vec<double, N>::Constant(v[0]);
  if (int(v.size()) != N)
    fail(std::string(field) + " must have 1 or " + std::to_string(N) + " entries, got " + std::to_string(v.size()));
  for (int i = 0; i < N; ++i) out(i) = v[size_t(i)];
  return out;
}

template <int N>
ObserverGains<N> observer_gains(const std::vector<std::vector<double>>& lambdas, const char* field) {
  ObserverGains<N> g;
  if (lambdas.empty()) return g;  // the paper's design
  if (lambdas.size() != 1 && int(lambdas.size()) != N)
    fail(std::string(field) + " must give 1 or " + std::to_string(N) + " channels, got " + std::to_string(lambdas.size()));
  const int m = int(lambdas[0].size());
  g.order = m - 2;
  if (g.order < 1 || g.order > 6) fail(std::string(field) + ": observer order p must be in 1..6, got " + std::to_string(g.order));
  for (int i = 0; i < N; ++i) {
    const auto& c = lambdas[lambdas.size() == 1 ? 0 : size_t(i)];
    if (int(c.size()) != m) fail(std::string(field) + ": every channel needs the same number of coefficients");
    for (int j = 0; j < m; ++j) g.coeffs(j, i) = c[size_t(j)];
  }
  return g;
}

inline Discretization discretization(const std::string& s, const char* field) {
  if (s == "zoh") return Discretization::zoh;
  if (s == "euler") return Discretization::euler;
  fail(std::string(field) + " must be 'zoh' or 'euler', got '" + s + "'");
}

template <class Model>
Model make_model(const std::vector<double>& values, const char* field) {
  typename Model::Parameters p;
  if (!values.empty()) {
    if (int(values.size()) != Model::num_parameters)
      fail(std::string(field) + " must have " + std::to_string(Model::num_parameters) + " values");
    for (int i = 0; i < Model::num_parameters; ++i) *Model::parameter_field(p, i) = values[size_t(i)];
  }
  return Model(p);  // throws ConfigError (→ ValueError) naming the field and value
}

inline std::string format_bytes(double b) {
  char buf[32];
  if (b >= 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.3g GiB", b / (1024.0 * 1024 * 1024));
  else if (b >= 1024.0 * 1024) std::snprintf(buf, sizeof buf, "%.3g MiB", b / (1024.0 * 1024));
  else std::snprintf(buf, sizeof buf, "%.0f bytes", b);
  return buf;
}

/// Refuses, before anything is allocated, a run whose recorded trace would exceed the budget.
inline void check_trace_budget(const RunSpec& s, int dof, double bytes = -1.0,
                               const std::string& subject = "the recorded trace") {
  if (bytes < 0) bytes = Trace::bytes_for(s.steps, s.decimation, dof);
  if (!(s.max_trace_bytes >= 0)) fail("max_trace_bytes must be >= 0, got " + std::to_string(s.max_trace_bytes));
  if (bytes <= s.max_trace_bytes) return;
  char what[200];
  std::snprintf(what, sizeof what, "decimation=%lld, duration=%g s at dt=%g s (%lld steps), %d joint%s", s.decimation,
                double(s.steps) * s.dt, s.dt, s.steps, dof, dof == 1 ? "" : "s");
  fail(subject + " would take " + format_bytes(bytes) + " (" + what + "), over the budget of " +
       format_bytes(s.max_trace_bytes) +
       " (max_trace_bytes): raise decimation, shorten duration, record no trace, or raise max_trace_bytes");
}

template <class Model>
struct Built {
  static constexpr int N = Model::dof;
  Model nominal_model, true_plant;
  Scenario<double, N> scenario;
  Saturation<double, N> saturation;
  FtcGains<double, N> ftc_gains;
  Plausibility<double, N> plausibility;
  Built(const RunSpec& s)
      : nominal_model(make_model<Model>(s.plant_parameters, "plant_parameters")),
        true_plant(make_model<Model>(s.true_plant_parameters.empty() ? s.plant_parameters : s.true_plant_parameters,
                                     "true_plant_parameters")),
        saturation(vec<N>(s.tau_max, "tau_max", infinity<double>())) {
    auto& sc = scenario;
    if (!(s.dt > 0) || !is_finite(s.dt)) fail("dt must be positive and finite, got " + std::to_string(s.dt));
    if (s.steps < 1) fail("steps must be >= 1, got " + std::to_string(s.steps));
    sc.dt = s.dt;
    sc.steps = s.steps;
    if (s.integrator == "rk4") sc.integrator = Integrator::rk4;
    else if (s.integrator == "semi_implicit_euler") sc.integrator = Integrator::semi_implicit_euler;
    else fail("integrator must be 'rk4' or 'semi_implicit_euler', got '" + s.integrator + "'");
    sc.q0 = vec<N>(s.q0, "q0", 0.0);
    sc.qd0 = vec<N>(s.qd0, "qd0", 0.0);
    const std::string& shape = s.actuator_shape;
    sc.actuator_fault.shape = shape == "none" ? FaultShape::none
                              : shape == "step" ? FaultShape::step
                              : shape == "ramp" ? FaultShape::ramp
                              : shape == "sinusoid" ? FaultShape::sinusoid
                                                    : (fail("actuator_fault.shape must be none/step/ramp/sinusoid, got '" + shape + "'"), FaultShape::none);
    sc.actuator_fault.magnitude = vec<N>(s.actuator_magnitude, "actuator_fault.magnitude", 0.0);
    sc.actuator_fault.onset = s.actuator_onset;
    sc.actuator_fault.frequency = s.actuator_frequency;
    sc.sensor_fault.bias = vec<N>(s.sensor_bias, "sensor_fault.bias", 0.0);
    sc.sensor_fault.drift = vec<N>(s.sensor_drift, "sensor_fault.drift", 0.0);
    sc.sensor_fault.onset = s.sensor_onset;
    if (!s.parameter_name.empty()) {
      const int idx = parameter_index<Model>(s.parameter_name.c_str());
      if (idx < 0) fail("parameter_fault.name: the " + s.plant + " has no parameter '" + s.parameter_name + "'");
      sc.parameter_fault.index = idx;
      sc.parameter_fault.delta = s.parameter_delta;
      sc.parameter_fault.onset = s.parameter_onset;
      (void)true_plant.with_parameter(idx, true_plant.parameter(idx) + s.parameter_delta);  // validates α₀ + Δα
    }
    sc.disturbance.offset = vec<N>(s.disturbance_offset, "disturbance.offset", 0.0);
    sc.disturbance.amplitude = vec<N>(s.disturbance_amplitude, "disturbance.amplitude", 0.0);
    sc.disturbance.frequency = s.disturbance_frequency;
    sc.disturbance.phase = s.disturbance_phase;
    sc.noise_std = vec<N>(s.noise_std, "noise_std", 0.0);
    sc.seed = s.seed;
    sc.error_limit_deg = s.error_limit_deg;
    sc.torque_limit = vec<N>(s.torque_limit, "torque_limit", infinity<double>());
    sc.divergence_bound = s.divergence_bound;
    sc.stop_on_violation = s.stop_on_violation;
    sc.decimation = s.decimation;
    plausibility.max_error = vec<N>(s.plausibility_max_error, "plausibility.max_error", plausibility.max_error(0));
    plausibility.max_velocity =
        vec<N>(s.plausibility_max_velocity, "plausibility.max_velocity", plausibility.max_velocity(0));
    auto& f = ftc_gains;
    f.zeta = vec<N>(s.ftc_zeta, "ftc.zeta", 10.0);
    f.omega_n = vec<N>(s.ftc_omega_n, "ftc.omega_n", 60.0);
    f.observer = observer_gains<N>(s.ftc_lambdas, "ftc.lambdas");
    f.discretization = discretization(s.ftc_discretization, "ftc.discretization");
    if (s.injection == "reference") f.injection = Injection::reference;
    else if (s.injection == "torque") f.injection = Injection::torque;
    else fail("ftc.injection must be 'reference' or 'torque', got '" + s.injection + "'");
    if (s.ftc_observer_input == "ftc_output") f.observer_input = FtcObserverInput::ftc_output;
    else if (s.ftc_observer_input == "applied_torque") f.observer_input = FtcObserverInput::applied_torque;
    else fail("ftc.observer_input must be 'ftc_output' or 'applied_torque', got '" + s.ftc_observer_input + "'");
    f.threshold = vec<N>(s.threshold, "ftc.threshold", 1.0);
    f.prefilter.order = s.ftc_prefilter_order;
    f.prefilter.cutoff = s.ftc_prefilter_cutoff;
    f.prefilter.damping = s.ftc_prefilter_damping;
  }
};

template <class Model>
PdPlus<Model> make_pd(const RunSpec& s, const Model& model) {
  constexpr int N = Model::dof;
  PdPlusGains<double, N> g;
  g.kp = vec<N>(s.kp, "nominal.kp", 100.0);
  g.kv = vec<N>(s.kv, "nominal.kv", 50.0);
  return PdPlus<Model>(model, g);
}
template <class Model>
GpiController<Model> make_gpi(const RunSpec& s, const Model& model) {
  constexpr int N = Model::dof;
  GpiControllerGains<double, N> g;
  g.zeta = vec<N>(s.gpi_zeta, "nominal.zeta", 10.0);
  g.omega_n = vec<N>(s.gpi_omega_n, "nominal.omega_n", 60.0);
  g.observer = observer_gains<N>(s.gpi_lambdas, "nominal.lambdas");
  g.discretization = discretization(s.gpi_discretization, "nominal.discretization");
  if (s.gpi_observer_input == "commanded") g.observer_input = ObserverInput::commanded;
  else if (s.gpi_observer_input == "applied") g.observer_input = ObserverInput::applied;
  else fail("nominal.observer_input must be 'commanded' or 'applied', got '" + s.gpi_observer_input + "'");
  return GpiController<Model>(model, g, s.dt);
}

template <int N>
void check_table(const Array& a, long long steps, const char* name) {
  if (a.ndim() != 2 || a.shape(0) < steps || a.shape(1) != N)
    fail(std::string(name) + " must be an array of shape (steps, " + std::to_string(N) + "), got " +
         (a.ndim() == 2 ? "(" + std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) + ")"
                        : std::to_string(a.ndim()) + " dimensions"));
}

inline py::array_t<double> to_array(const std::vector<double>& v, int n) {
  const py::ssize_t rows = n > 0 ? py::ssize_t(v.size()) / n : py::ssize_t(v.size());
  py::array_t<double> out(n > 0 ? std::vector<py::ssize_t>{rows, n} : std::vector<py::ssize_t>{rows});
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

inline py::dict summary_dict(const Summary& s) {
  static const char* reasons[] = {"none", "error", "torque", "divergence"};
  py::dict d;
  d["steps_run"] = s.steps_run;
  d["stopped_early"] = s.stopped_early;
  d["first_violation"] = s.first_violation == StopReason::none ? py::object(py::none()) : py::object(py::str(reasons[int(s.first_violation)]));
  d["first_violation_time"] = s.first_violation_time;
  d["max_tau_commanded"] = s.max_tau_commanded;
  d["max_tau_applied"] = s.max_tau_applied;
  d["max_error_deg"] = s.max_error_deg;
  d["max_nominal_error_deg"] = s.max_nominal_error_deg;
  d["bounded"] = s.bounded;
  d["diverged_time"] = s.diverged_time;
  d["error_ok"] = s.error_ok;
  d["torque_ok"] = s.torque_ok;
  d["tolerant"] = s.tolerant;
  d["first_alarm_time"] = s.first_alarm_time;
  d["fault_onset"] = s.fault_onset;
  d["alarm_latency"] = s.alarm_latency;
  d["false_alarm"] = s.false_alarm;
  d["non_finite_ticks"] = s.non_finite_ticks;
  d["implausible_ticks"] = s.implausible_ticks;
  return d;
}

template <class F>
auto dispatch_plant(const RunSpec& s, F&& f) {
  if (s.plant == "pendulum") return f(Pendulum<double>());
  if (s.plant == "planar_arm") return f(PlanarArm<double>());
  fail("plant must be 'pendulum' or 'planar_arm', got '" + s.plant + "'");
}

/// A recorded Trace as a dict of numpy arrays.
inline py::dict trace_dict(const Trace& trace) {
  const int n = trace.n;
  py::dict tr;
  tr["t"] = to_array(trace.t, 0);
  tr["q"] = to_array(trace.q, n);
  tr["qd"] = to_array(trace.qd, n);
  tr["q_d"] = to_array(trace.q_d, n);
  tr["q_n"] = to_array(trace.q_n, n);
  tr["error"] = to_array(trace.error, n);
  tr["tau_cmd"] = to_array(trace.tau_cmd, n);
  tr["tau_applied"] = to_array(trace.tau_applied, n);
  tr["tau_plant"] = to_array(trace.tau_plant, n);
  tr["tau_ftc"] = to_array(trace.tau_ftc, n);
  tr["zhat1"] = to_array(trace.zhat1, n);
  py::array_t<bool> alarm(py::ssize_t(trace.alarm.size()));
  for (size_t i = 0; i < trace.alarm.size(); ++i) alarm.mutable_data()[i] = trace.alarm[i] != 0;
  tr["alarm"] = alarm;
  return tr;
}

}  // namespace gpiftc_py
