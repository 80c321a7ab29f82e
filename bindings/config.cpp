// bindings/config.cpp: the configuration schema of gpiftc/run_config.hpp, bound one-to-one. Each
// struct's fields() list gives its attributes (and the `fields` tuple Python walks); each enum is a
// py::enum_ with the C++ enumerator names.
#include "convert.hpp"
#include "python_controller.hpp"

#include <initializer_list>
#include <limits>
#include <map>
#include <string>
#include <type_traits>
#include <utility>

namespace py = pybind11;
using namespace gpiftc;

namespace {

[[noreturn]] void wrong_type(const char* where, const char* field, const char* what, const py::handle& value) {
  throw py::type_error(std::string(where) + "." + field + " must be " + what + ", got " +
                       py::repr(value).cast<std::string>());
}

/// The value of a field, converted as pybind11 does but never from a bool to a number (or from
/// anything but a bool to a bool), nor from a float to an integer: no silent coercion.
template <class X>
X strict_cast(const py::handle& value, const char* where, const char* field) {
  const bool is_bool = py::isinstance<py::bool_>(value);
  if constexpr (std::is_same_v<X, bool>) {
    if (!is_bool) wrong_type(where, field, "True or False", value);
  } else if constexpr (std::is_integral_v<X>) {
    if (is_bool || !py::isinstance<py::int_>(value)) wrong_type(where, field, "an integer", value);
    const py::int_ low(std::numeric_limits<X>::min()), high(std::numeric_limits<X>::max());
    if (value < low || value > high)  // the field's C++ type holds no such value
      throw py::value_error(std::string(where) + "." + field + " must be an integer in " +
                            py::str(low).cast<std::string>() + ".." + py::str(high).cast<std::string>() + ", got " +
                            py::repr(value).cast<std::string>());
  } else if constexpr (std::is_floating_point_v<X>) {
    if (is_bool) wrong_type(where, field, "a number", value);
  } else if constexpr (std::is_same_v<X, Values> || std::is_same_v<X, Polynomials>) {
    if (py::isinstance<py::str>(value) || !py::isinstance<py::sequence>(value))
      wrong_type(where, field, "a list", value);
    for (const auto& item : py::reinterpret_borrow<py::sequence>(value)) {
      if constexpr (std::is_same_v<X, Values>) {
        if (py::isinstance<py::bool_>(item)) wrong_type(where, field, "a list of numbers", value);
      } else {
        (void)strict_cast<Values>(item, where, field);
      }
    }
  }
  try {
    return value.cast<X>();
  } catch (const py::cast_error&) {
    wrong_type(where, field, "of its declared type", value);
  }
}

template <class S>
void bind_config_struct(py::module_& m, const char* name, const char* doc) {
  py::class_<S> c(m, name, doc);
  c.def(py::init<>());
  py::list names;
  S::fields([&](const char* field, auto member) {
    using X = std::decay_t<decltype(std::declval<S&>().*member)>;
    if constexpr (has_fields<X>::value || std::is_enum_v<X>) {
      c.def_readwrite(field, member);  // nested structs by reference; enums only from their own type
    } else {
      c.def_property(
          field, [member](const S& s) { return s.*member; },
          [member, name, field](S& s, const py::object& value) { s.*member = strict_cast<X>(value, name, field); });
    }
    names.append(field);
  });
  c.attr("fields") = py::tuple(names);
  if constexpr (has_check_values<S>::value)
    c.def(
        "validate",
        [](const S& s, const std::string& where, const FieldCheck::Names& spelled) {
          check_config(s, where, &spelled);
        },
        py::arg("where"), py::arg("names") = FieldCheck::Names{},
        "Checks the values of this struct's own fields (ValueError naming `where.field`, or the name `names` "
        "gives the field, and the value).");
  c.def("__copy__", [](const S& s) { return S(s); });
  c.def("__deepcopy__", [](const S& s, py::dict) { return S(s); }, py::arg("memo"));
}

template <class E>
void bind_enum(py::module_& m, const char* name, std::initializer_list<std::pair<const char*, E>> values) {
  py::enum_<E> e(m, name);
  for (const auto& [n, v] : values) e.value(n, v);
}

}  // namespace

void bind_config(py::module_& m) {
  bind_enum<PlantKind>(
      m, "PlantKind",
      {{"pendulum", PlantKind::pendulum}, {"planar_arm", PlantKind::planar_arm}, {"urdf", PlantKind::urdf}});
  bind_enum<NominalKind>(m, "NominalKind",
                         {{"pd_plus", NominalKind::pd_plus},
                          {"gpi", NominalKind::gpi},
                          {"computed_torque", NominalKind::computed_torque},
                          {"callback", NominalKind::callback}});
  bind_enum<Integrator>(m, "Integrator",
                        {{"rk4", Integrator::rk4}, {"semi_implicit_euler", Integrator::semi_implicit_euler}});
  bind_enum<NominalIntegrator>(m, "NominalIntegrator",
                               {{"same_as_plant", NominalIntegrator::same_as_plant},
                                {"rk4", NominalIntegrator::rk4},
                                {"semi_implicit_euler", NominalIntegrator::semi_implicit_euler}});
  m.def("nominal_model_integrator", &nominal_model_integrator, py::arg("nominal"), py::arg("plant"),
        "The integrator a NominalIntegrator stands for, given the plant's (nominal_model.hpp).");
  bind_enum<Discretization>(m, "Discretization", {{"zoh", Discretization::zoh}, {"euler", Discretization::euler}});
  bind_enum<Injection>(m, "Injection", {{"reference", Injection::reference}, {"torque", Injection::torque}});
  bind_enum<Detection>(m, "Detection", {{"zhat1", Detection::zhat1}, {"fault_estimate", Detection::fault_estimate}});
  bind_enum<ObserverInput>(m, "ObserverInput",
                           {{"law_output", ObserverInput::law_output}, {"applied", ObserverInput::applied}});
  bind_enum<FaultShape>(m, "FaultShape",
                        {{"none", FaultShape::none},
                         {"step", FaultShape::step},
                         {"ramp", FaultShape::ramp},
                         {"sinusoid", FaultShape::sinusoid}});

  bind_config_struct<UrdfConfig>(m, "UrdfConfig", "A URDF robot: file, actuated and locked joints, gravity.");
  bind_config_struct<PlantConfig>(m, "PlantConfig", "A model's kind and parameters (empty: its defaults).");
  bind_config_struct<PdPlusConfig>(m, "PdPlusConfig", "PD+ gains, eqs. (20)-(21).");
  bind_config_struct<GpiConfig>(m, "GpiConfig", "The GPI observer-based controller, eq. (3).");
  bind_config_struct<ComputedTorqueConfig>(m, "ComputedTorqueConfig", "Computed-torque (inverse dynamics) gains.");
  py::class_<CallbackConfig>(m, "CallbackConfig",
                             "A nominal controller given as functions; from Python: python_controller().")
      .def(py::init<>())
      .def_property_readonly("is_set", [](const CallbackConfig& c) { return c.functions.output != nullptr; });
  m.def("python_controller", &gpiftc_py::python_callback_config, py::arg("output"), py::arg("update") = py::none(),
        py::arg("reset") = py::none(),
        "The callback configuration of a Python nominal controller: output(q, dq, q_d, dq_d, ddq_d) -> tau (n,), "
        "update(tau_applied), reset(); set it with kind = NominalKind.callback.");
  bind_config_struct<NominalControllerConfig>(m, "NominalControllerConfig", "The nominal (inner) controller.");
  bind_config_struct<NominalConfig>(m, "NominalConfig", "Everything the nominal closed loop depends on.");
  bind_config_struct<FtcConfig>(m, "FtcConfig", "The outer FTC loop, eq. (13).");
  bind_config_struct<PlausibilityConfig>(m, "PlausibilityConfig", "Measurement plausibility bounds.");
  bind_config_struct<ActuatorFaultConfig>(m, "ActuatorFaultConfig", "f_a, eq. (8).");
  bind_config_struct<SensorFaultConfig>(m, "SensorFaultConfig", "f_s, eq. (9).");
  bind_config_struct<ParameterFaultConfig>(m, "ParameterFaultConfig", "alpha = alpha_0 + delta, eq. (10).");
  bind_config_struct<DisturbanceConfig>(m, "DisturbanceConfig", "The external disturbance torque.");
  bind_config_struct<FaultyPlantConfig>(m, "FaultyPlantConfig", "The true plant, its faults and noise.");
  bind_config_struct<MonitorConfig>(m, "MonitorConfig", "Definition 1's limits.");
  m.attr("MonitorConfig").attr("python_names") = monitor_names();
  bind_config_struct<RecordConfig>(m, "RecordConfig", "The recorded trace.");
  bind_config_struct<RunConfig>(m, "RunConfig", "One closed-loop run (gpiftc/run_config.hpp).");
  py::list summary;
  py::dict dtypes;  // the numpy dtype of each scalar field; a per-joint field (fault_estimate) has none
  summary_fields([&](const char* name, auto member) {
    summary.append(name);
    using Field = std::remove_reference_t<decltype(std::declval<Summary&>().*member)>;
    if constexpr (std::is_same_v<Field, bool>)
      dtypes[name] = "?";
    else if constexpr (std::is_floating_point_v<Field>)
      dtypes[name] = "f8";
    else if constexpr (std::is_integral_v<Field> || std::is_enum_v<Field>)
      dtypes[name] = "i8";
  });
  m.attr("SUMMARY_FIELDS") = py::tuple(summary);
  m.attr("SUMMARY_DTYPES") = dtypes;
}
