// The pybind11 module gpiftc._core: conversions and GIL release only. Every block lives in
// cpp/include/gpiftc; the Python layer (python/gpiftc) validates configurations and builds RunSpec.
#include <gpiftc/gpiftc.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace gpiftc;

namespace {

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
  std::vector<double> tau_max;  // actuator saturation (inf: none)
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
};

[[noreturn]] void fail(const std::string& msg) { throw py::value_error(msg); }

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

Discretization discretization(const std::string& s, const char* field) {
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

template <class Model>
struct Built {
  static constexpr int N = Model::dof;
  Model nominal_model, true_plant;
  Scenario<double, N> scenario;
  Saturation<double, N> saturation;
  FtcGains<double, N> ftc_gains;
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

py::array_t<double> to_array(const std::vector<double>& v, int n) {
  const py::ssize_t rows = n > 0 ? py::ssize_t(v.size()) / n : py::ssize_t(v.size());
  py::array_t<double> out(n > 0 ? std::vector<py::ssize_t>{rows, n} : std::vector<py::ssize_t>{rows});
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::dict summary_dict(const Summary& s) {
  static const char* reasons[] = {"none", "error", "torque", "stability"};
  py::dict d;
  d["steps_run"] = s.steps_run;
  d["stopped_early"] = s.stopped_early;
  d["first_violation"] = s.first_violation == StopReason::none ? py::object(py::none()) : py::object(py::str(reasons[int(s.first_violation)]));
  d["first_violation_time"] = s.first_violation_time;
  d["max_tau_commanded"] = s.max_tau_commanded;
  d["max_tau_applied"] = s.max_tau_applied;
  d["max_error_deg"] = s.max_error_deg;
  d["max_nominal_error_deg"] = s.max_nominal_error_deg;
  d["stable"] = s.stable;
  d["diverged_time"] = s.diverged_time;
  d["error_ok"] = s.error_ok;
  d["torque_ok"] = s.torque_ok;
  d["tolerant"] = s.tolerant;
  d["first_alarm_time"] = s.first_alarm_time;
  d["fault_onset"] = s.fault_onset;
  d["alarm_latency"] = s.alarm_latency;
  d["false_alarm"] = s.false_alarm;
  d["non_finite_ticks"] = s.non_finite_ticks;
  return d;
}

template <class Model, class Inner>
py::dict run(const RunSpec& s, const Built<Model>& b, const Inner& inner, const Array& q_d, const Array& qd_d,
             const Array& qdd_d, const py::object& nominal_q, const py::object& nominal_tau) {
  constexpr int N = Model::dof;
  check_table<N>(q_d, s.steps, "q_d");
  check_table<N>(qd_d, s.steps, "qd_d");
  check_table<N>(qdd_d, s.steps, "qdd_d");
  FtcController<Model, Inner> controller(b.nominal_model, inner, b.ftc_gains, b.saturation, s.dt, b.scenario.integrator, s.ftc);
  ReferenceTable ref{q_d.data(), qd_d.data(), qdd_d.data(), s.steps};
  Array nq, ntau;
  NominalTable nominal;
  const bool external = !nominal_q.is_none();
  if (external) {
    nq = Array::ensure(nominal_q);
    ntau = Array::ensure(nominal_tau);
    if (!nq || !ntau) fail("nominal_q and nominal_tau must be float arrays");
    check_table<N>(nq, s.steps, "nominal_q");
    check_table<N>(ntau, s.steps, "nominal_tau");
    nominal = NominalTable{nq.data(), ntau.data(), s.steps};
  }
  Trace trace;
  Summary summary;
  {
    py::gil_scoped_release release;
    summary = simulate(controller, b.true_plant, b.scenario, ref, s.decimation > 0 ? &trace : nullptr,
                       external ? &nominal : nullptr);
  }
  py::dict out;
  out["summary"] = summary_dict(summary);
  if (s.decimation > 0) {
    py::dict tr;
    tr["t"] = to_array(trace.t, 0);
    tr["q"] = to_array(trace.q, N);
    tr["qd"] = to_array(trace.qd, N);
    tr["q_d"] = to_array(trace.q_d, N);
    tr["q_n"] = to_array(trace.q_n, N);
    tr["error"] = to_array(trace.error, N);
    tr["tau_cmd"] = to_array(trace.tau_cmd, N);
    tr["tau_applied"] = to_array(trace.tau_applied, N);
    tr["tau_ftc"] = to_array(trace.tau_ftc, N);
    tr["zhat1"] = to_array(trace.zhat1, N);
    py::array_t<bool> alarm(py::ssize_t(trace.alarm.size()));
    for (size_t i = 0; i < trace.alarm.size(); ++i) alarm.mutable_data()[i] = trace.alarm[i] != 0;
    tr["alarm"] = alarm;
    out["trace"] = tr;
  }
  return out;
}

template <class Model>
py::dict simulate_model(const RunSpec& s, const Array& q_d, const Array& qd_d, const Array& qdd_d,
                        const py::object& nq, const py::object& ntau) {
  Built<Model> b(s);
  if (s.nominal == "pd_plus") return run(s, b, make_pd(s, b.nominal_model), q_d, qd_d, qdd_d, nq, ntau);
  if (s.nominal == "gpi") return run(s, b, make_gpi(s, b.nominal_model), q_d, qd_d, qdd_d, nq, ntau);
  fail("nominal must be 'pd_plus' or 'gpi', got '" + s.nominal + "'");
}

template <class Model, class Inner>
py::tuple nominal_of(const RunSpec& s, const Built<Model>& b, const Inner& inner, const Array& q_d,
                     const Array& qd_d, const Array& qdd_d) {
  constexpr int N = Model::dof;
  check_table<N>(q_d, s.steps, "q_d");
  check_table<N>(qd_d, s.steps, "qd_d");
  check_table<N>(qdd_d, s.steps, "qdd_d");
  ReferenceTable ref{q_d.data(), qd_d.data(), qdd_d.data(), s.steps};
  std::vector<double> q_n, tau_n;
  {
    py::gil_scoped_release release;
    run_nominal(b.nominal_model, inner, b.saturation, b.scenario, ref, q_n, tau_n);
  }
  return py::make_tuple(to_array(q_n, N), to_array(tau_n, N));
}

template <class Model>
py::tuple nominal_model(const RunSpec& s, const Array& q_d, const Array& qd_d, const Array& qdd_d) {
  Built<Model> b(s);
  if (s.nominal == "pd_plus") return nominal_of(s, b, make_pd(s, b.nominal_model), q_d, qd_d, qdd_d);
  if (s.nominal == "gpi") return nominal_of(s, b, make_gpi(s, b.nominal_model), q_d, qd_d, qdd_d);
  fail("nominal must be 'pd_plus' or 'gpi', got '" + s.nominal + "'");
}

template <class F>
auto dispatch_plant(const RunSpec& s, F&& f) {
  if (s.plant == "pendulum") return f(Pendulum<double>());
  if (s.plant == "planar_arm") return f(PlanarArm<double>());
  fail("plant must be 'pendulum' or 'planar_arm', got '" + s.plant + "'");
}

template <class Model>
std::vector<std::string> names_of() {
  std::vector<std::string> v;
  for (int i = 0; i < Model::num_parameters; ++i) v.emplace_back(Model::parameter_name(i));
  return v;
}
template <class Model>
std::vector<double> defaults_of() {
  Model m;
  std::vector<double> v;
  for (int i = 0; i < Model::num_parameters; ++i) v.push_back(m.parameter(i));
  return v;
}

// ---- the step-by-step controller for Python loops ---------------------------------------------
class StepController {
 public:
  virtual ~StepController() = default;
  virtual py::dict step(const Array& q, const Array& qd, const Array& q_d, const Array& qd_d, const Array& qdd_d) = 0;
  virtual py::array_t<double> step_torque(const Array& q, const Array& qd, const Array& q_d, const Array& qd_d,
                                          const Array& qdd_d) = 0;
  virtual double step_scalar(double q, double qd, double q_d, double qd_d, double qdd_d) = 0;
  virtual void reset(const Array& q0, const Array& qd0) = 0;
  virtual int dof() const = 0;
  virtual double time() const = 0;
};

template <class Model, class Inner>
class StepControllerImpl final : public StepController {
  static constexpr int N = Model::dof;
  using V = Vec<double, N>;

 public:
  StepControllerImpl(const Built<Model>& b, const Inner& inner, const RunSpec& s)
      : c_(b.nominal_model, inner, b.ftc_gains, b.saturation, s.dt, b.scenario.integrator, s.ftc) {
    c_.reset(b.scenario.q0, b.scenario.qd0);
  }
  py::dict step(const Array& q, const Array& qd, const Array& q_d, const Array& qd_d, const Array& qdd_d) override {
    const auto& o = advance(q, qd, q_d, qd_d, qdd_d);
    py::dict d;
    d["tau"] = vec_out(o.tau_applied);
    d["tau_commanded"] = vec_out(o.tau_commanded);
    d["tau_ftc"] = vec_out(o.tau_ftc);
    d["q_nominal"] = vec_out(o.q_nominal);
    d["zhat1"] = vec_out(o.zhat1);
    d["alarm"] = o.alarm;
    d["status"] = o.status;
    return d;
  }
  py::array_t<double> step_torque(const Array& q, const Array& qd, const Array& q_d, const Array& qd_d,
                                  const Array& qdd_d) override {
    return vec_out(advance(q, qd, q_d, qd_d, qdd_d).tau_applied);
  }
  double step_scalar(double q, double qd, double q_d, double qd_d, double qdd_d) override {
    if (N != 1) fail("step_scalar is for one-degree-of-freedom plants");
    Reference<double, N> r;
    r.q.setConstant(q_d);
    r.qd.setConstant(qd_d);
    r.qdd.setConstant(qdd_d);
    return c_.step(V::Constant(q), V::Constant(qd), r).tau_applied(0);
  }
  void reset(const Array& q0, const Array& qd0) override { c_.reset(in(q0, "q0"), in(qd0, "qd0")); }
  int dof() const override { return N; }
  double time() const override { return c_.time(); }

 private:
  static V in(const Array& a, const char* name) {
    if (a.size() != N) fail(std::string(name) + " must have " + std::to_string(N) + " entries, got " + std::to_string(a.size()));
    V v;
    for (int i = 0; i < N; ++i) v(i) = a.data()[i];
    return v;
  }
  static py::array_t<double> vec_out(const V& v) {
    py::array_t<double> a(N);
    for (int i = 0; i < N; ++i) a.mutable_data()[i] = v(i);
    return a;
  }
  const ControlOutput<double, N>& advance(const Array& q, const Array& qd, const Array& q_d, const Array& qd_d,
                                          const Array& qdd_d) {
    Reference<double, N> r{in(q_d, "q_d"), in(qd_d, "qd_d"), in(qdd_d, "qdd_d")};
    return c_.step(in(q, "q"), in(qd, "qd"), r);
  }
  FtcController<Model, Inner> c_;
};

std::unique_ptr<StepController> make_step_controller(const RunSpec& s) {
  return dispatch_plant(s, [&](auto tag) -> std::unique_ptr<StepController> {
    using Model = decltype(tag);
    Built<Model> b(s);
    if (s.nominal == "pd_plus")
      return std::make_unique<StepControllerImpl<Model, PdPlus<Model>>>(b, make_pd(s, b.nominal_model), s);
    if (s.nominal == "gpi")
      return std::make_unique<StepControllerImpl<Model, GpiController<Model>>>(b, make_gpi(s, b.nominal_model), s);
    fail("nominal must be 'pd_plus' or 'gpi', got '" + s.nominal + "'");
  });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "gpiftc C++ kernel (cascade GPI fault-tolerant control)";
  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);

  py::class_<RunSpec> spec(m, "RunSpec");
  spec.def(py::init<>());
#define FIELD(name) spec.def_readwrite(#name, &RunSpec::name)
  FIELD(plant); FIELD(plant_parameters); FIELD(true_plant_parameters); FIELD(integrator); FIELD(dt); FIELD(steps);
  FIELD(q0); FIELD(qd0); FIELD(nominal); FIELD(kp); FIELD(kv); FIELD(gpi_zeta); FIELD(gpi_omega_n);
  FIELD(gpi_lambdas); FIELD(gpi_discretization); FIELD(gpi_observer_input); FIELD(ftc); FIELD(ftc_zeta);
  FIELD(ftc_omega_n); FIELD(ftc_lambdas); FIELD(ftc_discretization); FIELD(injection); FIELD(ftc_observer_input);
  FIELD(threshold); FIELD(tau_max); FIELD(actuator_shape); FIELD(actuator_magnitude); FIELD(actuator_onset);
  FIELD(actuator_frequency); FIELD(sensor_bias); FIELD(sensor_drift); FIELD(sensor_onset); FIELD(parameter_name);
  FIELD(parameter_delta); FIELD(parameter_onset); FIELD(disturbance_offset); FIELD(disturbance_amplitude);
  FIELD(disturbance_frequency); FIELD(disturbance_phase); FIELD(noise_std); FIELD(seed); FIELD(error_limit_deg);
  FIELD(torque_limit); FIELD(divergence_bound); FIELD(stop_on_violation); FIELD(decimation);
#undef FIELD

  m.def("simulate",
        [](const RunSpec& s, const Array& q_d, const Array& qd_d, const Array& qdd_d, const py::object& nq,
           const py::object& ntau) {
          return dispatch_plant(s, [&](auto tag) { return simulate_model<decltype(tag)>(s, q_d, qd_d, qdd_d, nq, ntau); });
        },
        py::arg("spec"), py::arg("q_d"), py::arg("qd_d"), py::arg("qdd_d"), py::arg("nominal_q") = py::none(),
        py::arg("nominal_tau") = py::none(), "Run one closed-loop scenario; returns {'summary', 'trace'}.");
  m.def("nominal_trajectory",
        [](const RunSpec& s, const Array& q_d, const Array& qd_d, const Array& qdd_d) {
          return dispatch_plant(s, [&](auto tag) { return nominal_model<decltype(tag)>(s, q_d, qd_d, qdd_d); });
        },
        py::arg("spec"), py::arg("q_d"), py::arg("qd_d"), py::arg("qdd_d"),
        "Run the nominal closed loop alone; returns (q_n, tau_n), each (steps, n).");
  m.def("integrate_plant",
        [](const std::string& plant, const std::vector<double>& params, const std::string& integrator, double dt,
           const std::vector<double>& q0, const std::vector<double>& qd0, const Array& tau) {
          RunSpec s;
          s.plant = plant;
          return dispatch_plant(s, [&](auto tag) {
            using Model = decltype(tag);
            constexpr int N = Model::dof;
            const Model model = make_model<Model>(params, "plant_parameters");
            if (!(dt > 0) || !is_finite(dt)) fail("dt must be positive and finite, got " + std::to_string(dt));
            const Integrator method = integrator == "rk4" ? Integrator::rk4
                                      : integrator == "semi_implicit_euler"
                                          ? Integrator::semi_implicit_euler
                                          : (fail("integrator must be 'rk4' or 'semi_implicit_euler', got '" + integrator + "'"), Integrator::rk4);
            if (tau.ndim() != 2 || tau.shape(1) != N) fail("tau must be an array of shape (steps, " + std::to_string(N) + ")");
            const long long steps = tau.shape(0);
            MechanicalState<double, N> x;
            x.q = vec<N>(q0, "q0", 0.0);
            x.qd = vec<N>(qd0, "qd0", 0.0);
            std::vector<double> q(size_t((steps + 1) * N)), qd(size_t((steps + 1) * N));
            for (long long k = 0;; ++k) {
              for (int i = 0; i < N; ++i) {
                q[size_t(k * N + i)] = x.q(i);
                qd[size_t(k * N + i)] = x.qd(i);
              }
              if (k == steps) break;
              integrate_step(method, model, x, detail::row<double, N>(tau.data(), k), dt);
            }
            return py::make_tuple(to_array(q, N), to_array(qd, N));
          });
        },
        py::arg("plant"), py::arg("parameters"), py::arg("integrator"), py::arg("dt"), py::arg("q0"), py::arg("qd0"),
        py::arg("tau"), "Integrate the bare plant with torque tau[k] held over step k; returns (q, qd), steps+1 rows.");
  m.def("parameter_names", [](const std::string& plant) {
    if (plant == "pendulum") return names_of<Pendulum<double>>();
    if (plant == "planar_arm") return names_of<PlanarArm<double>>();
    fail("plant must be 'pendulum' or 'planar_arm', got '" + plant + "'");
  });
  m.def("parameter_defaults", [](const std::string& plant) {
    if (plant == "pendulum") return defaults_of<Pendulum<double>>();
    if (plant == "planar_arm") return defaults_of<PlanarArm<double>>();
    fail("plant must be 'pendulum' or 'planar_arm', got '" + plant + "'");
  });
  m.def("dof", [](const std::string& plant) {
    if (plant == "pendulum") return 1;
    if (plant == "planar_arm") return 2;
    fail("plant must be 'pendulum' or 'planar_arm', got '" + plant + "'");
  });
  m.def("is_hurwitz", [](const std::vector<double>& c) { return is_hurwitz(c.data(), int(c.size())); },
        "Routh test of s^m + c[0] s^(m-1) + ... + c[m-1].");
  m.def("paper_observer_coefficients", [](double zeta_o, double omega_o, double p_o) {
    std::vector<double> c(5);
    paper_observer_coefficients(zeta_o, omega_o, p_o, c.data());
    return c;
  });
  m.def("polynomial_from_roots", [](const std::vector<std::complex<double>>& roots) {
    std::vector<double> c(roots.size());
    if (roots.empty() || roots.size() > 16) fail("roots: give 1 to 16 roots");
    if (!polynomial_from_roots(roots.data(), int(roots.size()), c.data()))
      fail("roots: complex roots must come in conjugate pairs");
    return c;
  });
  m.def("observer_matrices",
        [](const std::vector<double>& coeffs, double dt, const std::string& method) {
          ObserverGains<1> g;
          const int mm = int(coeffs.size());
          g.order = mm - 2;
          if (g.order < 1 || g.order > 6) fail("lambdas: observer order p must be in 1..6, got " + std::to_string(g.order));
          for (int j = 0; j < mm; ++j) g.coeffs(j, 0) = coeffs[size_t(j)];
          GpiObserver<double, 1> obs(g, dt, discretization(method, "discretization"));
          Eigen::MatrixXd phi = obs.phi(0).topLeftCorner(mm, mm);
          Eigen::MatrixXd a = obs.error_matrix(0).topLeftCorner(mm, mm);
          py::dict d;
          d["phi"] = py::array_t<double>({mm, mm}, Eigen::MatrixXd(phi.transpose()).data());
          d["error_matrix"] = py::array_t<double>({mm, mm}, Eigen::MatrixXd(a.transpose()).data());
          d["gamma_u"] = py::array_t<double>(mm, obs.gamma_u(0).data());
          d["gamma_y"] = py::array_t<double>(mm, obs.gamma_y(0).data());
          d["spectral_radius"] = obs.spectral_radius();
          return d;
        },
        py::arg("lambdas"), py::arg("dt"), py::arg("discretization") = "zoh",
        "Discrete observer matrices of one channel: phi, gamma_u, gamma_y, error_matrix, spectral_radius.");

  py::class_<StepController>(m, "StepController")
      .def(py::init(&make_step_controller), py::arg("spec"))
      .def("step", &StepController::step, py::arg("q"), py::arg("qd"), py::arg("q_d"), py::arg("qd_d"), py::arg("qdd_d"))
      .def("step_torque", &StepController::step_torque, py::arg("q"), py::arg("qd"), py::arg("q_d"), py::arg("qd_d"),
           py::arg("qdd_d"))
      .def("step_scalar", &StepController::step_scalar, py::arg("q"), py::arg("qd"), py::arg("q_d"), py::arg("qd_d"),
           py::arg("qdd_d"))
      .def("reset", &StepController::reset, py::arg("q0"), py::arg("qd0"))
      .def_property_readonly("dof", &StepController::dof)
      .def_property_readonly("time", &StepController::time);
}
