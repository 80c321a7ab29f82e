// bindings/robots.cpp: the module gpiftc._robots, a URDF robot (gpiftc/robots/urdf_loader.hpp) and
// its rigid-body dynamics evaluated by Pinocchio. Built against libpinocchio, imported only where the
// robots extra installs it (python/gpiftc/robots.py). q, q̇, τ are the actuated joints' positions,
// velocities and torques (dof values in joint order), never Pinocchio's configuration vector.
#include <gpiftc/robots/bilinear_rnea.hpp>
#include <gpiftc/robots/crba_forward_dynamics.hpp>
#include <gpiftc/robots/urdf_loader.hpp>

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>

namespace py = pybind11;

namespace {

using gpiftc::PinocchioVector;
using gpiftc::UrdfRobot;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// A finite float vector of `n` values, or a ValueError naming `name`, its shape or its first bad entry.
Eigen::VectorXd vector_arg(const py::handle& value, py::ssize_t n, const char* name) {
  const Array a = Array::ensure(value);
  if (!a) throw py::value_error(std::string(name) + " must be an array of floats");
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(std::string(name) + " must have shape (" + std::to_string(n) + ",), got " + shape_of(a));
  Eigen::VectorXd v(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    v[i] = a.data()[i];
    if (!std::isfinite(v[i]))
      throw py::value_error(std::string(name) + "[" + std::to_string(i) + "] must be finite, got " +
                            py::str(py::float_(v[i])).cast<std::string>());
  }
  return v;
}

/// The robot with its Pinocchio workspace (Data, the configuration vector).
class Robot {
 public:
  Robot(const std::string& path, const std::vector<std::string>& joints, const std::map<std::string, double>& locked,
        const std::array<double, 3>& gravity)
      : robot_(gpiftc::load_urdf(path, joints, locked, gravity)),
        data_(robot_.model),
        q_full_(pinocchio::neutral(robot_.model)) {}

  const UrdfRobot& robot() const { return robot_; }
  int dof() const { return robot_.dof(); }

  Eigen::MatrixXd inertia(const py::handle& q) {
    pinocchio::crba(robot_.model, data_, PinocchioVector(configuration(q)));
    data_.M.triangularView<Eigen::StrictlyLower>() = data_.M.transpose().triangularView<Eigen::StrictlyLower>();
    return data_.M;
  }
  Eigen::VectorXd bias(const py::handle& q, const py::handle& dq) {
    const PinocchioVector qf = configuration(q);
    const Eigen::VectorXd v = vector_arg(dq, dof(), "dq");
    return pinocchio::nonLinearEffects(robot_.model, data_, qf, PinocchioVector(v));
  }
  Eigen::VectorXd gravity(const py::handle& q) {
    return pinocchio::computeGeneralizedGravity(robot_.model, data_, PinocchioVector(configuration(q)));
  }
  Eigen::MatrixXd coriolis(const py::handle& q, const py::handle& dq) {
    const PinocchioVector qf = configuration(q);
    const Eigen::VectorXd v = vector_arg(dq, dof(), "dq");
    return pinocchio::computeCoriolisMatrix(robot_.model, data_, qf, PinocchioVector(v));
  }
  Eigen::VectorXd coriolis_product(const py::handle& q, const py::handle& dq, const py::handle& v) {
    return feedforward_terms(q, dq, v, nullptr, false);
  }
  Eigen::VectorXd feedforward(const py::handle& q, const py::handle& dq, const py::handle& v, const py::handle& ddq) {
    return feedforward_terms(q, dq, v, &ddq, true);
  }
  Eigen::VectorXd forward_dynamics(const py::handle& q, const py::handle& dq, const py::handle& tau) {
    const PinocchioVector qf = configuration(q);
    const Eigen::VectorXd v = vector_arg(dq, dof(), "dq");
    Eigen::VectorXd t = vector_arg(tau, dof(), "tau");
    return gpiftc::crba_forward_dynamics(robot_.model, data_, qf, v, t);
  }

  /// The actuated joints' values of one field, as a numpy array.
  template <class F>
  Eigen::VectorXd per_joint(F field) const {
    Eigen::VectorXd v(dof());
    for (int i = 0; i < dof(); ++i) v[i] = field(robot_.joints[size_t(i)]);
    return v;
  }

 private:
  /// H(q) ddq + C(q, dq) v (+ g(q)) by gpiftc::bilinear_rnea (UrdfModel's coriolis and feedforward).
  Eigen::VectorXd feedforward_terms(const py::handle& q, const py::handle& dq, const py::handle& v,
                                    const py::handle* ddq, bool with_gravity) {
    const Eigen::VectorXd& qf = configuration(q);
    const Eigen::VectorXd velocity = vector_arg(dq, dof(), "dq"), w = vector_arg(v, dof(), "v"),
                          acceleration = ddq ? vector_arg(*ddq, dof(), "ddq") : Eigen::VectorXd::Zero(dof());
    return gpiftc::bilinear_rnea(robot_.model, data_, bilinear_, qf, velocity, w, acceleration, with_gravity);
  }
  const Eigen::VectorXd& configuration(const py::handle& q) {
    gpiftc::to_pinocchio_configuration(robot_, vector_arg(q, dof(), "q"), q_full_);
    return q_full_;
  }

  UrdfRobot robot_;
  pinocchio::Data data_;
  gpiftc::BilinearRneaWorkspace bilinear_{robot_.model};
  Eigen::VectorXd q_full_;
};

}  // namespace

void bind_runs(py::module_&);   // bindings/runs.cpp, compiled here with the URDF plants
void bind_batch(py::module_&);  // bindings/batch.cpp, likewise

PYBIND11_MODULE(_robots, m) {
  m.doc() = "gpiftc URDF robots: a URDF through Pinocchio (its model, CRBA, RNEA, forward dynamics)";
  // The kernel's ConfigError (a ValueError) is gpiftc._core.ConfigError, the same class as the
  // other modules raise.
  static PyObject* config_error = py::object(py::module_::import("gpiftc._core").attr("ConfigError")).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const gpiftc::ConfigError& e) {
      PyErr_SetString(config_error, e.what());
    }
  });
  m.attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;
  m.attr("DEFAULT_GRAVITY") = gpiftc::urdf_default_gravity;

  py::class_<Robot>(m, "Robot",
                    "A URDF robot: the actuated joints (the others locked) and its dynamics by Pinocchio. q, dq, "
                    "tau: the actuated joints' positions [rad or m], velocities and torques, in joint order.")
      .def(py::init<const std::string&, const std::vector<std::string>&, const std::map<std::string, double>&,
                    const std::array<double, 3>&>(),
           py::arg("path"), py::arg("joints") = std::vector<std::string>{},
           py::arg("locked") = std::map<std::string, double>{}, py::arg("gravity") = gpiftc::urdf_default_gravity,
           "Load the URDF at path. joints: the actuated joints in the model's order (empty: every movable "
           "joint); locked: {joint: value} of the others (unlisted: 0); gravity: in the base frame [m/s^2].")
      .def_property_readonly("path", [](const Robot& r) { return r.robot().path; })
      .def_property_readonly("dof", &Robot::dof)
      .def_property_readonly("joint_names",
                             [](const Robot& r) {
                               std::vector<std::string> v;
                               for (const auto& j : r.robot().joints) v.push_back(j.name);
                               return v;
                             })
      .def_property_readonly(
          "joint_kinds",
          [](const Robot& r) {
            std::vector<std::string> v;
            for (const auto& j : r.robot().joints) v.push_back(gpiftc::urdf_joint_kind_name(j.kind));
            return v;
          },
          "'revolute', 'continuous' or 'prismatic' per actuated joint.")
      .def_property_readonly(
          "lower", [](const Robot& r) { return r.per_joint([](const auto& j) { return j.lower; }); },
          "Lower position limits (-inf for a continuous joint).")
      .def_property_readonly(
          "upper", [](const Robot& r) { return r.per_joint([](const auto& j) { return j.upper; }); },
          "Upper position limits (+inf for a continuous joint).")
      .def_property_readonly(
          "effort", [](const Robot& r) { return r.per_joint([](const auto& j) { return j.effort; }); },
          "<limit effort>: the largest |tau|.")
      .def_property_readonly(
          "velocity", [](const Robot& r) { return r.per_joint([](const auto& j) { return j.velocity; }); },
          "<limit velocity>: the largest |dq|.")
      .def_property_readonly(
          "damping", [](const Robot& r) { return r.per_joint([](const auto& j) { return j.damping; }); },
          "<dynamics damping>: viscous friction [N m s/rad or N s/m].")
      .def_property_readonly(
          "friction", [](const Robot& r) { return r.per_joint([](const auto& j) { return j.friction; }); },
          "<dynamics friction>: Coulomb friction [N m or N].")
      .def_property_readonly("link_names",
                             [](const Robot& r) {
                               std::vector<std::string> v;
                               for (const auto& l : r.robot().links) v.push_back(l.name);
                               return v;
                             })
      .def_property_readonly(
          "masses",
          [](const Robot& r) {
            std::map<std::string, double> v;
            for (const auto& l : r.robot().links) v[l.name] = l.mass;
            return v;
          },
          "{link: mass [kg]} of the URDF's links.")
      .def_property_readonly(
          "link_joints",
          [](const Robot& r) {
            std::map<std::string, std::string> v;
            for (const auto& l : r.robot().links) v[l.name] = l.joint;
            return v;
          },
          "{link: the actuated joint it moves with ('universe': fixed to the base)}.")
      .def_property_readonly("gravity_vector",
                             [](const Robot& r) { return Eigen::Vector3d(r.robot().model.gravity.linear()); })
      .def("inertia", &Robot::inertia, py::arg("q"), "H(q) (CRBA), symmetric, (dof, dof).")
      .def("bias", &Robot::bias, py::arg("q"), py::arg("dq"), "C(q, dq) dq + g(q) (RNEA at zero acceleration).")
      .def("gravity", &Robot::gravity, py::arg("q"), "g(q).")
      .def("coriolis", &Robot::coriolis, py::arg("q"), py::arg("dq"),
           "Pinocchio's Coriolis matrix C(q, dq), with C(q, dq) dq the Coriolis and centrifugal torques.")
      .def("coriolis_product", &Robot::coriolis_product, py::arg("q"), py::arg("dq"), py::arg("v"),
           "C(q, dq) v without forming C (one bilinear RNEA pass, as the kernel's URDF model evaluates it).")
      .def("feedforward", &Robot::feedforward, py::arg("q"), py::arg("dq"), py::arg("v"), py::arg("ddq"),
           "H(q) ddq + C(q, dq) v + g(q) in one bilinear RNEA pass (PD+'s model terms, as the kernel's URDF "
           "model evaluates them).")
      .def("forward_dynamics", &Robot::forward_dynamics, py::arg("q"), py::arg("dq"), py::arg("tau"),
           "ddq = H^-1 (tau - C dq - g) of the rigid bodies alone (CRBA and sparse Cholesky, as the kernel's URDF "
           "model evaluates it): the URDF's damping and friction are "
           "not applied (they are the properties damping and friction).");

  // The runs of a URDF plant (PlantKind.urdf): the same entry points as gpiftc._core's, on the
  // run configuration types gpiftc._core binds.
  bind_runs(m);
  bind_batch(m);
}
