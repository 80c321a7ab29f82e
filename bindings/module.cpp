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

/// The analysis functions take the discretization by its name, as the Python configuration spells it.
Discretization discretization_of(const std::string& name) {
  if (name == "zoh") return Discretization::zoh;
  if (name == "euler") return Discretization::euler;
  fail("discretization must be 'zoh' or 'euler', got '" + name + "'");
}

}  // namespace

void bind_config(py::module_&);  // bindings/config.cpp
void bind_batch(py::module_&);   // bindings/batch.cpp
void bind_runs(py::module_&);    // bindings/runs.cpp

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

  bind_runs(m);
  bind_batch(m);
}
