// The pybind11 module gpiftc._core: conversions and GIL release only. Every block lives in
// cpp/include/gpiftc; the Python layer (python/gpiftc) validates configurations and builds RunSpec.
#include "spec.hpp"

#include <gpiftc/c_api.h>  // GPIFTC_C_MAX_ORDER

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace gpiftc;

namespace {
using namespace gpiftc_py;
template <class Model, class Inner>
py::dict run(const RunSpec& s, const Built<Model>& b, const Inner& inner, const Array& q_d, const Array& qd_d,
             const Array& qdd_d, const py::object& nominal_q, const py::object& nominal_tau) {
  constexpr int N = Model::dof;
  check_table<N>(q_d, s.steps, "q_d");
  check_table<N>(qd_d, s.steps, "qd_d");
  check_table<N>(qdd_d, s.steps, "qdd_d");
  if (s.decimation > 0) check_trace_budget(s, N);
  FtcController<Model, Inner> controller(b.nominal_model, inner, b.ftc_gains, b.saturation, s.dt, b.scenario.integrator,
                                         s.ftc, b.plausibility);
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
    out["trace"] = trace_dict(trace);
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
  virtual void set_engaged(bool on, double ramp_time) = 0;
  virtual double blend() const = 0;
  virtual int dof() const = 0;
  virtual double time() const = 0;
};

template <class Model, class Inner>
class StepControllerImpl final : public StepController {
  static constexpr int N = Model::dof;
  using V = Vec<double, N>;

 public:
  StepControllerImpl(const Built<Model>& b, const Inner& inner, const RunSpec& s)
      : c_(b.nominal_model, inner, b.ftc_gains, b.saturation, s.dt, b.scenario.integrator, s.ftc, b.plausibility) {
    if (!c_.reset(b.scenario.q0, b.scenario.qd0)) fail(c_.reset_status().message);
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
  /// A refused reset (non-finite q0/qd0) raises; the controller then holds zero torque
  /// (step_invalid_controller) until a reset with finite values.
  void reset(const Array& q0, const Array& qd0) override {
    if (!c_.reset(in(q0, "q0"), in(qd0, "qd0"))) fail(c_.reset_status().message);
  }
  void set_engaged(bool on, double ramp_time) override {
    if (!(ramp_time >= 0.0) || !is_finite(ramp_time))
      fail("ramp_time must be >= 0 and finite, got " + std::to_string(ramp_time));
    c_.set_engaged(on, ramp_time);
  }
  double blend() const override { return c_.blend(); }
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

void bind_batch(py::module_&);  // bindings/batch.cpp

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
  FIELD(threshold); FIELD(ftc_prefilter_order); FIELD(ftc_prefilter_cutoff); FIELD(ftc_prefilter_damping); FIELD(tau_max); FIELD(actuator_shape); FIELD(actuator_magnitude); FIELD(actuator_onset);
  FIELD(actuator_frequency); FIELD(sensor_bias); FIELD(sensor_drift); FIELD(sensor_onset); FIELD(parameter_name);
  FIELD(parameter_delta); FIELD(parameter_onset); FIELD(disturbance_offset); FIELD(disturbance_amplitude);
  FIELD(disturbance_frequency); FIELD(disturbance_phase); FIELD(noise_std); FIELD(seed); FIELD(error_limit_deg);
  FIELD(torque_limit); FIELD(divergence_bound); FIELD(stop_on_violation); FIELD(decimation);
  FIELD(plausibility_max_error); FIELD(plausibility_max_velocity); FIELD(max_trace_bytes);
#undef FIELD

  py::dict step_status;  // StepStatus bits by name (core.hpp)
  step_status["non_finite_input"] = unsigned(step_non_finite_input);
  step_status["diverged"] = unsigned(step_diverged);
  step_status["saturated"] = unsigned(step_saturated);
  step_status["invalid_controller"] = unsigned(step_invalid_controller);
  step_status["non_finite_state"] = unsigned(step_non_finite_state);
  step_status["implausible_measurement"] = unsigned(step_implausible_measurement);
  m.attr("STEP_STATUS") = step_status;
  {
    const Plausibility<double, 1> p;
    py::dict d;
    d["max_error"] = p.max_error(0);
    d["max_velocity"] = p.max_velocity(0);
    m.attr("PLAUSIBILITY_DEFAULTS") = d;
  }

  m.def("simulate",
        [](const RunSpec& s, const Array& q_d, const Array& qd_d, const Array& qdd_d, const py::object& nq,
           const py::object& ntau) {
          return dispatch_plant(s, [&](auto tag) { return simulate_model<decltype(tag)>(s, q_d, qd_d, qdd_d, nq, ntau); });
        },
        py::arg("spec"), py::arg("q_d"), py::arg("qd_d"), py::arg("qdd_d"), py::arg("nominal_q") = py::none(),
        py::arg("nominal_tau") = py::none(), "Run one closed-loop scenario; returns {'summary', 'trace'}.");
  m.def("check_trace_budget",
        [](const RunSpec& s) {
          if (s.decimation > 0) check_trace_budget(s, dispatch_plant(s, [](auto tag) { return int(decltype(tag)::dof); }));
        },
        py::arg("spec"), "ValueError if the run's recorded trace would exceed spec.max_trace_bytes.");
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
  m.def("prefilter_response",
        [](int order, double cutoff, double damping, double dt, const std::vector<double>& u) {
          PrefilterDesign d;
          d.order = order;
          d.cutoff = cutoff;
          d.damping = damping;
          Prefilter<double, 1> f(d, dt);  // ConfigError → ValueError naming the field
          std::vector<double> y(u.size());
          for (size_t k = 0; k < u.size(); ++k) y[k] = f.apply(Vec<double, 1>::Constant(u[k]))(0);
          return y;
        },
        py::arg("order"), py::arg("cutoff"), py::arg("damping"), py::arg("dt"), py::arg("u"),
        "Output of the FTC prefilter for the input sequence u (starting at rest at 0).");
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
  m.def("check_plant",
        [](const std::string& plant, const std::vector<double>& values) {
          RunSpec s;
          s.plant = plant;
          dispatch_plant(s, [&](auto tag) {
            (void)make_model<decltype(tag)>(values, "plant_parameters");
            return 0;
          });
        },
        py::arg("plant"), py::arg("parameters"),
        "Build the C++ model (field checks and the derived H(q), gravity gains); ValueError if refused.");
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

  m.def("firmware_matrices",
        [](const std::vector<double>& coeffs, double dt, const std::string& method, int prefilter_order,
           double prefilter_cutoff, double prefilter_damping) {
          // The discretization of the C API's controller (observer padded to GPIFTC_C_MAX_ORDER),
          // computed here exactly as it would be on the target: one observer channel, the prefilter.
          constexpr int kOrder = GPIFTC_C_MAX_ORDER, kStates = kOrder + 2;
          ObserverGains<1, kOrder> g;
          g.order = int(coeffs.size()) - 2;
          if (g.order < 1 || g.order > kOrder)
            fail("lambdas: the firmware observer order p must be in 1.." + std::to_string(kOrder) + ", got " +
                 std::to_string(g.order));
          for (int j = 0; j < g.order + 2; ++j) g.coeffs(j, 0) = coeffs[size_t(j)];
          const GpiObserver<double, 1, kOrder> obs(g, dt, discretization(method, "discretization"));
          PrefilterDesign pd;
          pd.order = prefilter_order;
          pd.cutoff = prefilter_cutoff;
          pd.damping = prefilter_damping;
          const Prefilter<double, 1> pf(pd, dt);
          const auto d = obs.discrete();
          const auto f = pf.discrete();
          py::dict out;
          out["phi"] = py::array_t<double>({kStates, kStates}, Eigen::Matrix<double, kStates, kStates, Eigen::RowMajor>(d.phi[0]).data());
          out["gamma_u"] = py::array_t<double>(kStates, d.gamma_u.data());
          out["gamma_y"] = py::array_t<double>(kStates, d.gamma_y.data());
          out["spectral_radius"] = obs.spectral_radius();
          out["prefilter_phi"] = py::array_t<double>({2, 2}, Eigen::Matrix<double, 2, 2, Eigen::RowMajor>(f.phi).data());
          out["prefilter_gamma"] = py::array_t<double>(2, f.gamma.data());
          return out;
        },
        py::arg("lambdas"), py::arg("dt"), py::arg("discretization"), py::arg("prefilter_order"),
        py::arg("prefilter_cutoff"), py::arg("prefilter_damping"),
        "Discrete matrices of one channel of the C API's controller (gpiftc/c_api.h), for export-firmware.");

  py::class_<StepController>(m, "StepController")
      .def(py::init(&make_step_controller), py::arg("spec"))
      .def("step", &StepController::step, py::arg("q"), py::arg("qd"), py::arg("q_d"), py::arg("qd_d"), py::arg("qdd_d"))
      .def("step_torque", &StepController::step_torque, py::arg("q"), py::arg("qd"), py::arg("q_d"), py::arg("qd_d"),
           py::arg("qdd_d"))
      .def("step_scalar", &StepController::step_scalar, py::arg("q"), py::arg("qd"), py::arg("q_d"), py::arg("qd_d"),
           py::arg("qdd_d"))
      .def("reset", &StepController::reset, py::arg("q0"), py::arg("qd0"))
      .def("set_engaged", &StepController::set_engaged, py::arg("on"), py::arg("ramp_time") = 0.0)
      .def_property_readonly("blend", &StepController::blend)
      .def_property_readonly("dof", &StepController::dof)
      .def_property_readonly("time", &StepController::time);

  bind_batch(m);
}
