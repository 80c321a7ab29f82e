// gpiftc/run_batch.hpp: many RunConfigs in one call on the thread pool of batch.hpp.
//
// Every run i builds its own blocks from runs[i] (no shared mutable state) and writes its Summary
// into slot i of a preallocated vector, so the results are the same whatever the thread count.
// References are shared read-only (refs[ref_index[i]]). Runs with equal NominalConfigs and the
// same reference share one precomputed nominal trajectory (the key walks NominalConfig::fields, so
// a new nominal field is part of it); groups are shared largest first, within a memory budget. The
// shared path is bit-identical to the per-run one (FtcController::step is step_with_nominal on
// its internal nominal model).
#pragma once

#include "batch.hpp"
#include "dispatch.hpp"

#include <algorithm>
#include <any>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace gpiftc {

struct BatchOptions {
  int threads = 0;                   // 0: all hardware threads
  bool traces = false;               // record each run's trace (decimation > 0)
  bool share_nominal = true;         // share nominal trajectories between equal NominalConfigs
  double nominal_memory_mb = 512.0;  // budget of the shared nominal trajectories
  bool share_discretization = true;  // one FTC discretization (expm) per ftc_discretization_key
};

struct BatchResult {
  std::vector<Summary> summaries;
  std::vector<Trace> traces;  // one per run when options.traces (empty for decimation 0)
  long long shared_nominals = 0;
  long long shared_discretizations = 0;  // FTC discretizations computed once for >= 2 runs
  int threads = 0;                       // threads that really ran the runs
};

namespace detail {
[[noreturn]] inline void fail_run(long long i, const std::exception& e) {
  throw ConfigError("run " + std::to_string(i) + ": " + e.what());
}

/// f(i), with any error but bad_alloc said as "run i: …".
template <class F>
void for_run(long long i, F&& f) {
  try {
    f();
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    fail_run(i, e);
  }
}

/// The representative run of each shared nominal trajectory (groups of >= 2 equal keys, largest
/// first, within `budget_bytes`), and group[i]: run i's slot among them, or -1.
inline std::vector<long long> plan_shared_nominals(const std::vector<RunConfig>& runs,
                                                   const std::vector<long long>& ref_index, double budget_bytes,
                                                   std::vector<long long>& group) {
  const long long n = (long long)runs.size();
  std::vector<std::pair<long long, std::string>> keys{size_t(n)};
  for (long long i = 0; i < n; ++i) keys[size_t(i)] = {ref_index[size_t(i)], ConfigKey::of(runs[size_t(i)].nominal)};
  const std::vector<long long> rep = group_by_key(keys);
  std::vector<long long> count(size_t(n), 0);
  for (long long i = 0; i < n; ++i) ++count[size_t(rep[size_t(i)])];
  std::vector<long long> candidates;
  for (long long i = 0; i < n; ++i)
    if (rep[size_t(i)] == i && count[size_t(i)] > 1) candidates.push_back(i);
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](long long a, long long b) { return count[size_t(a)] > count[size_t(b)]; });
  std::vector<long long> reps, slot(size_t(n), -1);
  for (long long c : candidates) {
    const NominalConfig& s = runs[size_t(c)].nominal;
    const double bytes = 2.0 * double(s.steps) * dof_of(s.model) * sizeof(double);
    if (bytes > budget_bytes) continue;
    budget_bytes -= bytes;
    slot[size_t(c)] = (long long)reps.size();
    reps.push_back(c);
  }
  group.assign(size_t(n), -1);
  for (long long i = 0; i < n; ++i) group[size_t(i)] = slot[size_t(rep[size_t(i)])];
  return reps;
}
}  // namespace detail

/// Checks the whole batch first (reference indices and lengths, the traces' memory), then runs it.
inline BatchResult run_batch(const std::vector<RunConfig>& runs, const std::vector<ReferenceTable>& refs,
                             std::vector<long long> ref_index, const BatchOptions& options) {
  const long long n = (long long)runs.size();
  if (ref_index.empty()) ref_index.assign(size_t(n), 0);
  if ((long long)ref_index.size() != n)
    config_error("ref_index must have one entry per run (" + std::to_string(n) + "), got " +
                 std::to_string(ref_index.size()));
  for (long long i = 0; i < n; ++i) {
    const long long r = ref_index[size_t(i)];
    if (r < 0 || r >= (long long)refs.size())
      config_error("run " + std::to_string(i) + ": ref_index " + std::to_string(r) + " is not in 0.." +
                   std::to_string((long long)refs.size() - 1));
    if (refs[size_t(r)].rows < runs[size_t(i)].nominal.steps)
      config_error("run " + std::to_string(i) + ": the reference has " + std::to_string(refs[size_t(r)].rows) +
                   " rows, the run " + std::to_string(runs[size_t(i)].nominal.steps) + " steps");
  }
  if (options.traces && n > 0) {  // all the traces live at once: their total is held to the smallest budget
    double total = 0.0;
    size_t tightest = 0;
    for (size_t i = 0; i < runs.size(); ++i) {
      const auto& c = runs[i];
      if (c.record.decimation > 0)
        total += Trace::bytes_for(c.nominal.steps, c.record.decimation, dof_of(c.nominal.model));
      if (c.record.max_trace_bytes < runs[tightest].record.max_trace_bytes) tightest = i;
    }
    check_trace_budget(runs[tightest], total, "the recorded traces of the " + std::to_string(n) + " runs");
  }

  std::vector<long long> group(size_t(n), -1), reps;
  if (options.share_nominal && n > 1)
    reps = detail::plan_shared_nominals(runs, ref_index, options.nominal_memory_mb * 1024.0 * 1024.0, group);

  std::vector<std::vector<double>> nominal_q(reps.size()), nominal_tau(reps.size());
  std::vector<NominalTable> nominal(reps.size());
  BatchResult out;
  out.summaries.resize(size_t(n));
  if (options.traces) out.traces.resize(size_t(n));
  const int workers = batch_threads(options.threads, n);
  parallel_for((long long)reps.size(), workers, [&](long long g) {
    const long long i = reps[size_t(g)];
    const RunConfig& c = runs[size_t(i)];
    detail::for_run(i, [&] {
      run_nominal_trajectory(c, refs[size_t(ref_index[size_t(i)])], nominal_q[size_t(g)], nominal_tau[size_t(g)]);
    });
    nominal[size_t(g)] = NominalTable{nominal_q[size_t(g)].data(), nominal_tau[size_t(g)].data(), c.nominal.steps};
  });
  // Shared FTC discretizations: one per group of >= 2 runs with equal ftc_discretization_keys. A
  // design that cannot be discretized is left to its runs, which then report it in index order.
  std::vector<long long> dgroup(size_t(n), -1), dreps;
  if (options.share_discretization && n > 1) {
    std::vector<std::string> keys(static_cast<size_t>(n));
    for (long long i = 0; i < n; ++i) keys[size_t(i)] = ftc_discretization_key(runs[size_t(i)]);
    const std::vector<long long> rep = group_by_key(keys);
    std::vector<long long> count(size_t(n), 0), slot(size_t(n), -1);
    for (long long i = 0; i < n; ++i) ++count[size_t(rep[size_t(i)])];
    for (long long i = 0; i < n; ++i)
      if (rep[size_t(i)] == i && count[size_t(i)] > 1) {
        slot[size_t(i)] = (long long)dreps.size();
        dreps.push_back(i);
      }
    for (long long i = 0; i < n; ++i) dgroup[size_t(i)] = slot[size_t(rep[size_t(i)])];
  }
  std::vector<std::any> discretization(dreps.size());
  parallel_for((long long)dreps.size(), workers, [&](long long g) {
    try {
      discretization[size_t(g)] = discretize_ftc(runs[size_t(dreps[size_t(g)])]);
    } catch (const ConfigError&) {  // left empty: each run builds (and refuses) its own
    }
  });
  out.threads = parallel_for(n, workers, [&](long long i) {
    const long long g = group[size_t(i)], d = dgroup[size_t(i)];
    const std::any* shared = d >= 0 && discretization[size_t(d)].has_value() ? &discretization[size_t(d)] : nullptr;
    Trace* trace = options.traces ? &out.traces[size_t(i)] : nullptr;
    detail::for_run(i, [&] {
      out.summaries[size_t(i)] = run_simulation(runs[size_t(i)], refs[size_t(ref_index[size_t(i)])], trace,
                                                g >= 0 ? &nominal[size_t(g)] : nullptr, shared);
    });
  });
  for (const auto& d : discretization) out.shared_discretizations += d.has_value() ? 1 : 0;
  out.shared_nominals = (long long)reps.size();
  return out;
}

}  // namespace gpiftc
