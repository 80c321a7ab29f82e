// The pybind11 module gpiftc._core: conversions and GIL release only. The configuration schema
// (gpiftc/run_config.hpp) is bound one-to-one in bindings/config.cpp; every block lives in
// cpp/include/gpiftc; the Python layer (python/gpiftc) builds RunConfigs from its dataclasses.
#include "convert.hpp"

#include <gpiftc/c_api.h>  // GPIFTC_C_MAX_ORDER

#include <memory>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace gpiftc;

namespace {
using namespace gpiftc_py;

py::dict simulate_run(const RunConfig& c, const Array& q_d, const Array& dq_d, const Array& ddq_d,
                      const py::object& nominal_q, const py::object& nominal_tau) {
  const ReferenceArrays ref(q_d, dq_d, ddq_d);
  ref.check(c);
  check_trace_budget(c);
  const int n = dof_of(c.nominal.model.kind);
  Array nq, ntau;
  NominalTable nominal;
  const bool external = !nominal_q.is_none();
  if (external) {
    nq = Array::ensure(nominal_q);
    ntau = Array::ensure(nominal_tau);
    if (!nq || !ntau) fail("nominal_q and nominal_tau must be float arrays");
    check_table(nq, c.nominal.steps, n, "nominal_q");
    check_table(ntau, c.nominal.steps, n, "nominal_tau");
    nominal = NominalTable{nq.data(), ntau.data(), c.nominal.steps};
  }
  Trace trace;
  Summary summary;
  {
    py::gil_scoped_release release;
    summary = run_simulation(c, ref.table(), &trace, external ? &nominal : nullptr);
  }
  py::dict out;
  out["summary"] = summary_dict(summary);
  if (c.record.decimation > 0) out["trace"] = trace_dict(trace);
  return out;
}

py::tuple nominal_trajectory(const RunConfig& c, const Array& q_d, const Array& dq_d, const Array& ddq_d) {
  const ReferenceArrays ref(q_d, dq_d, ddq_d);
  ref.check(c);
  std::vector<double> q_n, tau_n;
  {
    py::gil_scoped_release release;
    run_nominal_trajectory(c, ref.table(), q_n, tau_n);
  }
  const int n = dof_of(c.nominal.model.kind);
  return py::make_tuple(to_array(q_n, n), to_array(tau_n, n));
}

py::tuple integrate_plant(const PlantConfig& plant, Integrator integrator, double dt, const Values& q0,
                          const Values& dq0, const Array& tau) {
  const int n = dof_of(plant.kind);
  if (tau.ndim() != 2 || tau.shape(1) != n) fail("tau must be an array of shape (steps, " + std::to_string(n) + ")");
  std::vector<double> q, dq;
  integrate_open_loop(plant, integrator, dt, q0, dq0, tau.data(), tau.shape(0), q, dq);
  return py::make_tuple(to_array(q, n), to_array(dq, n));
}

/// The analysis functions take the discretization by its name, as the Python configuration spells it.
Discretization discretization_of(const std::string& name) {
  if (name == "zoh") return Discretization::zoh;
  if (name == "euler") return Discretization::euler;
  fail("discretization must be 'zoh' or 'euler', got '" + name + "'");
}

// ---- the step-by-step controller for Python loops ---------------------------------------------
class StepController {
 public:
  virtual ~StepController() = default;
  virtual py::dict step(const Array& q, const Array& dq, const Array& q_d, const Array& dq_d, const Array& ddq_d) = 0;
  virtual py::array_t<double> step_torque(const Array& q, const Array& dq, const Array& q_d, const Array& dq_d,
                                          const Array& ddq_d) = 0;
  virtual double step_scalar(double q, double dq, double q_d, double dq_d, double ddq_d) = 0;
  virtual void reset(const Array& q0, const Array& dq0) = 0;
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
  StepControllerImpl(const RunConfig& c, const RunBlocks<Model>& b, const Inner& inner)
      : c_(make_controller(c, b, inner)) {
    if (!c_.reset(b.scenario.q0, b.scenario.dq0)) fail(c_.reset_status().message);
  }
  py::dict step(const Array& q, const Array& dq, const Array& q_d, const Array& dq_d, const Array& ddq_d) override {
    const auto& o = advance(q, dq, q_d, dq_d, ddq_d);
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
  py::array_t<double> step_torque(const Array& q, const Array& dq, const Array& q_d, const Array& dq_d,
                                  const Array& ddq_d) override {
    return vec_out(advance(q, dq, q_d, dq_d, ddq_d).tau_applied);
  }
  double step_scalar(double q, double dq, double q_d, double dq_d, double ddq_d) override {
    if (N != 1) fail("step_scalar is for one-degree-of-freedom plants");
    Reference<double, N> r;
    r.q.setConstant(q_d);
    r.dq.setConstant(dq_d);
    r.ddq.setConstant(ddq_d);
    return c_.step(V::Constant(q), V::Constant(dq), r).tau_applied(0);
  }
  /// A refused reset (non-finite q0/dq0) raises; the controller then holds zero torque
  /// (step_invalid_controller) until a reset with finite values.
  void reset(const Array& q0, const Array& dq0) override {
    if (!c_.reset(in(q0, "q0"), in(dq0, "dq0"))) fail(c_.reset_status().message);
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
    if (a.size() != N)
      fail(std::string(name) + " must have " + std::to_string(N) + " entries, got " + std::to_string(a.size()));
    V v;
    for (int i = 0; i < N; ++i) v(i) = a.data()[i];
    return v;
  }
  static py::array_t<double> vec_out(const V& v) {
    py::array_t<double> a(N);
    for (int i = 0; i < N; ++i) a.mutable_data()[i] = v(i);
    return a;
  }
  const ControlOutput<double, N>& advance(const Array& q, const Array& dq, const Array& q_d, const Array& dq_d,
                                          const Array& ddq_d) {
    Reference<double, N> r{in(q_d, "q_d"), in(dq_d, "dq_d"), in(ddq_d, "ddq_d")};
    return c_.step(in(q, "q"), in(dq, "dq"), r);
  }
  FtcController<Model, Inner> c_;
};

std::unique_ptr<StepController> make_step_controller(const RunConfig& c) {
  return dispatch(c, [&](const auto& blocks, const auto& inner) -> std::unique_ptr<StepController> {
    using Model = typename std::decay_t<decltype(blocks)>::model_type;
    using Inner = std::decay_t<decltype(inner)>;
    return std::make_unique<StepControllerImpl<Model, Inner>>(c, blocks, inner);
  });
}

}  // namespace

void bind_config(py::module_&);  // bindings/config.cpp
void bind_batch(py::module_&);   // bindings/batch.cpp

PYBIND11_MODULE(_core, m) {
  m.doc() = "gpiftc C++ kernel (cascade GPI fault-tolerant control)";
  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);
  bind_config(m);

  py::dict step_status;  // StepStatus bits by name (core.hpp)
  step_status["non_finite_input"] = unsigned(step_non_finite_input);
  step_status["diverged"] = unsigned(step_diverged);
  step_status["saturated"] = unsigned(step_saturated);
  step_status["invalid_controller"] = unsigned(step_invalid_controller);
  step_status["non_finite_state"] = unsigned(step_non_finite_state);
  step_status["implausible_measurement"] = unsigned(step_implausible_measurement);
  m.attr("STEP_STATUS") = step_status;

  m.def("simulate", &simulate_run, py::arg("config"), py::arg("q_d"), py::arg("dq_d"), py::arg("ddq_d"),
        py::arg("nominal_q") = py::none(), py::arg("nominal_tau") = py::none(),
        "Run one closed-loop scenario; returns {'summary', 'trace'}.");
  m.def(
      "check_trace_budget", [](const RunConfig& c) { check_trace_budget(c); }, py::arg("config"),
      "ValueError if the run's recorded trace would exceed config.record.max_trace_bytes.");
  m.def("nominal_trajectory", &nominal_trajectory, py::arg("config"), py::arg("q_d"), py::arg("dq_d"), py::arg("ddq_d"),
        "Run the nominal closed loop alone; returns (q_n, tau_n), each (steps, n).");
  m.def("integrate_plant", &integrate_plant, py::arg("plant"), py::arg("integrator"), py::arg("dt"), py::arg("q0"),
        py::arg("dq0"), py::arg("tau"),
        "Integrate the bare plant with torque tau[k] held over step k; returns (q, dq), steps+1 rows.");
  m.def(
      "prefilter_response",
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
  m.def("parameter_names", &parameter_names, py::arg("kind"), "The model's parameter names, in order.");
  m.def("parameter_defaults", &parameter_defaults, py::arg("kind"), "The model's default parameters, in order.");
  m.def("check_plant", &check_plant, py::arg("plant"),
        "Build the C++ model (field checks and the derived H(q), gravity gains); ValueError if refused.");
  m.def("dof", &dof_of, py::arg("kind"), "The model's number of joints.");
  m.def(
      "is_hurwitz", [](const std::vector<double>& c) { return is_hurwitz(c.data(), int(c.size())); },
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
  m.def(
      "observer_matrices",
      [](const std::vector<double>& coeffs, double dt, const std::string& method) {
        ObserverGains<1> g;
        const int mm = int(coeffs.size());
        g.order = mm - 2;
        if (g.order < 1 || g.order > 6)
          fail("lambdas: observer order p must be in 1..6, got " + std::to_string(g.order));
        for (int j = 0; j < mm; ++j) g.coeffs(j, 0) = coeffs[size_t(j)];
        GpiObserver<double, 1> obs(g, dt, discretization_of(method));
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

  m.def(
      "firmware_matrices",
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
        const GpiObserver<double, 1, kOrder> obs(g, dt, discretization_of(method));
        PrefilterDesign pd;
        pd.order = prefilter_order;
        pd.cutoff = prefilter_cutoff;
        pd.damping = prefilter_damping;
        const Prefilter<double, 1> pf(pd, dt);
        const auto d = obs.discrete();
        const auto f = pf.discrete();
        py::dict out;
        out["phi"] = py::array_t<double>({kStates, kStates},
                                         Eigen::Matrix<double, kStates, kStates, Eigen::RowMajor>(d.phi[0]).data());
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
      .def(py::init(&make_step_controller), py::arg("config"))
      .def("step", &StepController::step, py::arg("q"), py::arg("dq"), py::arg("q_d"), py::arg("dq_d"),
           py::arg("ddq_d"))
      .def("step_torque", &StepController::step_torque, py::arg("q"), py::arg("dq"), py::arg("q_d"), py::arg("dq_d"),
           py::arg("ddq_d"))
      .def("step_scalar", &StepController::step_scalar, py::arg("q"), py::arg("dq"), py::arg("q_d"), py::arg("dq_d"),
           py::arg("ddq_d"))
      .def("reset", &StepController::reset, py::arg("q0"), py::arg("dq0"))
      .def("set_engaged", &StepController::set_engaged, py::arg("on"), py::arg("ramp_time") = 0.0)
      .def_property_readonly("blend", &StepController::blend)
      .def_property_readonly("dof", &StepController::dof)
      .def_property_readonly("time", &StepController::time);

  bind_batch(m);
}
