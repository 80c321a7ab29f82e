// bindings/batch.cpp: _core.simulate_batch, many runs in one call on a std::thread pool with the
// GIL released (conversions only; the pool is gpiftc/batch.hpp, each run is gpiftc::simulate).
//
// Every run i builds its own blocks from specs[i] (no shared mutable state) and writes its Summary
// into slot i of a preallocated vector, so the results are the same whatever the thread count.
// Reference tables are shared read-only (references[ref_index[i]]). Runs whose nominal closed loop
// is identical (same nominal model, nominal controller, saturation, dt, steps, integrator, q0, q̇0
// and reference) share one precomputed nominal trajectory; the shared path is bit-identical to the
// per-run one (FtcController::step is step_with_nominal on the internal nominal model).
#include "spec.hpp"

#include <gpiftc/batch.hpp>

#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace py = pybind11;
using namespace gpiftc;

namespace {
using namespace gpiftc_py;

// ---- the nominal-trajectory key ----------------------------------------------------------------
// Every RunSpec field the nominal closed loop (run_nominal) depends on. A new RunSpec field that
// changes the nominal model, the inner controller or the saturation must be added here.
struct KeyWriter {
  std::string s;
  void add(double v) { s.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void add(long long v) { s.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void add(const std::string& v) {
    add((long long)v.size());
    s += v;
  }
  void add(const std::vector<double>& v) {
    add((long long)v.size());
    for (double x : v) add(x);
  }
  void add(const std::vector<std::vector<double>>& v) {
    add((long long)v.size());
    for (const auto& x : v) add(x);
  }
};

std::string nominal_key(const RunSpec& s, long long ref) {
  KeyWriter k;
  k.add(ref);
  k.add(s.plant);
  k.add(s.plant_parameters);
  k.add(s.integrator);
  k.add(s.dt);
  k.add(s.steps);
  k.add(s.q0);
  k.add(s.qd0);
  k.add(s.tau_max);
  k.add(s.nominal);
  if (s.nominal == "pd_plus") {
    k.add(s.kp);
    k.add(s.kv);
  } else {
    k.add(s.gpi_zeta);
    k.add(s.gpi_omega_n);
    k.add(s.gpi_lambdas);
    k.add(s.gpi_discretization);
    k.add(s.gpi_observer_input);
  }
  return k.s;
}

struct RefArrays {
  Array q, qd, qdd;
  ReferenceTable table() const { return ReferenceTable{q.data(), qd.data(), qdd.data(), q.shape(0)}; }
};

/// Calls f(inner) with the run's nominal controller.
template <class Model, class F>
void dispatch_inner(const RunSpec& s, const Model& model, F&& f) {
  if (s.nominal == "pd_plus") f(make_pd(s, model));
  else if (s.nominal == "gpi") f(make_gpi(s, model));
  else fail("nominal must be 'pd_plus' or 'gpi', got '" + s.nominal + "'");
}

template <class Model>
void compute_nominal(const RunSpec& s, const ReferenceTable& ref, std::vector<double>& q_n, std::vector<double>& tau_n) {
  Built<Model> b(s);
  dispatch_inner(s, b.nominal_model, [&](const auto& inner) {
    run_nominal(b.nominal_model, inner, b.saturation, b.scenario, ref, q_n, tau_n);
  });
}

template <class Model>
void run_one(const RunSpec& s, const ReferenceTable& ref, const NominalTable* nominal, Summary& out, Trace* trace) {
  Built<Model> b(s);
  dispatch_inner(s, b.nominal_model, [&](const auto& inner) {
    using Inner = std::decay_t<decltype(inner)>;
    FtcController<Model, Inner> controller(b.nominal_model, inner, b.ftc_gains, b.saturation, s.dt,
                                           b.scenario.integrator, s.ftc, b.plausibility);
    out = simulate(controller, b.true_plant, b.scenario, ref, trace, nominal);
  });
}

[[noreturn]] void rethrow_for_run(long long i, const std::exception& e) {
  throw py::value_error("run " + std::to_string(i) + ": " + e.what());
}


template <class T, class F>
py::array_t<T> column(const std::vector<Summary>& v, F&& get) {
  py::array_t<T> a(py::ssize_t(v.size()));
  T* p = a.mutable_data();
  for (size_t i = 0; i < v.size(); ++i) p[i] = T(get(v[i]));
  return a;
}

py::dict summary_columns(const std::vector<Summary>& v) {
  py::dict d;
  d["steps_run"] = column<long long>(v, [](const Summary& s) { return s.steps_run; });
  d["stopped_early"] = column<bool>(v, [](const Summary& s) { return s.stopped_early; });
  d["first_violation"] = column<signed char>(v, [](const Summary& s) { return int(s.first_violation); });
  d["first_violation_time"] = column<double>(v, [](const Summary& s) { return s.first_violation_time; });
  d["max_tau_commanded"] = column<double>(v, [](const Summary& s) { return s.max_tau_commanded; });
  d["max_tau_applied"] = column<double>(v, [](const Summary& s) { return s.max_tau_applied; });
  d["max_error_deg"] = column<double>(v, [](const Summary& s) { return s.max_error_deg; });
  d["max_nominal_error_deg"] = column<double>(v, [](const Summary& s) { return s.max_nominal_error_deg; });
  d["bounded"] = column<bool>(v, [](const Summary& s) { return s.bounded; });
  d["diverged_time"] = column<double>(v, [](const Summary& s) { return s.diverged_time; });
  d["error_ok"] = column<bool>(v, [](const Summary& s) { return s.error_ok; });
  d["torque_ok"] = column<bool>(v, [](const Summary& s) { return s.torque_ok; });
  d["tolerant"] = column<bool>(v, [](const Summary& s) { return s.tolerant; });
  d["first_alarm_time"] = column<double>(v, [](const Summary& s) { return s.first_alarm_time; });
  d["fault_onset"] = column<double>(v, [](const Summary& s) { return s.fault_onset; });
  d["alarm_latency"] = column<double>(v, [](const Summary& s) { return s.alarm_latency; });
  d["false_alarm"] = column<bool>(v, [](const Summary& s) { return s.false_alarm; });
  d["non_finite_ticks"] = column<long long>(v, [](const Summary& s) { return s.non_finite_ticks; });
  d["implausible_ticks"] = column<long long>(v, [](const Summary& s) { return s.implausible_ticks; });
  return d;
}

py::dict simulate_batch(const std::vector<RunSpec>& specs, const py::list& references, std::vector<long long> ref_index,
                        int threads, bool traces, bool share_nominal, double nominal_memory_mb) {
  const long long n = (long long)specs.size();
  // References: a list of (q_d, q̇_d, q̈_d) tuples, shared read-only by the runs that index them.
  std::vector<RefArrays> refs;
  for (size_t r = 0; r < references.size(); ++r) {
    if (!py::isinstance<py::sequence>(references[r]) || py::len(references[r]) != 3)
      fail("references[" + std::to_string(r) + "] must be a (q_d, qd_d, qdd_d) tuple");
    py::sequence t = py::reinterpret_borrow<py::sequence>(references[r]);
    RefArrays a{Array::ensure(t[0]), Array::ensure(t[1]), Array::ensure(t[2])};
    if (!a.q || !a.qd || !a.qdd) fail("references[" + std::to_string(r) + "] must hold float arrays");
    refs.push_back(a);
  }
  if (ref_index.empty()) ref_index.assign(size_t(n), 0);
  if ((long long)ref_index.size() != n)
    fail("ref_index must have one entry per spec (" + std::to_string(n) + "), got " + std::to_string(ref_index.size()));
  for (long long i = 0; i < n; ++i) {
    const long long r = ref_index[size_t(i)];
    if (r < 0 || r >= (long long)refs.size())
      fail("run " + std::to_string(i) + ": ref_index " + std::to_string(r) + " is not in 0.." +
           std::to_string((long long)refs.size() - 1));
    const RunSpec& s = specs[size_t(i)];
    try {
      dispatch_plant(s, [&](auto tag) {
        constexpr int N = decltype(tag)::dof;
        check_table<N>(refs[size_t(r)].q, s.steps, "q_d");
        check_table<N>(refs[size_t(r)].qd, s.steps, "qd_d");
        check_table<N>(refs[size_t(r)].qdd, s.steps, "qdd_d");
      });
    } catch (const std::exception& e) {
      rethrow_for_run(i, e);
    }
  }
  std::vector<ReferenceTable> tables;
  for (const auto& a : refs) tables.push_back(a.table());
  if (traces) {  // all the traces live at once: their total is held to the smallest budget
    double total = 0.0;
    size_t tightest = 0;
    for (size_t i = 0; i < specs.size(); ++i) {
      const int dof = dispatch_plant(specs[i], [](auto tag) { return int(decltype(tag)::dof); });
      total += Trace::bytes_for(specs[i].steps, specs[i].decimation, dof);
      if (specs[i].max_trace_bytes < specs[tightest].max_trace_bytes) tightest = i;
    }
    if (n > 0) {
      const RunSpec& s = specs[tightest];
      check_trace_budget(s, dispatch_plant(s, [](auto tag) { return int(decltype(tag)::dof); }), total,
                         "the recorded traces of the " + std::to_string(n) + " runs");
    }
  }

  // Shared nominal trajectories: one per group of >= 2 runs, largest groups first, within budget.
  std::vector<long long> group(size_t(n), -1);  // index into nominal_q / nominal_tau, or -1
  std::vector<long long> reps;                  // the representative run of each shared group
  if (share_nominal && n > 1) {
    std::vector<std::string> keys(static_cast<size_t>(n));
    for (long long i = 0; i < n; ++i) keys[size_t(i)] = nominal_key(specs[size_t(i)], ref_index[size_t(i)]);
    const std::vector<long long> rep = group_by_key(keys);
    std::vector<long long> count(size_t(n), 0);
    for (long long i = 0; i < n; ++i) ++count[size_t(rep[size_t(i)])];
    std::vector<long long> candidates;
    for (long long i = 0; i < n; ++i)
      if (rep[size_t(i)] == i && count[size_t(i)] > 1) candidates.push_back(i);
    std::stable_sort(candidates.begin(), candidates.end(),
                     [&](long long a, long long b) { return count[size_t(a)] > count[size_t(b)]; });
    double budget = nominal_memory_mb * 1024.0 * 1024.0;
    std::vector<long long> slot(size_t(n), -1);
    for (long long c : candidates) {
      const RunSpec& s = specs[size_t(c)];
      const int dof = dispatch_plant(s, [](auto tag) { return int(decltype(tag)::dof); });
      const double bytes = 2.0 * double(s.steps) * dof * sizeof(double);
      if (bytes > budget) continue;
      budget -= bytes;
      slot[size_t(c)] = (long long)reps.size();
      reps.push_back(c);
    }
    for (long long i = 0; i < n; ++i) group[size_t(i)] = slot[size_t(rep[size_t(i)])];
  }

  std::vector<std::vector<double>> nominal_q(reps.size()), nominal_tau(reps.size());
  std::vector<NominalTable> nominal(reps.size());
  std::vector<Summary> summaries(static_cast<size_t>(n));
  std::vector<Trace> trace_store(traces ? size_t(n) : 0);
  const int workers = batch_threads(threads, n);
  int ran = 0;  // threads that really ran the runs (fewer than `workers` if some could not start)
  {
    py::gil_scoped_release release;
    parallel_for((long long)reps.size(), workers, [&](long long g) {
      const long long i = reps[size_t(g)];
      const RunSpec& s = specs[size_t(i)];
      try {
        dispatch_plant(s, [&](auto tag) {
          compute_nominal<decltype(tag)>(s, tables[size_t(ref_index[size_t(i)])], nominal_q[size_t(g)],
                                         nominal_tau[size_t(g)]);
        });
      } catch (const std::bad_alloc&) {
        throw;
      } catch (const std::exception& e) {
        rethrow_for_run(i, e);
      }
      nominal[size_t(g)] = NominalTable{nominal_q[size_t(g)].data(), nominal_tau[size_t(g)].data(), s.steps};
    });
    ran = parallel_for(n, workers, [&](long long i) {
      const RunSpec& s = specs[size_t(i)];
      const long long g = group[size_t(i)];
      Trace* tr = traces && s.decimation > 0 ? &trace_store[size_t(i)] : nullptr;
      try {
        dispatch_plant(s, [&](auto tag) {
          run_one<decltype(tag)>(s, tables[size_t(ref_index[size_t(i)])], g >= 0 ? &nominal[size_t(g)] : nullptr,
                                 summaries[size_t(i)], tr);
        });
      } catch (const std::bad_alloc&) {
        throw;
      } catch (const std::exception& e) {
        rethrow_for_run(i, e);
      }
    });
  }
  py::dict out;
  out["summary"] = summary_columns(summaries);
  out["shared_nominals"] = (long long)reps.size();
  out["threads"] = ran;
  if (traces) {
    py::list tl;
    for (long long i = 0; i < n; ++i) {
      if (specs[size_t(i)].decimation > 0) tl.append(trace_dict(trace_store[size_t(i)]));
      else tl.append(py::none());
    }
    out["traces"] = tl;
  }
  return out;
}

}  // namespace

void bind_batch(py::module_& m) {
  m.def("simulate_batch", &simulate_batch, py::arg("specs"), py::arg("references"),
        py::arg("ref_index") = std::vector<long long>{}, py::arg("threads") = 0, py::arg("traces") = false,
        py::arg("share_nominal") = true, py::arg("nominal_memory_mb") = 512.0,
        "Run many scenarios on a thread pool (GIL released). specs: list of RunSpec; references: list of "
        "(q_d, qd_d, qdd_d) tuples; ref_index[i]: the reference of run i (default 0). Returns {'summary': "
        "column arrays (first_violation as codes 0 none, 1 error, 2 torque, 3 divergence), 'shared_nominals', "
        "'threads', and 'traces' (per run, when traces=True and the run's decimation > 0)}.");
  m.def("batch_threads", [](int requested) { return batch_threads(requested, 1LL << 40); }, py::arg("requested") = 0,
        "The worker count simulate_batch uses for `threads` (0: all hardware threads).");
}
