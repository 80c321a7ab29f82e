// bindings/python_controller.hpp: a Python callable as the nominal controller of a run. The kernel
// sees a CallbackController (gpiftc/callback_controller.hpp) whose functions are the trampolines
// below: each takes the GIL for the one call only (the runs release it), wraps q, q̇, q_d, q̇_d, q̈_d
// as numpy arrays and checks what the callable returns. The first Python exception (or a wrong
// return value) is kept with its tick, the callable is not called again, and the torque is NaN
// (held by the cascade); the entry point raises it once the run is over (raise_if_failed).
#pragma once

#include "convert.hpp"

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>

namespace gpiftc_py {

/// The context of the trampolines: the callables and the first failure of the run.
struct PythonNominal {
  static constexpr unsigned long long kMagic = 0x6770696674637079ULL;  // tells this context from another
  unsigned long long magic = kMagic;
  py::object output, update, reset;  // update, reset: None when not given
  std::atomic<bool> failed{false};
  long long tick = -1;  // of the first failure
  py::object error;     // the exception raised, or null for a wrong return value
  std::string problem;  // what was wrong with the return value

  ~PythonNominal() {
    if (!Py_IsInitialized()) return;
    py::gil_scoped_acquire gil;
    output = update = reset = error = py::object();
  }
  void clear() {
    failed = false;
    tick = -1;
    error = py::object();
    problem.clear();
  }
  /// Keeps the exception being handled (the GIL is held).
  void keep(py::error_already_set& e, long long k) {
    error = e.value();
    if (e.trace() && e.trace().ptr() != Py_None) PyException_SetTraceback(error.ptr(), e.trace().ptr());
    tick = k;
    failed = true;
  }
  void keep(const std::string& what, long long k) {
    problem = what;
    tick = k;
    failed = true;
  }
};

inline py::array_t<double> vector_of(const double* x, int n) { return py::array_t<double>(n, x); }

inline std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

inline int python_output(void* context, long long tick, int n, const double* q, const double* dq, const double* q_d,
                         const double* dq_d, const double* ddq_d, double* tau) {
  auto* p = static_cast<PythonNominal*>(context);
  if (p->failed) return 1;
  py::gil_scoped_acquire gil;
  try {
    const py::object r =
        p->output(vector_of(q, n), vector_of(dq, n), vector_of(q_d, n), vector_of(dq_d, n), vector_of(ddq_d, n));
    const py::array a = py::array::ensure(r);
    const char kind = a ? a.dtype().kind() : '?';
    if (!a || (kind != 'f' && kind != 'i' && kind != 'u')) {
      p->keep("returned " + py::repr(r).cast<std::string>() + ", not an array of " + std::to_string(n) + " floats",
              tick);
      return 1;
    }
    if (a.ndim() != 1 || a.shape(0) != n) {
      p->keep("returned an array of shape " + shape_text(a) + ", expected (" + std::to_string(n) + ",)", tick);
      return 1;
    }
    const Array v = Array::ensure(a);
    for (int i = 0; i < n; ++i) tau[i] = v.data()[i];
    return 0;
  } catch (py::error_already_set& e) {
    p->keep(e, tick);
  } catch (const std::exception& e) {
    p->keep(std::string("failed: ") + e.what(), tick);
  }
  return 1;
}

inline int python_update(void* context, long long tick, int n, const double* tau_applied) {
  auto* p = static_cast<PythonNominal*>(context);
  if (p->failed) return 1;
  py::gil_scoped_acquire gil;
  try {
    p->update(vector_of(tau_applied, n));
    return 0;
  } catch (py::error_already_set& e) {
    p->keep(e, tick);
  }
  return 1;
}

inline int python_reset(void* context) {
  auto* p = static_cast<PythonNominal*>(context);
  if (p->failed) return 1;
  py::gil_scoped_acquire gil;
  try {
    p->reset();
    return 0;
  } catch (py::error_already_set& e) {
    p->keep(e, 0);
  }
  return 1;
}

/// The run configuration's nominal controller for Python callables (update, reset: may be None).
inline CallbackConfig python_callback_config(const py::object& output, const py::object& update,
                                             const py::object& reset) {
  auto p = std::make_shared<PythonNominal>();
  p->output = output;
  p->update = update;
  p->reset = reset;
  CallbackConfig c;
  c.functions.output = &python_output;
  c.functions.update = update.is_none() ? nullptr : &python_update;
  c.functions.reset = reset.is_none() ? nullptr : &python_reset;
  c.functions.context = p.get();
  c.owner = p;
  return c;
}

/// The Python nominal controller of a run (null if it has none).
inline PythonNominal* python_nominal(const RunConfig& c) {
  if (c.nominal.controller.kind != NominalKind::callback) return nullptr;
  auto* p = static_cast<PythonNominal*>(c.nominal.controller.callback.owner.get());
  return p && p == c.nominal.controller.callback.functions.context && p->magic == PythonNominal::kMagic ? p : nullptr;
}

/// Forgets an earlier run's failure (before a run).
inline void clear_python_error(const RunConfig& c) {
  if (PythonNominal* p = python_nominal(c)) p->clear();
}

/// Raises the run's Python failure, if any: the callable's exception as the same type (when its
/// type can be built from a message; RuntimeError otherwise), its message naming the tick and the
/// time, chained from the original; a ValueError for a wrong return value. `where` prefixes it.
inline void raise_if_failed(const RunConfig& c, const std::string& where = "") {
  PythonNominal* p = python_nominal(c);
  if (!p || !p->failed) return;
  char when[96];
  std::snprintf(when, sizeof when, " at tick %lld (t = %.6g s)", p->tick, double(p->tick) * c.nominal.dt);
  if (!p->error) fail(where + "nominal controller" + when + ": output " + p->problem);
  const py::object error = p->error;
  const py::handle type = py::type::handle_of(error);
  const std::string message = where + "nominal controller raised" + when + ": " +
                              type.attr("__name__").cast<std::string>() + ": " + py::str(error).cast<std::string>();
  py::object raised;
  try {
    raised = type(message);
  } catch (py::error_already_set&) {
    raised = py::module_::import("builtins").attr("RuntimeError")(message);
  }
  PyException_SetCause(raised.ptr(), error.inc_ref().ptr());  // steals the new reference
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(raised.ptr())), raised.ptr());
  throw py::error_already_set();
}

}  // namespace gpiftc_py
